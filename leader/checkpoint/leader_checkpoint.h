#pragma once
// The leader's checkpoint: everything swarm-leader needs to go on after a restart as if it
// had not stopped, except the time it was down (docs/design.md section 5). A small JSON
// file, written whole and renamed over the previous one, so a reader finds the last
// complete checkpoint or the one before, never half of one; read back with every field
// checked (a truncated or edited file is refused with the file, the field and the rule).
//
// What is in it, and why that is enough:
//  - tick and t of the last tick published (the checkpoint is written just before the tick
//    goes out, so no agent has seen a later tick than it names);
//  - the virtual structure's full state (eq. 3.13-3.17: parameters, integrated state,
//    profile origins), saved where tick `tick` describes it, before the step to the next;
//  - the epoch schedule (the epoch in force, switches requested and not yet applied);
//  - the last guide command accepted, and after which tick: one that arrived after the
//    saved tick went out is applied again after the first step on resume, exactly where
//    the uninterrupted leader applied it;
//  - the run it belongs to (clock, dt, agent count), so a resume in another run is refused.
// A surveillance leader rides the target's newest sample (realtime): nothing of the
// target's needs saving, the resumed leader waits for the live target's next sample.
//
// No DDS, no process: tested in tests/leader_checkpoint_test.cpp.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>

#include "leader/structure/epoch_schedule.h"
#include "leader/structure/virtual_structure.h"

namespace swarm {

/// A guide command (speed m/s, turn rate rad/s) accepted after tick `after_tick` went out
/// (-1: before tick 0).
struct GuideCommand {
  double speed = 0.0;
  double omega = 0.0;
  std::int64_t after_tick = 0;
};

struct LeaderCheckpoint {
  std::string clock = "realtime";  ///< "realtime" or "lockstep"
  double dt = 0.0;                 ///< s per leader tick of the run
  std::size_t agent_count = 0;
  std::int64_t tick = 0;  ///< the last tick published
  double t = 0.0;         ///< its time (tick * dt), s
  VirtualStructureFullState structure;
  EpochScheduleState epochs;
  std::optional<GuideCommand> guide;  ///< the last one accepted, if any
};

/// A checkpoint file that cannot be read or is not a valid checkpoint; what() is one line
/// naming the file, the field and the rule.
class CheckpointError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The checkpoint as JSON text (doubles in their shortest exact form: they read back bit
/// for bit).
std::string CheckpointToJson(const LeaderCheckpoint& checkpoint);

/// Parses and validates `text`; `file` names it in the messages. Throws CheckpointError.
LeaderCheckpoint CheckpointFromJson(const std::string& text, const std::string& file);

/// Writes `path` atomically: `path`.tmp, then renamed over `path`. Throws
/// std::runtime_error if the file cannot be written.
void WriteCheckpoint(const std::string& path, const LeaderCheckpoint& checkpoint);

/// Reads and validates `path`. Throws CheckpointError.
LeaderCheckpoint ReadCheckpoint(const std::string& path);

}  // namespace swarm

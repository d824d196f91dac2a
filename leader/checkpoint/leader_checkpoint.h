#pragma once
// The leader's checkpoint: everything swarm-leader needs to go on after a restart as if it
// had not stopped, except the time it was down (docs/design.md section 5). A small JSON
// file, written whole and renamed over the previous one, so a reader finds the last
// complete checkpoint or the one before, never half of one; read back with every field
// checked (a truncated or edited file is refused with the file, the field and the rule).
//
// What is in it, and why that is enough:
//  - tick and t of the tick whose state it is, saved before that tick goes out (no agent
//    has seen a later tick than it names; if the leader was lost before it went out, the
//    resumed leader skips it, as if one best-effort sample had been lost);
//  - the virtual structure's full state (eq. 3.13-3.17: parameters, integrated state,
//    profile origins) as tick `tick` describes it;
//  - the epoch schedule before that tick (the epoch in force, switches requested and not
//    yet applied, one at `tick` itself possibly among them);
//  - the last guide command accepted, and after which tick: one accepted while the leader
//    waited for the saved tick (after_tick = tick - 1) is applied again on resume before
//    the first step, exactly where the uninterrupted leader applied it;
//  - the run it belongs to (clock, dt, agent count), so a resume in another run is refused.
// A surveillance leader rides the target's newest sample (realtime): nothing of the
// target's needs saving, the resumed leader waits for the live target's next sample (the
// saved path state is the one before the ride: it is the target's again at the next tick).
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
  std::int64_t tick = 0;  ///< the tick whose state this is (saved before it went out)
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

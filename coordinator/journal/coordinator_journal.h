#pragma once
// The coordinator's journal (RUN/coordinator.journal): what a restarted coordinator needs
// to take over a running realtime run (docs/processes.md, "Coordinator restart"). The
// swarm itself keeps only part of it: the leader names the epoch in force on every
// LeaderState, and agents report their own epoch, but the slots (FormationSlot is
// transient-local in the coordinator's own writer, so it dies with the coordinator), the
// designs they were planned from, who was leaving, which scenario reshapes were carried
// out, the answers given to the CLI and when each epoch came into force in the recording
// live in the coordinator alone. So the coordinator appends them here as it goes.
//
// One JSON object per line (JSON Lines), each with its "kind", written with one write(2)
// before what it records takes effect (an epoch's line before its slots go out, a CLI
// answer before it is sent): a coordinator killed at any instant leaves a journal that
// knows every epoch the leader or an agent can have heard of. A line cut by the kill (no
// newline: the record never completed) is dropped on read and cut off before the resumed
// coordinator appends; any other line that does not parse or breaks a rule is refused with
// FILE:LINE, the field and the rule. Doubles are written in their shortest exact form, so
// slots read back bit for bit (the republished slots equal what the agents hold).
//
// Kinds, in the order they may come:
//   journal      the first line: format, version, scenario, agents, clock, dt
//   epoch        an epoch published: number, source (cli | schedule | replan), the design
//                for all agents, the formation (slots) assigned, its members ("110111":
//                agent i has a slot iff char i-1 is 1), the CLI request it answers, if any
//   leader_answer  the leader's answer to the pending epoch: accepted, reason
//   in_force     the recording's formation changed to `epoch` at run time t
//   member       agent K's membership changed: member | leaving | lost
//   cli_answer   an answer given to a CLI reshape or remove request
//   clock        the monotonic instant of run time 0 (LeaderState.stamp_ns - t), ns
//   recording    the recording's counts so far (late samples, missing steps, largest lag)
//   restart      a coordinator resumed the run: the gap's start (the newest time written
//                before the restart), the MCAP file it writes
//   gap_end      the first time the resumed coordinator wrote: the gap's end
//
// No DDS and no process: tested in tests/coordinator_journal_test.cpp.

#include <cstddef>
#include <cstdint>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "coordinator/plan/formation.h"
#include "coordinator/plan/membership.h"

namespace swarm {

/// A journal that cannot be read or breaks a rule; what() is one line, "FILE:LINE: field:
/// rule" (or "FILE: rule" for the file as a whole).
class JournalError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The run a journal belongs to (its first line): a resume in another run is refused.
struct JournalRun {
  std::string scenario;
  int agents = 0;
  std::string clock = "realtime";
  double dt = 0.0;  ///< s per leader tick
};

/// Where a formation epoch came from.
enum class EpochSource { kCli, kSchedule, kReplan };
const char* EpochSourceName(EpochSource s);

/// A CLI request, by its header.
struct ClientRequest {
  std::uint32_t client = 0;
  std::uint64_t request = 0;
  bool operator==(const ClientRequest& o) const {
    return client == o.client && request == o.request;
  }
};

struct JournalEpoch {
  std::uint32_t epoch = 0;
  EpochSource source = EpochSource::kCli;
  Formation design;     ///< as designed for every agent of the run
  Formation formation;  ///< the slots published (a non-member's entry is unused)
  std::vector<bool> members;
  std::optional<ClientRequest> client;  ///< the CLI request its answer goes to
};

struct JournalCliAnswer {
  ClientRequest request;
  bool accepted = false;
  std::string reason;
  std::string payload;
};

/// The recording's counts (summary.json "recording") as a coordinator last journaled them.
struct JournalRecordingCounts {
  long late_agent_samples = 0;
  long late_leader_samples = 0;
  long missing_agent_steps = 0;
  double max_lag_s = 0.0;
};

/// A stretch of run time nobody recorded: a coordinator was lost at some point after
/// `start` (the newest time written before it) and its successor first wrote at `end`.
struct JournalGap {
  std::optional<double> start;  ///< nullopt: nothing had been written
  std::optional<double> end;    ///< nullopt: the successor has written nothing yet
};

/// What a journal says, read line by line (ReadJournal).
struct CoordinatorJournal {
  JournalRun run;
  /// Every epoch published and not refused (epoch 0, the scenario's formation, is not
  /// journaled: the caller knows it), by number.
  std::map<std::uint32_t, JournalEpoch> epochs;
  /// The last epoch published, if the leader's answer to it is not in the journal.
  std::optional<std::uint32_t> pending;
  /// Scheduled reshapes (the scenario's) started: the next one to start is this index.
  std::size_t scheduled = 0;
  /// The recording's formation changes: (epoch, t) in order, epoch 0's first if written.
  std::vector<std::pair<std::uint32_t, double>> in_force;
  /// Per agent (index id - 1): its membership as last journaled (member if never).
  std::vector<MemberState> members;
  std::vector<JournalCliAnswer> cli_answers;
  std::optional<std::int64_t> run_start_ns;
  /// Per coordinator that ran (the first, then each resumed one): its last counts.
  std::vector<JournalRecordingCounts> recording;
  std::vector<JournalGap> gaps;
  /// The MCAP file each resumed coordinator wrote, in order (the first wrote run.mcap).
  std::vector<std::string> mcap_files;
  /// Bytes of whole lines: a resumed coordinator cuts the file there before appending.
  std::size_t whole_bytes = 0;
  /// A last line without its newline was dropped (cut by the kill).
  bool dropped_partial_line = false;

  /// The number the next epoch takes: one after the highest accepted, or the pending one's
  /// successor (a refused number is reused, the leader's sequence has no gap).
  std::uint32_t NextEpoch() const;
  /// The highest epoch the leader accepted (0: none but the scenario's).
  std::uint32_t LastAccepted() const;
};

/// Parses journal text; `file` names it in the messages. Throws JournalError.
CoordinatorJournal ParseJournal(const std::string& text, const std::string& file);
/// Reads and parses `path`. Throws JournalError (a missing file too).
CoordinatorJournal ReadJournal(const std::string& path);

/// Why `journal` cannot be this run's, or nullopt: another scenario, agent count, clock or
/// tick length.
std::optional<std::string> JournalRunMismatch(const CoordinatorJournal& journal,
                                              const JournalRun& run);

/// Per agent (index id - 1): the epoch whose slot a coordinator's FormationSlot writer last
/// wrote for it, from who had a slot in each epoch (`members_by_epoch`, epoch 0 included;
/// numbers ascend): the highest epoch in which it is a member, 0 if none. What a restarted
/// coordinator writes again, since the lost writer's history died with it: a restarted
/// agent then finds the slot it would have found.
std::vector<std::uint32_t> LastSlotEpochs(
    const std::map<std::uint32_t, std::vector<bool>>& members_by_epoch, int agent_count);

/// Appends records to a journal. Each record is one line handed to the kernel with one
/// write(2) at once.
class JournalWriter {
 public:
  /// A new journal at `path` (truncated) starting with `run`'s line. Throws
  /// std::runtime_error naming the path.
  static JournalWriter Create(const std::string& path, const JournalRun& run);
  /// An existing journal, continued after its first `whole_bytes` (what follows, a cut
  /// line, is removed). Throws std::runtime_error naming the path.
  static JournalWriter Continue(const std::string& path, std::size_t whole_bytes);
  JournalWriter(JournalWriter&& other) noexcept;
  JournalWriter& operator=(JournalWriter&& other) noexcept;
  JournalWriter(const JournalWriter&) = delete;
  JournalWriter& operator=(const JournalWriter&) = delete;
  ~JournalWriter();

  void Epoch(const JournalEpoch& e);
  void LeaderAnswer(std::uint32_t epoch, bool accepted, const std::string& reason);
  void InForce(std::uint32_t epoch, double t);
  void Member(int agent, MemberState state);
  void CliAnswer(const JournalCliAnswer& answer);
  void Clock(std::int64_t run_start_ns);
  void Recording(const JournalRecordingCounts& counts);
  void Restart(std::optional<double> gap_start, const std::string& mcap_file);
  void GapEnd(double t);

  const std::string& path() const { return path_; }

 private:
  JournalWriter(std::string path, int fd) : path_(std::move(path)), fd_(fd) {}
  void Line(const std::string& json_object);

  std::string path_;
  int fd_ = -1;
};

}  // namespace swarm

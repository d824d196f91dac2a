#pragma once
// The coordinator's recording of a DDS run: turns the stream of leader and agent samples
// into the same files swarm-sim writes (agents.csv, leaders.csv, run.mcap, summary.json,
// through sim/record's RunRecorder), written while the run goes on so that a coordinator
// killed at any instant leaves readable files holding all but the last second or so.
// Lockstep: rows go out tick by tick once the leader sample and every agent's state of the
// tick are in, so the files equal swarm-sim's. Realtime: samples wait in a reorder window
// and go out in time order once final (sim/record/realtime_recorder.h). Either way the
// files are handed to the kernel at least every kFlushPeriodNs (Poll); summary.json is
// written at the end.

#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "config/scenario/scenario.h"
#include "coordinator/plan/formation.h"
#include "idl/shell.h"
#include "idl/wire.h"
#include "sim/record/realtime_recorder.h"
#include "sim/record/run_recorder.h"

namespace swarm {

class DdsRecorder {
 public:
  /// How often at least the files are handed to the kernel (with Poll called every
  /// 100 ms, as the daemon's loop does): what a killed coordinator can lose on top of
  /// the reorder window.
  static constexpr std::int64_t kFlushPeriodNs = 250'000'000;

  /// Records into `dir`; `scenario` must outlive the recorder. `timing`: the run's
  /// (shell::TimingOf): a recorded tick stands for timing.dt. `resume` (realtime): continue
  /// the recording a lost coordinator left in `dir` (RunRecorder's resume; throws
  /// RecordingReadError naming FILE:LINE for a row that does not parse): its last segment's
  /// epoch is in force, and nothing older than the newest row read back is written again.
  DdsRecorder(const std::string& dir, const Scenario& scenario, const shell::RunTiming& timing,
              const RecordingResume* resume = nullptr);

  /// Called with (epoch, t) when a formation begins in the recording.
  void OnFormation(std::function<void(std::uint32_t epoch, double t)> on_formation);
  /// The time of the first row written in time order (realtime), if any: after a restart,
  /// where the gap ends.
  std::optional<double> FirstWrittenTime() const {
    return realtime_ ? realtime_->first_written() : std::nullopt;
  }
  /// What a continued recording read back (nullopt: a new recording).
  const std::optional<ResumedRecording>& resumed() const { return recorder_.resumed(); }
  /// The events so far (a continued recording's include the earlier ones).
  const std::vector<RunEvent>& events() const { return recorder_.events(); }
  /// The recording's counts so far (realtime; zero in lockstep).
  StreamedRecordingStats Counts() const;

  /// A leader sample and the formation of its epoch, with the agents that have a slot in
  /// it (empty: all).
  void AddLeader(const swarm_LeaderState& s, const Formation& formation,
                 const std::vector<bool>& members = {});
  /// An event of the run (events.csv, summary.json).
  void NoteEvent(const RunEvent& event) { recorder_.NoteEvent(event); }
  void AddAgent(const wire::AgentObservation& o);
  /// Call often (every loop of the daemon, at least every 100 ms), `now_ns` on
  /// shell::MonotonicNs's clock: writes what has become final and flushes the files every
  /// kFlushPeriodNs.
  void Poll(std::int64_t now_ns);
  /// Writes what is left and summary.json. `earlier`: what the coordinators lost before
  /// this one recorded (their counts are added, the largest lag kept), with the recording's
  /// gaps and MCAP files (taken as they are).
  RunSummary Finish(double wall_time, const StreamedRecordingStats& earlier = {});

  /// The realtime reorder window for a leader period, s (derived in dds_recorder.cpp).
  static double ReorderWindowS(double period_s);

 private:
  struct Leader {
    LeaderSnapshot snapshot;
    std::uint32_t epoch;
    double t;
  };

  void BeginEpochIfChanged(std::uint32_t epoch, double t);
  void WriteCompleteTicks();

  const Scenario& scenario_;
  bool lockstep_;
  double period_;
  RunRecorder recorder_;
  std::map<std::uint32_t, Formation> epoch_formations_;
  std::map<std::uint32_t, std::vector<bool>> epoch_members_;
  std::optional<std::uint32_t> current_epoch_;
  std::map<std::uint64_t, Leader> leaders_;
  std::map<std::uint64_t, std::vector<std::optional<wire::AgentObservation>>> agents_;
  std::uint64_t next_tick_ = 0;
  std::optional<RealtimeRecorder> realtime_;
  std::map<int, std::optional<std::uint64_t>> last_step_;  ///< realtime: per agent id
  long missing_agent_steps_ = 0;
  /// Realtime: stamp_ns - t of the leader's samples (when run time 0 was), to read the
  /// run's clock off the monotonic clock.
  std::optional<std::int64_t> run_start_ns_;
  std::optional<std::int64_t> last_flush_ns_;
  std::function<void(std::uint32_t, double)> on_formation_;
};

}  // namespace swarm

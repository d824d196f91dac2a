#pragma once
// A realtime run's recording written while the run goes on. Realtime samples reach the
// recorder out of time order (each agent is its own process and reports when it has
// stepped), but agents.csv, leaders.csv and run.mcap are written in time order, and the
// settle times and the coverage tally are fed in time order, as they are by swarm-sim.
// So samples wait in a reorder window: a sample is final once the run's clock (the newest
// sample's time, or the wall clock's run time when the caller advances it) is more than
// `window_s` past it, and final samples are written in time order, leaders before agents
// of the same time. What is not final yet is at most window_s of samples in memory.
// At the start nothing is final until every agent has reported once (or the clock passes
// `start_hold_s`): an agent's first report, its initial state at t = 0, comes once it has
// its slot, which can be a second or more after the leader's first samples.
//
// A sample that arrives after a later one has been written ("late") cannot go to its
// place any more:
// - an agent sample is still written (agents.csv and run.mcap keep every sample the
//   coordinator received, so a scoring of "every live agent at every period" finds it),
//   out of time order at the end of the rows written so far, and counted; the settle
//   times and the coverage tally, which have passed its time, do not see it. Rows of one
//   agent stay in time order among themselves (its samples come in order from one writer).
// - a leader sample is counted and left out: leaders.csv stays in time order (the replay
//   and the plots interpolate in it), and the agents' rows carry what they flew.
// summary.json's "recording" has the window, the counts and the largest lag seen.
//
// Fed the same samples, the files and the summary equal those of recording everything
// and writing it sorted at the end (the coordinator's recording before it streamed) as
// long as nothing was late, with one exception: a leader sample that became final while
// no agent sample followed it (every agent silent for a window) is written, where the old
// recording left out every leader sample later than the last agent sample. At the end of
// the run (WriteAll) leader samples later than every agent sample are left out, as before.

#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <utility>
#include <vector>

#include "coordinator/plan/formation.h"
#include "leader/structure/virtual_structure.h"
#include "sim/record/run_recorder.h"
#include "sim/record/run_samples.h"

namespace swarm {

class RealtimeRecorder {
 public:
  /// Records into `out`, which must outlive this. `period_s`: the leader's period (the
  /// coverage tally groups agent samples by it). `window_s`: the reorder window, run time.
  /// `agent_count`, `start_hold_s`: the start (above).
  RealtimeRecorder(RunRecorder& out, double period_s, double window_s, int agent_count,
                   double start_hold_s);

  /// A leader sample at run time `t`, and the formation of its epoch with its members
  /// (RunRecorder::BeginFormation). False: it was late (left out).
  bool AddLeader(double t, std::uint32_t epoch, const LeaderSnapshot& snapshot,
                 const Formation& formation, const std::vector<bool>& members = {});
  /// An agent sample at run time `t`. Late: how far before the newest written time it
  /// lies (the row is written at once); otherwise nullopt (it waits for its turn).
  std::optional<double> AddAgent(double t, const AgentSample& sample);
  /// The run's clock has reached run time `t` (the wall clock): samples older than
  /// t - window become final even when nothing newer arrives.
  void AdvanceTo(double t);
  /// Writes every final sample, in time order (to the recorder's buffers: RunRecorder::
  /// Flush hands them to the kernel).
  void WriteFinal();
  /// The end of the run: writes every sample still waiting, in time order (leader
  /// samples later than every agent sample are left out).
  void WriteAll();

  /// A recording continued by a restarted coordinator (RunRecorder's resume): `epoch` is
  /// in force already (its formation began before the restart: no new segment for it;
  /// nullopt: none began), and
  /// `written_t` is the newest time the files hold (a sample before it would be late).
  /// Nothing waits for every agent's first report (the run is under way).
  void ResumeAfter(std::optional<std::uint32_t> epoch, std::optional<double> written_t);
  /// Called with (epoch, t) whenever a formation begins in the recording
  /// (RunRecorder::BeginFormation): the coordinator's journal keeps them.
  void OnFormation(std::function<void(std::uint32_t epoch, double t)> on_formation) {
    on_formation_ = std::move(on_formation);
  }
  /// The time of the first sample this recorder wrote in time order, if any.
  std::optional<double> first_written() const { return first_written_; }

  StreamedRecordingStats stats() const { return stats_; }
  double window_s() const { return window_s_; }
  /// Samples waiting for their turn.
  std::size_t pending() const { return agents_.size() + leaders_.size(); }

 private:
  struct Leader {
    std::uint32_t epoch;
    LeaderSnapshot snapshot;
  };

  void Observe(double t);
  void Write(double horizon, bool end_of_run);

  RunRecorder& out_;
  double period_s_;
  double window_s_;
  double start_hold_s_;
  std::vector<bool> reported_;  ///< per agent (id - 1): has it reported yet
  int unreported_;
  std::map<std::uint32_t, Formation> epoch_formations_;
  std::map<std::uint32_t, std::vector<bool>> epoch_members_;
  std::optional<std::uint32_t> current_epoch_;
  // Waiting samples by time (agents by time and id); equal keys keep their arrival order.
  std::multimap<std::pair<double, int>, AgentSample> agents_;
  std::multimap<double, Leader> leaders_;
  std::optional<double> clock_;    ///< the newest time seen (samples or AdvanceTo)
  std::optional<double> written_;  ///< the time of the newest sample written in order
  std::optional<double> first_written_;
  std::function<void(std::uint32_t, double)> on_formation_;
  StreamedRecordingStats stats_;
};

}  // namespace swarm

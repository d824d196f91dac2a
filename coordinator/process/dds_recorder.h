#pragma once
// The coordinator's recording of a DDS run: turns the stream of leader and agent samples
// into the same files swarm-sim writes (agents.csv, leaders.csv, summary.json, through
// sim/record's RunRecorder). Lockstep: rows go out tick by tick once the leader sample
// and every agent's state of the tick are in, so the files equal swarm-sim's. Realtime:
// everything is kept and written sorted by time at the end.

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "config/scenario/scenario.h"
#include "coordinator/plan/formation.h"
#include "idl/shell.h"
#include "idl/wire.h"
#include "sim/record/run_recorder.h"

namespace swarm {

class DdsRecorder {
 public:
  /// Records into `dir`; `scenario` must outlive the recorder. `timing`: the run's
  /// (shell::TimingOf): a recorded tick stands for timing.dt.
  DdsRecorder(const std::string& dir, const Scenario& scenario, const shell::RunTiming& timing);

  /// A leader sample and the formation of its epoch, with the agents that have a slot in
  /// it (empty: all).
  void AddLeader(const swarm_LeaderState& s, const Formation& formation,
                 const std::vector<bool>& members = {});
  /// An event of the run (events.csv, summary.json).
  void NoteEvent(const RunEvent& event) { recorder_.NoteEvent(event); }
  void AddAgent(const wire::AgentObservation& o);
  /// Writes what is left and summary.json.
  RunSummary Finish(double wall_time);

 private:
  struct Leader {
    LeaderSnapshot snapshot;
    std::uint32_t epoch;
    double t;
  };

  void BeginEpochIfChanged(std::uint32_t epoch, double t);
  void Flush();
  void WriteRealtime();
  void Record(long tick, double t, const wire::AgentObservation& o, long coverage_tick = -1);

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
  std::vector<Leader> realtime_leaders_;
  std::vector<wire::AgentObservation> realtime_agents_;
};

}  // namespace swarm

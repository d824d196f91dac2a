#pragma once
// Writes a run's agents.csv, leaders.csv and summary.json (the formats the plots and the
// tests read). Used by swarm-sim and by the recorder of the distributed run, so both
// produce the same files.

#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "coordinator/formation.h"
#include "leader/virtual_structure.h"
#include "sim/simulation.h"

namespace swarm {

struct AgentSummary {
  int id = 0;
  double final_e_l = 0.0;
  double final_e_theta = 0.0;
  double final_pos_err = 0.0;
  Eigen::Vector3d final_E = Eigen::Vector3d::Zero();  ///< 3D runs: r - r*, m
  double settle_time = SettleTracker::kNever;
};

struct RunSummary {
  std::string scenario;
  double wall_time_s = 0.0;
  std::vector<AgentSummary> agents;
  double max_final_pos_err = 0.0;
  bool all_settled = false;
  AgentModel model = AgentModel::k2D;
};

class RunRecorder {
 public:
  /// Creates `dir` if needed and opens the CSV files; throws std::runtime_error naming
  /// the path on failure.
  RunRecorder(const std::string& dir, const Scenario& scenario);
  ~RunRecorder();
  RunRecorder(const RunRecorder&) = delete;
  RunRecorder& operator=(const RunRecorder&) = delete;

  /// A formation comes into force at t (call at t = 0 for the initial one too).
  void BeginFormation(double t, const Formation& formation);
  /// Every tick; rows are written every scenario.record_every ticks and at the last one.
  void RecordLeaders(long tick, double t, const LeaderSnapshot& leaders);
  void RecordAgent(long tick, double t, const AgentSample& sample);
  /// 3D runs: agents.csv has the columns t,agent,x,y,z,theta,phi,v,omega,tau,u,ex,ey,ez,
  /// pos_err,mode (and leaders.csv the leaders' z).
  void RecordAgent3D(long tick, double t, const AgentSample3D& sample);
  /// Writes summary.json and closes the files.
  RunSummary Finish(double wall_time_s);

 private:
  bool ShouldWrite(long tick) const;

  std::string dir_;
  const Scenario& scenario_;
  std::FILE* agents_ = nullptr;
  std::FILE* leaders_ = nullptr;
  SettleTracker settle_;
  std::vector<AgentSample> last_;
  std::vector<AgentSample3D> last_3d_;
  std::vector<std::pair<double, Formation>> formations_;
};

/// Human summary of a run for stdout.
std::string FormatRunSummary(const RunSummary& summary, double tolerance);

/// Runs scripts/plot_run.py on a run folder; returns the exit status (0 = plots written).
int PlotRun(const std::string& dir);

}  // namespace swarm

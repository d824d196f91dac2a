#pragma once
// What a run reports per agent and tick, and the settle times derived from it: the rows
// the in-process runner and the distributed run's recorder both produce.

#include <vector>

#include "agent/control/agent_core.h"
#include "agent/control/formation_controller3d.h"
#include "agent/control/unicycle3d.h"

namespace swarm {

/// One agent's row at one tick (state before the step, input applied over the step): the
/// report of the agent's core, as the in-process runner passes it on and the distributed
/// recorder rebuilds it from AgentState. 2D runs fill id, state, control and detected;
/// 3D runs id, state_3d and control_3d (and model = AgentModel::k3D).
using AgentSample = AgentTickReport;

/// Settle times: per agent, the first time after which pos_err stayed below the
/// tolerance up to the latest observation, overall and per formation segment.
class SettleTracker {
 public:
  static constexpr double kNever = -1.0;

  SettleTracker(int agent_count, double tolerance);
  /// A formation segment starts at t (the initial formation at 0, then each reshape).
  void BeginSegment(double t);
  /// A NaN pos_err counts as outside the tolerance.
  void Observe(int index, double t, double pos_err);
  /// Overall settle time, or kNever if the latest observation was outside tolerance.
  double SettleTime(int index) const;

  struct Segment {
    double start = 0.0;
    double end = 0.0;                 ///< the latest observation's time
    std::vector<double> settle_time;  ///< per agent, absolute time, or kNever
    std::vector<double> end_pos_err;  ///< per agent, its latest pos_err (NaN: none seen)
  };
  const std::vector<Segment>& segments() const { return segments_; }

 private:
  double tolerance_;
  std::vector<double> overall_;  ///< candidate settle time per agent, or kNever
  std::vector<Segment> segments_;
};

}  // namespace swarm

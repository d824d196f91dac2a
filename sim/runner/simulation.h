#pragma once
// The in-process runner: every agent of a scenario, the virtual structure and the
// formation schedule, in lockstep. One tick k (t_k = k dt):
//   1. apply the formation change scheduled at tick k, if any;
//   2. snapshot the leaders at t_k;
//   3. every agent evaluates its law on (z_k, leaders_k) and records it;
//   4. every agent steps its plant by dt (RK4, input held), the VS steps by dt.
// The agent processes of the distributed run perform the same arithmetic per tick.

#include <functional>
#include <vector>

#include "agent/control/formation_controller.h"
#include "agent/control/formation_controller3d.h"
#include "agent/control/unicycle.h"
#include "agent/control/unicycle3d.h"
#include "leader/structure/virtual_structure.h"
#include "config/scenario/scenario.h"
#include "sim/record/run_samples.h"

namespace swarm {

class Simulation {
 public:
  explicit Simulation(const Scenario& scenario);

  const Scenario& scenario() const { return scenario_; }
  long tick() const { return tick_; }
  double time() const { return static_cast<double>(tick_) * scenario_.dt; }
  bool done() const { return tick_ > scenario_.TickCount(); }
  /// Index into scenario().reshapes of the formation in force (-1: the initial one).
  int formation_index() const { return formation_index_; }
  const Formation& formation() const;

  /// Observers of one tick, each optional, called in this order.
  struct TickObserver {
    /// A formation change takes effect at this tick (before its samples).
    std::function<void(const Formation&)> on_formation;
    std::function<void(const LeaderSnapshot&)> on_leaders;
    std::function<void(const AgentSample&)> on_agent;       ///< 2D runs
    std::function<void(const AgentSample3D&)> on_agent_3d;  ///< 3D runs
  };

  /// Runs one tick. The last tick (k = TickCount) evaluates and reports but does not step.
  void Tick(const TickObserver& observer = {});

  const std::vector<UnicycleState>& states() const { return states_; }
  const std::vector<Unicycle3DState>& states_3d() const { return states_3d_; }

 private:
  void ApplyFormation(const Formation& formation);
  void TickAgents3D(const LeaderSnapshot& snap, bool last, const TickObserver& observer);

  Scenario scenario_;
  VirtualStructure vs_;
  std::vector<UnicycleState> states_;
  std::vector<FormationController2D> controllers_;
  std::vector<Unicycle3DState> states_3d_;
  std::vector<FormationController3D> controllers_3d_;
  long tick_ = 0;
  int formation_index_ = -1;
};

}  // namespace swarm

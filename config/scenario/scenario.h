#pragma once
// A whole run, as plain structs: leaders, agents, formations and when they change.
// Loaded and validated from YAML by scenario_loader.h; composed by Simulation.

#include <string>
#include <vector>

#include "agent/control/formation_controller.h"
#include "agent/control/formation_controller3d.h"
#include "agent/control/input_disturbance.h"
#include "agent/control/unicycle.h"
#include "agent/control/unicycle3d.h"
#include "config/scenario/surveillance.h"
#include "coordinator/plan/formation.h"
#include "coordinator/plan/membership.h"
#include "coordinator/plan/slot_assignment.h"
#include "leader/structure/virtual_structure.h"

namespace swarm {

struct FormationChange {
  double t = 0.0;  ///< s; applied from tick llround(t / dt)
  Formation formation;
};

/// A fault a realtime run's launcher injects (the scenario's `faults`): at run time t,
/// kill (SIGKILL) or restart a process, or stop it (SIGSTOP) for `for_s` seconds. The
/// coordinator is killed and restarted only (a stopped one would leave a gap in the
/// recording that nothing marks).
struct FaultSpec {
  enum class Action { kKill, kRestart, kStop };
  enum class Target { kAgent, kLeader, kCoordinator };
  double t = 0.0;
  Action action = Action::kKill;
  Target target = Target::kLeader;
  int agent = 0;       ///< kAgent: the agent (1..N); 0 otherwise
  double for_s = 0.0;  ///< kStop: how long
};
const char* FaultActionName(FaultSpec::Action a);
/// "agent", "leader", "coordinator".
const char* FaultTargetName(FaultSpec::Target t);

struct Scenario {
  std::string name;
  double dt = 0.01;         ///< control period, s
  double duration = 10.0;   ///< s
  int record_every = 1;     ///< write one row per agent every this many ticks
  double tolerance = 1e-3;  ///< pos_err threshold for the settle time, m
  /// Realtime runs: what the coordinator does when an agent is lost (`on_agent_loss`).
  AgentLossPolicy on_agent_loss = AgentLossPolicy::kRespace;
  /// 2D: `agents` and `controller` are used; 3D: `agents_3d` and `controller_3d` (and
  /// `agents` stays empty).
  AgentModel model = AgentModel::k2D;
  ControllerOptions controller;
  ControllerOptions3D controller_3d;
  /// What the plants execute beyond the commands (zero: the nominal plant).
  InputDisturbance disturbance;
  VirtualStructureParams leader;
  VirtualStructureState leader_initial;
  std::vector<UnicycleState> agents;       ///< 2D: agent i (1-based) is agents[i-1]
  std::vector<Unicycle3DState> agents_3d;  ///< 3D: agent i (1-based) is agents_3d[i-1]
  Formation formation;                     ///< the formation at t = 0
  std::vector<FormationChange> reshapes;   ///< strictly increasing t in (0, duration)
  std::vector<FaultSpec> faults;           ///< nondecreasing t in [0, duration)
  /// Which agent takes which slot at each reshape (AssignFormation, from the formation in
  /// force): by id (the paper, the default) or by least total squared travel. The CLI's
  /// reshapes take it too unless `reshape --assign` says otherwise.
  AssignmentPolicy assignment = AssignmentPolicy::kFixed;
  /// Chapter IV runs: VL1 is the ground target; `leader` and `formation` derive from it.
  SurveillanceSetup surveillance;

  /// Number of agents of the run's model.
  std::size_t AgentCount() const {
    return model == AgentModel::k3D ? agents_3d.size() : agents.size();
  }
  long TickCount() const;       ///< number of steps: llround(duration / dt)
  long TickOf(double t) const;  ///< llround(t / dt)
};

}  // namespace swarm

#pragma once
// The in-process runner: every agent of a scenario, the virtual structure and the
// formation schedule, in lockstep. One tick k (t_k = k dt):
//   1. apply the formation change scheduled at tick k, if any (its slots, assigned to the
//      agents from the formation in force by the scenario's policy, AssignFormation, are
//      offered to every agent as epoch k' + 1 for the k'-th change);
//   2. snapshot the leaders at t_k;
//   3. every agent's core evaluates its law on (z_k, leaders_k), reports it and steps its
//      plant by dt (RK4, input held);
//   4. the VS steps by dt.
// The agents are the AgentCore objects the agent processes step (MakeAgentCore from the
// scenario), fed the same leaders, times and slots, so a lockstep distributed run
// reproduces this one by construction.
//
// For large 2D studies RunnerOptions::batch steps the agents instead through AgentBatch2D
// (sim/runner/agent_batch.h: laid out for the vector unit, on RunnerOptions::threads
// threads), equal to the per-agent path to about 1e-12, not to the bit.

#include <functional>
#include <memory>
#include <vector>

#include "agent/control/agent_core.h"
#include "config/scenario/scenario.h"
#include "leader/structure/virtual_structure.h"
#include "sim/record/run_samples.h"
#include "sim/runner/agent_batch.h"

namespace swarm {

/// How the in-process runner steps its agents.
struct RunnerOptions {
  /// The AgentCore objects one by one (false: the default, what lockstep processes equal
  /// byte for byte) or AgentBatch2D (2D runs only).
  bool batch = false;
  /// Threads of the batch (>= 1).
  int threads = 1;
};

class Simulation {
 public:
  /// Throws std::invalid_argument for a slot count other than the agent count, and for
  /// options.batch on a run the batch refuses (AgentBatchRefusal) or threads < 1.
  explicit Simulation(const Scenario& scenario, const RunnerOptions& options = {});

  const Scenario& scenario() const { return scenario_; }
  long tick() const { return tick_; }
  double time() const { return static_cast<double>(tick_) * scenario_.dt; }
  bool done() const { return tick_ > scenario_.TickCount(); }
  /// Index into scenario().reshapes of the formation in force (-1: the initial one).
  int formation_index() const { return formation_index_; }
  /// The formation in force as the agents hold it: agent i has slots[i-1] (with
  /// `assignment: min_travel` a permutation of the scenario's).
  const Formation& formation() const { return formations_.back(); }
  /// The formation epoch in force: 0 for the initial formation, i + 1 for reshapes[i].
  std::uint32_t epoch() const { return static_cast<std::uint32_t>(formation_index_ + 1); }

  /// Observers of one tick, each optional, called in this order.
  struct TickObserver {
    /// A formation change takes effect at this tick (before its samples).
    std::function<void(const Formation&)> on_formation;
    std::function<void(const LeaderSnapshot&)> on_leaders;
    /// Every agent's report, in id order (2D and 3D runs alike: see AgentSample). The
    /// report is reused for the next agent: valid during the call only (copy to keep).
    std::function<void(const AgentSample&)> on_agent;
  };

  /// Runs one tick. The last tick (k = TickCount) is reported like every other; what it
  /// steps to lies past the run and is never reported.
  void Tick(const TickObserver& observer = {});

  /// The agents' cores, agent i (1-based) at [i - 1] (empty with RunnerOptions::batch).
  const std::vector<AgentCore>& agents() const { return agents_; }
  /// The batch stepping the agents (nullptr without RunnerOptions::batch).
  const AgentBatch2D* batch() const { return batch_.get(); }

 private:
  Scenario scenario_;
  VirtualStructure vs_;
  std::vector<AgentCore> agents_;
  std::unique_ptr<AgentBatch2D> batch_;  // instead of agents_ with RunnerOptions::batch
  AgentTickReport report_;               // each agent's row in turn, handed to the observer
  long tick_ = 0;
  int formation_index_ = -1;
  std::vector<Formation> formations_;  ///< by epoch, as assigned; the last is in force
};

}  // namespace swarm

#include "sim/runner/simulation.h"

#include <stdexcept>

#include "agent/setup/agent_factory.h"
#include "coordinator/plan/slot_assignment.h"

namespace swarm {
namespace {

void OfferFormation(std::vector<AgentCore>& agents, std::uint32_t epoch,
                    const Formation& formation) {
  for (std::size_t i = 0; i < agents.size(); ++i) {
    agents[i].OfferSlot(AssignSlot(epoch, formation.name, formation.slots[i]));
  }
}

}  // namespace

Simulation::Simulation(const Scenario& scenario, const RunnerOptions& options)
    : scenario_(scenario), vs_(scenario.leader, scenario.leader_initial) {
  if (scenario.formation.slots.size() != scenario.AgentCount()) {
    throw std::invalid_argument("Simulation: slot count != agent count");
  }
  formations_.push_back(scenario.formation);
  if (options.batch) {
    batch_ = std::make_unique<AgentBatch2D>(scenario, options.threads);
    batch_->Track(epoch(), formation().slots);
    return;
  }
  agents_.reserve(scenario.AgentCount());
  for (std::size_t i = 0; i < scenario.AgentCount(); ++i) {
    agents_.push_back(MakeAgentCore(scenario, static_cast<int>(i) + 1));
  }
  OfferFormation(agents_, epoch(), formation());
}

void Simulation::Tick(const TickObserver& observer) {
  const auto next = static_cast<std::size_t>(formation_index_ + 1);
  if (next < scenario_.reshapes.size() && scenario_.TickOf(scenario_.reshapes[next].t) == tick_) {
    // From the slots in force, as the coordinator does (coordinator_daemon.cpp
    // StartReshape): the same pure function of the same formations.
    formations_.push_back(
        AssignFormation(formation(), scenario_.reshapes[next].formation, scenario_.assignment));
    ++formation_index_;
    if (batch_) {
      batch_->Track(epoch(), formation().slots);
    } else {
      OfferFormation(agents_, epoch(), formation());
    }
    if (observer.on_formation) observer.on_formation(formation());
  }
  const LeaderSnapshot snap = vs_.Snapshot();
  if (observer.on_leaders) observer.on_leaders(snap);
  const StepLeaders leaders(Leaders3DFromSnapshot(snap));
  const double t = time();
  if (batch_) {
    const bool report = static_cast<bool>(observer.on_agent);
    batch_->Step(leaders, t, scenario_.dt, report);
    if (report) {
      for (std::size_t i = 0; i < batch_->size(); ++i) observer.on_agent(batch_->Report(i));
    }
    vs_.Step(scenario_.dt);
    ++tick_;
    return;
  }
  for (AgentCore& agent : agents_) {
    agent.Step(epoch(), leaders, t, scenario_.dt, report_);
    if (observer.on_agent) observer.on_agent(report_);
  }
  vs_.Step(scenario_.dt);
  ++tick_;
}

}  // namespace swarm

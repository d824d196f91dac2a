#include "sim/runner/simulation.h"

#include <stdexcept>

namespace swarm {

Simulation::Simulation(const Scenario& scenario)
    : scenario_(scenario),
      vs_(scenario.leader, scenario.leader_initial),
      states_(scenario.agents),
      states_3d_(scenario.agents_3d) {
  if (scenario.formation.slots.size() != scenario.AgentCount()) {
    throw std::invalid_argument("Simulation: slot count != agent count");
  }
  if (scenario.model == AgentModel::k3D) {
    if (!scenario.agents.empty()) throw std::invalid_argument("Simulation: 2D agents in a 3D run");
    controllers_3d_.reserve(states_3d_.size());
    for (const Slot& slot : scenario.formation.slots) {
      controllers_3d_.emplace_back(scenario.controller_3d, SlotVector3D(slot));
    }
    return;
  }
  if (!scenario.agents_3d.empty()) throw std::invalid_argument("Simulation: 3D agents in a 2D run");
  controllers_.reserve(states_.size());
  for (const Slot& slot : scenario.formation.slots) {
    controllers_.emplace_back(scenario.controller, slot);
  }
}

const Formation& Simulation::formation() const {
  return formation_index_ < 0
             ? scenario_.formation
             : scenario_.reshapes[static_cast<std::size_t>(formation_index_)].formation;
}

void Simulation::ApplyFormation(const Formation& formation) {
  for (std::size_t i = 0; i < controllers_.size(); ++i) controllers_[i].SetSlot(formation.slots[i]);
  for (std::size_t i = 0; i < controllers_3d_.size(); ++i) {
    controllers_3d_[i].SetSlot(SlotVector3D(formation.slots[i]));
  }
}

void Simulation::TickAgents3D(const LeaderSnapshot& snap, bool last, const TickObserver& observer) {
  const LeaderGeometry3D geometry = ComputeLeaderGeometry3D(Leaders3DFromSnapshot(snap));
  for (std::size_t i = 0; i < states_3d_.size(); ++i) {
    const ControlOutput3D out = controllers_3d_[i].Compute(states_3d_[i], geometry);
    if (observer.on_agent_3d) {
      observer.on_agent_3d(AgentSample3D{static_cast<int>(i) + 1, states_3d_[i], out});
    }
    if (!last) states_3d_[i] = StepUnicycle3DRk4(states_3d_[i], out.input, scenario_.dt);
  }
}

void Simulation::Tick(const TickObserver& observer) {
  const auto next = static_cast<std::size_t>(formation_index_ + 1);
  if (next < scenario_.reshapes.size() && scenario_.TickOf(scenario_.reshapes[next].t) == tick_) {
    ++formation_index_;
    ApplyFormation(scenario_.reshapes[next].formation);
    if (observer.on_formation) observer.on_formation(scenario_.reshapes[next].formation);
  }
  const LeaderSnapshot snap = vs_.Snapshot();
  if (observer.on_leaders) observer.on_leaders(snap);
  const bool last = tick_ == scenario_.TickCount();
  if (scenario_.model == AgentModel::k3D) {
    TickAgents3D(snap, last, observer);
    if (!last) vs_.Step(scenario_.dt);
    ++tick_;
    return;
  }
  const LeaderGeometry geometry = ComputeLeaderGeometry(snap.leaders);
  for (std::size_t i = 0; i < states_.size(); ++i) {
    const ControlOutput out = controllers_[i].Compute(states_[i], geometry);
    const bool detected = scenario_.surveillance.enabled &&
                          Detects(states_[i].Position(), states_[i].theta, snap.leaders.vl1.p,
                                  scenario_.surveillance.sensor);
    if (observer.on_agent) {
      observer.on_agent(AgentSample{static_cast<int>(i) + 1, states_[i], out, detected});
    }
    if (last) continue;
    const UnicycleInput executed =
        scenario_.disturbance.Zero()
            ? out.input
            : Disturbed(out.input,
                        DisturbanceAt(scenario_.disturbance, static_cast<int>(i) + 1, time()));
    states_[i] = StepUnicycleRk4(states_[i], executed, scenario_.dt);
  }
  if (!last) vs_.Step(scenario_.dt);
  ++tick_;
}

}  // namespace swarm

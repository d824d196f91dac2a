#pragma once
// The agent core a scenario describes: the one place where a run's model (2D or 3D)
// picks the plant and law, for the agent process and the in-process runner alike.
// Layer 1: the agent core (layer 0) configured from the scenario model (no YAML, no DDS).

#include "agent/control/agent_core.h"
#include "config/scenario/scenario.h"

namespace swarm {

/// The core of agent `id` (1-based) of `scenario`: its initial state, the scenario's
/// controller options of its model, the scenario's input disturbance and, in surveillance
/// runs, the sensor that reports whether the target is seen. Throws
/// std::invalid_argument for an id outside 1..AgentCount() or a scenario that lists agents
/// of the other model too.
AgentCore MakeAgentCore(const Scenario& scenario, int id);

}  // namespace swarm

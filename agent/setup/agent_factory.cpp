#include "agent/setup/agent_factory.h"

#include <optional>
#include <stdexcept>
#include <string>

namespace swarm {

AgentCore MakeAgentCore(const Scenario& scenario, int id) {
  if (id < 1 || static_cast<std::size_t>(id) > scenario.AgentCount()) {
    throw std::invalid_argument("MakeAgentCore: agent " + std::to_string(id) +
                                " is not among the scenario's agents 1.." +
                                std::to_string(scenario.AgentCount()));
  }
  const auto index = static_cast<std::size_t>(id - 1);
  if (scenario.model == AgentModel::k3D) {
    if (!scenario.agents.empty())
      throw std::invalid_argument("MakeAgentCore: 2D agents in a 3D run");
    return MakeAgentCore3D(id, scenario.agents_3d[index], scenario.controller_3d,
                           scenario.disturbance);
  }
  if (!scenario.agents_3d.empty())
    throw std::invalid_argument("MakeAgentCore: 3D agents in a 2D run");
  std::optional<SensorParams> sensor;
  if (scenario.surveillance.enabled) sensor = scenario.surveillance.sensor;
  return MakeAgentCore2D(id, scenario.agents[index], scenario.controller, scenario.disturbance,
                         sensor);
}

}  // namespace swarm

#pragma once
// Scenario and formation files in, validated Scenario and Formation out: the only users of
// yaml-cpp are this loader and its toolkit (yaml_reader.h). Every violation becomes one
// message naming the file, line and column, the key path, the value and the rule, e.g.
//   my_run.yaml:12:7: agents[3].v = nan: must be finite
// All violations of a file are collected and thrown together as a ConfigError.

#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "config/scenario/config_error.h"
#include "config/scenario/scalar_text.h"
#include "config/scenario/scenario.h"
#include "coordinator/plan/formation.h"

namespace swarm {

/// Most agents a scenario may hold.
inline constexpr int kMaxScenarioAgents = 100000;

/// Loads and validates a scenario file. `agent_count` (a process's -n) overrides the count
/// of generated agents and must equal the length of an explicit agent list. Throws
/// ConfigError.
Scenario LoadScenarioFile(const std::string& path, std::optional<int> agent_count = std::nullopt);
/// Same from YAML text; `source` names it in messages.
Scenario ParseScenario(const std::string& yaml_text, const std::string& source,
                       std::optional<int> agent_count = std::nullopt);

/// Loads a formation file ({name: ..., slots: [{d: ..., alpha: ...}, ...]}; 3D slots may
/// also be {d, alpha, z} or {b: [x, y, z]}) or a built-in name, validated for
/// `agent_count` agents of `model`. Throws ConfigError.
Formation LoadFormationFile(const std::string& path, int agent_count,
                            AgentModel model = AgentModel::k2D);
Formation ParseFormation(const std::string& yaml_text, const std::string& source, int agent_count,
                         AgentModel model = AgentModel::k2D);

}  // namespace swarm

#pragma once
// The repository's scenarios, loaded for a test (the tests of the loader, the runner and
// the runs). Apart from test_support.h because it links the YAML loader, which the math
// tests must not.

#include <string>

#include "config/scenario/scenario.h"

namespace swarm::test_support {

/// LoadScenarioFile(ConfigPath(name)), e.g. LoadConfigScenario("table1_hexagon.yaml").
/// Throws ConfigError like the loader.
Scenario LoadConfigScenario(const std::string& name);

}  // namespace swarm::test_support

#include "tests/support/scenarios.h"

#include "config/scenario/scenario_loader.h"
#include "tests/support/test_support.h"

namespace swarm::test_support {

Scenario LoadConfigScenario(const std::string& name) { return LoadScenarioFile(ConfigPath(name)); }

}  // namespace swarm::test_support

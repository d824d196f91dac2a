#include "idl/shell.h"

#include <time.h>

#include <iostream>

#include "sim/scenario_loader.h"

namespace swarm::shell {

dds::RunClock RunOptions::Clock() const {
  return clock == "realtime" ? dds::RunClock::kRealtime : dds::RunClock::kLockstep;
}

void AddRunOptions(CLI::App& app, RunOptions& o) {
  app.add_option("--scenario", o.scenario, "scenario YAML file")->required();
  app.add_option("-n,--agents", o.agent_count, "number of agents (default: the scenario's)")
      ->check(CLI::Range(1, kMaxScenarioAgents));
  app.add_option("--clock", o.clock, "lockstep (reproducible) or realtime (wall clock)")
      ->check(CLI::IsMember({"lockstep", "realtime"}));
  app.add_option("--rate", o.rate_hz, "loop rate of the realtime clock, Hz")
      ->check(CLI::Range(0.1, 10000.0));
  AddDomainOption(app, o.domain);
}

void AddDomainOption(CLI::App& app, std::optional<std::uint32_t>& domain) {
  app.add_option("--domain", domain, "DDS domain id (default: $SWARM_DOMAIN, else 0)")
      ->check(CLI::Range(0u, dds::kMaxDomainId));
}

std::uint32_t ResolveDomain(const std::optional<std::uint32_t>& domain) {
  const std::uint32_t from_env = dds::ConfigureFromEnvironment(0);
  return domain.value_or(from_env);
}

Scenario LoadRunScenario(const RunOptions& options) {
  return LoadScenarioFile(options.scenario, options.agent_count);
}

std::int64_t MonotonicNs() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}

int RunMain(const char* program, const std::function<int()>& body) {
  try {
    return body();
  } catch (const ConfigError& e) {
    std::cerr << e.what() << '\n' << program << ": invalid configuration\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << program << ": " << e.what() << '\n';
    return 1;
  }
}

}  // namespace swarm::shell

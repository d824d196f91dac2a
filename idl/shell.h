#pragma once
// What every process shell shares: the run options (scenario, agent count, clock, rate,
// domain), loading the scenario, the monotonic clock, and the catch-once main wrapper.

#include <CLI/CLI.hpp>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>

#include "idl/dds.h"
#include "sim/scenario.h"

namespace swarm::shell {

struct RunOptions {
  std::string scenario;
  std::optional<int> agent_count;  ///< -n; default: the scenario's
  std::string clock = "lockstep";  ///< "lockstep" or "realtime"
  double rate_hz = 20.0;           ///< realtime loop rate
  std::optional<std::uint32_t> domain;

  dds::RunClock Clock() const;
};

/// Adds --scenario, -n, --clock, --rate, --domain to `app`.
void AddRunOptions(CLI::App& app, RunOptions& options);
/// Adds --domain only (CLI clients).
void AddDomainOption(CLI::App& app, std::optional<std::uint32_t>& domain);

/// Points Cyclone at the loopback config if CYCLONEDDS_URI is unset, and returns the
/// domain: --domain, else $SWARM_DOMAIN, else 0. Throws std::invalid_argument on a bad id.
std::uint32_t ResolveDomain(const std::optional<std::uint32_t>& domain);

/// Loads the scenario with the -n override; throws ConfigError.
Scenario LoadRunScenario(const RunOptions& options);

/// CLOCK_MONOTONIC in ns (system-wide on Linux, so comparable between processes).
std::int64_t MonotonicNs();

/// Runs `body`, turning an escaping exception into one line on stderr naming the
/// program and exit status 1 (ConfigError: status 2). The only catch of a process.
int RunMain(const char* program, const std::function<int()>& body);

}  // namespace swarm::shell

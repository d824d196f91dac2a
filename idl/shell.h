#pragma once
// What every process shell shares: the run options (scenario, agent count, clock, rate,
// domain), loading the scenario, the monotonic clock, and the catch-once main wrapper.

#include <CLI/CLI.hpp>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>

#include "idl/dds.h"
#include "idl/discovery.h"
#include "config/scenario/scenario.h"

namespace swarm::shell {

struct RunOptions {
  std::string scenario;
  std::optional<int> agent_count;  ///< -n; default: the scenario's
  std::string clock = "lockstep";  ///< "lockstep" or "realtime"
  double rate_hz = 20.0;           ///< realtime loop rate
  std::optional<std::uint32_t> domain;
  std::optional<std::string> discovery;  ///< "star" or "mesh"; default $SWARM_DISCOVERY, star

  dds::RunClock Clock() const;
};

/// Adds --scenario, -n, --clock, --rate, --domain, --discovery to `app`.
void AddRunOptions(CLI::App& app, RunOptions& options);
/// Adds --domain and --discovery only (CLI clients).
void AddDomainOption(CLI::App& app, std::optional<std::uint32_t>& domain,
                     std::optional<std::string>& discovery);

/// The domain: --domain, else $SWARM_DOMAIN, else 0. Throws std::invalid_argument on a bad
/// id.
std::uint32_t ResolveDomain(const std::optional<std::uint32_t>& domain);
/// The discovery mode: --discovery, else $SWARM_DISCOVERY, else star. Throws
/// std::invalid_argument on an unknown name.
dds::DiscoveryMode ResolveDiscovery(const std::optional<std::string>& discovery);

/// The Cyclone configuration text a process of `role` uses: the generated XML of
/// idl/discovery.h, followed by $SWARM_DDS_CONFIG_EXTRA if that is set (XML fragments or
/// file:// URIs applied on top, e.g. <Tracing>). CYCLONEDDS_URI is not used. Throws
/// std::invalid_argument naming the domain and the rule if the domain's ports would
/// collide (dds::CheckDomain).
std::string DdsConfigFor(dds::ProcessRole role, std::uint32_t domain, dds::DiscoveryMode mode);

/// Creates the process's DDS domain with DdsConfigFor(role, ...); participants of the
/// process are then created on Domain::Id().
dds::Domain OpenDomain(dds::ProcessRole role, const std::optional<std::uint32_t>& domain,
                       const std::optional<std::string>& discovery);
inline dds::Domain OpenDomain(dds::ProcessRole role, const RunOptions& options) {
  return OpenDomain(role, options.domain, options.discovery);
}

/// Loads the scenario with the -n override; throws ConfigError.
Scenario LoadRunScenario(const RunOptions& options);

/// CLOCK_MONOTONIC in ns (system-wide on Linux, so comparable between processes).
std::int64_t MonotonicNs();

/// Runs `body`, turning an escaping exception into one line on stderr naming the
/// program and exit status 1 (ConfigError: status 2). The only catch of a process.
int RunMain(const char* program, const std::function<int()>& body);

}  // namespace swarm::shell

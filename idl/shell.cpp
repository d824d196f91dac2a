#include "idl/shell.h"

#include <time.h>

#include <charconv>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <stdexcept>

#include "config/scenario/scenario_loader.h"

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
  AddDomainOption(app, o.domain, o.discovery);
  AddLogLevelOption(app, o.log_level);
}

void AddDomainOption(CLI::App& app, std::optional<std::uint32_t>& domain,
                     std::optional<std::string>& discovery) {
  app.add_option("--domain", domain, "DDS domain id (default: $SWARM_DOMAIN, else 0)")
      ->check(CLI::Range(0u, dds::kMaxDomainId));
  app.add_option("--discovery", discovery,
                 "star (agents discover only the leader and the coordinator) or mesh "
                 "(all-to-all multicast); default: $SWARM_DISCOVERY, else star")
      ->check(CLI::IsMember({"star", "mesh"}));
}

std::uint32_t ParseDomainId(std::string_view text, std::string_view what) {
  std::uint32_t value = 0;
  const char* const first = text.data();
  const char* const last = text.data() + text.size();
  const auto [end, ec] = std::from_chars(first, last, value);
  if (text.empty() || ec != std::errc() || end != last || value > dds::kMaxDomainId) {
    throw std::invalid_argument(std::string(what) + " = '" + std::string(text) +
                                "': must be an integer in [0, " +
                                std::to_string(dds::kMaxDomainId) + "]");
  }
  return value;
}

std::uint32_t DomainIdFromEnvironment(std::uint32_t fallback) {
  const char* const text = std::getenv("SWARM_DOMAIN");
  if (text == nullptr || *text == '\0') {
    if (fallback > dds::kMaxDomainId) {
      throw std::invalid_argument("fallback domain id = " + std::to_string(fallback) +
                                  ": must be an integer in [0, " +
                                  std::to_string(dds::kMaxDomainId) + "]");
    }
    return fallback;
  }
  return ParseDomainId(text, "SWARM_DOMAIN");
}

std::uint32_t ResolveDomain(const std::optional<std::uint32_t>& domain) {
  return domain ? *domain : DomainIdFromEnvironment(0);
}

dds::DiscoveryMode ResolveDiscovery(const std::optional<std::string>& discovery) {
  if (discovery) return dds::ParseDiscoveryMode(*discovery, "--discovery");
  const char* env = std::getenv("SWARM_DISCOVERY");
  if (env != nullptr && *env != '\0') return dds::ParseDiscoveryMode(env, "SWARM_DISCOVERY");
  return dds::DiscoveryMode::kStar;
}

std::string DdsConfigFor(dds::ProcessRole role, std::uint32_t domain, dds::DiscoveryMode mode) {
  if (auto why = dds::CheckDomain(domain, mode, dds::EphemeralPortRange())) {
    throw std::invalid_argument(*why);
  }
  std::string config = dds::CycloneConfigXml(domain, mode, role);
  // Not CYCLONEDDS_URI: a whole second config (as the old loopback file was) would select
  // lo twice and Cyclone refuses that; additions are fragments such as <Tracing>.
  if (const char* extra = std::getenv("SWARM_DDS_CONFIG_EXTRA"); extra != nullptr && *extra) {
    config += ",";
    config += extra;
  }
  return config;
}

dds::Domain OpenDomain(dds::ProcessRole role, const std::optional<std::uint32_t>& domain,
                       const std::optional<std::string>& discovery) {
  const std::uint32_t id = ResolveDomain(domain);
  const dds::DiscoveryMode mode = ResolveDiscovery(discovery);
  try {
    return dds::Domain(id, DdsConfigFor(role, id, mode));
  } catch (const dds::DdsError& e) {
    // The usual cause: a hub's fixed port is held (a second coordinator/leader in the
    // domain, or a stale one).
    const auto index = dds::HubIndex(role);
    throw std::runtime_error(std::string(e.what()) + ": cannot open DDS domain " +
                             std::to_string(id) + " (" + std::string(dds::DiscoveryModeName(mode)) +
                             " discovery, role " + std::string(dds::ProcessRoleName(role)) + ")" +
                             (index && mode == dds::DiscoveryMode::kStar
                                  ? "; its fixed discovery port " +
                                        std::to_string(dds::UnicastDiscoveryPort(id, *index)) +
                                        " may be in use: is another run on this domain?"
                                  : ""));
  }
}

ProcessSession::ProcessSession(dds::ProcessRole role, const std::optional<std::uint32_t>& domain_id,
                               const std::optional<std::string>& discovery,
                               const std::string& identity,
                               const std::optional<std::string>& log_level)
    : log(identity, log_level),
      domain(OpenDomain(role, domain_id, discovery)),
      participant(domain.Id(), identity),
      stop_guard(participant) {
  signals.WakeOnSignal(stop_guard);
}

Scenario LoadRunScenario(const RunOptions& options) {
  return LoadScenarioFile(options.scenario, options.agent_count);
}

std::int64_t RunTiming::TickOf(double t) const noexcept { return std::llround(t / dt); }

RunTiming TimingOf(const RunOptions& options, const Scenario& scenario) {
  RunTiming timing;
  timing.clock = options.Clock();
  timing.dt = timing.Lockstep() ? scenario.dt : 1.0 / options.rate_hz;
  timing.last_tick = std::llround(scenario.duration / timing.dt);
  timing.period_ns = std::llround(timing.dt * 1e9);
  return timing;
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

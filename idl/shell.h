#pragma once
// What every process shell shares: the run options (scenario, agent count, clock, rate,
// domain) and the environment variables behind their defaults, loading the scenario, the
// run's timing, the monotonic clock, and the catch-once main wrapper.

#include <CLI/CLI.hpp>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>

#include "config/scenario/scenario.h"
#include "idl/dds.h"
#include "idl/discovery.h"
#include "idl/log.h"
#include "idl/signals.h"
#include "idl/topics.h"

namespace swarm::shell {

struct RunOptions {
  std::string scenario;
  std::optional<int> agent_count;  ///< -n; default: the scenario's
  std::string clock = "lockstep";  ///< "lockstep" or "realtime"
  double rate_hz = 20.0;           ///< realtime loop rate
  std::optional<std::uint32_t> domain;
  std::optional<std::string> discovery;  ///< "star" or "mesh"; default $SWARM_DISCOVERY, star
  std::optional<std::string> log_level;  ///< --log-level; default $SWARM_LOG_LEVEL, info

  dds::RunClock Clock() const;
};

/// Adds --scenario, -n, --clock, --rate, --domain, --discovery, --log-level to `app`.
void AddRunOptions(CLI::App& app, RunOptions& options);
/// Adds --domain and --discovery only (CLI clients).
void AddDomainOption(CLI::App& app, std::optional<std::uint32_t>& domain,
                     std::optional<std::string>& discovery);

/// Parses a decimal domain id in [0, dds::kMaxDomainId]. `what` names the source in the
/// error, e.g. "SWARM_DOMAIN = 'abc': must be an integer in [0, 232]"
/// (std::invalid_argument).
std::uint32_t ParseDomainId(std::string_view text, std::string_view what = "domain id");
/// The domain id from $SWARM_DOMAIN, or `fallback` if it is unset or empty.
std::uint32_t DomainIdFromEnvironment(std::uint32_t fallback = 0);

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

/// What every process shell sets up first, in this order: the signal watcher (before any
/// DDS thread exists, so signals reach it), its log (idl/log.h, lines named `identity`),
/// the process's domain (OpenDomain), its one participant, and a guard condition a
/// signal triggers, for the shell's waitset.
struct ProcessSession {
  ProcessSession(dds::ProcessRole role, const std::optional<std::uint32_t>& domain_id,
                 const std::optional<std::string>& discovery, const std::string& identity,
                 const std::optional<std::string>& log_level);
  ProcessSession(dds::ProcessRole role, const RunOptions& options, const std::string& identity)
      : ProcessSession(role, options.domain, options.discovery, identity, options.log_level) {}

  dds::SignalWatcher signals;
  ProcessLog log;  ///< before the domain, which may fail and say why
  dds::Domain domain;
  dds::Participant participant;
  dds::GuardCondition stop_guard;
};

/// Loads the scenario with the -n override; throws ConfigError.
Scenario LoadRunScenario(const RunOptions& options);

/// The run's timing, derived once from the clock, the rate and the scenario, for every
/// process of the run (leader, target, coordinator) alike.
struct RunTiming {
  dds::RunClock clock = dds::RunClock::kLockstep;
  /// Seconds per leader tick: the scenario's dt in lockstep (tick k is t = k dt, as in
  /// swarm-sim), 1/rate in realtime (agents sub-step the control law at the scenario's dt
  /// in between).
  double dt = 0.0;
  /// The leader's ticks are 0..last_tick: llround(duration / dt).
  std::int64_t last_tick = 0;
  /// Realtime: the wall-clock period of a tick, llround(dt * 1e9) ns (tick k falls due
  /// k periods after the start). Lockstep: the same number, unused by the pacing.
  std::int64_t period_ns = 0;

  bool Lockstep() const noexcept { return clock == dds::RunClock::kLockstep; }
  /// t = k dt.
  double TimeOf(std::int64_t tick) const noexcept { return static_cast<double>(tick) * dt; }
  /// The tick of time t: llround(t / dt) (a reshape scheduled at t lands on it).
  std::int64_t TickOf(double t) const noexcept;
};

RunTiming TimingOf(const RunOptions& options, const Scenario& scenario);

/// CLOCK_MONOTONIC in ns (system-wide on Linux, so comparable between processes).
std::int64_t MonotonicNs();

/// Runs `body`, turning an escaping exception into one line on stderr naming the
/// program and exit status 1 (ConfigError: status 2). The only catch of a process.
int RunMain(const char* program, const std::function<int()>& body);

}  // namespace swarm::shell

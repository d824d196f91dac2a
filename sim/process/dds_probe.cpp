// swarm-dds-probe: the DDS floor of scripts/bench_swarm. One publisher and N subscriber
// processes move LeaderState samples at the swarm's rate with the swarm's QoS and the
// Cyclone config of the swarm's roles (the publisher is configured as the leader, each
// subscriber as an agent), and nothing else: no control law, no AgentState, no slots.
// What its subscribers measure (take time - write time) is what DDS and the OS can do
// for N processes on this host, beside which the agents' latency is judged.
//
//   swarm-dds-probe pub --rate 20 --duration 30 [--domain D] [--discovery star|mesh]
//   swarm-dds-probe sub --out FILE [--domain D] [--discovery star|mesh]
//
// A subscriber runs until SIGTERM/SIGINT or the publisher's stop sample, then writes one
// line per sample to FILE: tick, take time (CLOCK_MONOTONIC ns), latency (ns).

#include <cstdio>
#include <fstream>
#include <mutex>
#include <string>
#include <vector>

#include "idl/command_line.h"
#include "idl/dds.h"
#include "idl/qos.h"
#include "idl/shell.h"
#include "idl/signals.h"
#include "idl/topics.h"

namespace swarm {
namespace {

struct ProbeOptions {
  std::optional<std::uint32_t> domain;
  std::optional<std::string> discovery;
  std::optional<std::string> log_level;
  double rate_hz = 20.0;
  double duration_s = 30.0;
  int subscribers = 0;
  double match_timeout_s = 120.0;
  std::string out;
};

// What both ends share: the process session in the role's config (signals, domain,
// participant, stop guard), the LeaderState topic, and a waitset woken by SIGINT/SIGTERM.
struct ProbeSession {
  ProbeSession(dds::ProcessRole role, const ProbeOptions& o, const std::string& identity)
      : process(role, o.domain, o.discovery, identity, o.log_level),
        topic(process.participant),
        waitset(process.participant) {
    waitset.Attach(process.stop_guard);
  }
  shell::ProcessSession process;
  dds::Topic<swarm_LeaderState> topic;
  dds::WaitSet waitset;
};

int Publish(const ProbeOptions& o) {
  ProbeSession session(dds::ProcessRole::kLeader, o, "swarm-dds-probe pub");
  auto& [process, topic, waitset] = session;
  const dds::SignalWatcher& signals = process.signals;
  dds::Writer<swarm_LeaderState> writer(topic, dds::LeaderStateQos(dds::RunClock::kRealtime));
  // Like the leader: the clock starts once every subscriber is matched.
  const std::int64_t match_deadline =
      shell::MonotonicNs() + static_cast<std::int64_t>(o.match_timeout_s * 1e9);
  while (writer.PublicationMatchedCount() < static_cast<std::uint32_t>(o.subscribers)) {
    if (signals.StopRequested()) return 0;
    if (shell::MonotonicNs() > match_deadline) {
      spdlog::error("{} of {} subscribers matched; giving up", writer.PublicationMatchedCount(),
                    o.subscribers);
      return 1;
    }
    waitset.Wait(DDS_MSECS(50));
  }
  spdlog::info("all {} subscribers matched", o.subscribers);
  const auto period = static_cast<std::int64_t>(1e9 / o.rate_hz);
  const auto last = static_cast<std::uint64_t>(o.duration_s * o.rate_hz);
  const std::int64_t start = shell::MonotonicNs();
  for (std::uint64_t k = 0; k <= last && !signals.StopRequested(); ++k) {
    const std::int64_t due = start + static_cast<std::int64_t>(k) * period;
    for (std::int64_t now = shell::MonotonicNs(); now < due && !signals.StopRequested();
         now = shell::MonotonicNs()) {
      waitset.Wait(due - now);
    }
    swarm_LeaderState s{};
    s.tick = k;
    s.t = static_cast<double>(k) / o.rate_hz;
    s.run_clock = swarm_RUN_CLOCK_REALTIME;
    s.stop = k == last;
    s.stamp_ns = due;
    s.sent_ns = shell::MonotonicNs();
    writer.Write(s);
  }
  spdlog::info("published {} samples", last + 1);
  return 0;
}

int Subscribe(const ProbeOptions& o) {
  ProbeSession session(dds::ProcessRole::kAgent, o, "swarm-dds-probe sub");
  auto& [process, topic, waitset] = session;
  const dds::SignalWatcher& signals = process.signals;
  dds::GuardCondition& stop = process.stop_guard;
  dds::Reader<swarm_LeaderState> reader(topic, dds::LeaderStateQos(dds::RunClock::kRealtime));
  struct Sample {
    std::uint64_t tick;
    std::int64_t taken_ns;
    std::int64_t latency_ns;
  };
  std::vector<Sample> samples;
  samples.reserve(1 << 16);
  std::vector<swarm_LeaderState> buffer;
  std::mutex mutex;
  bool done = false;
  {
    // Taken on the receive thread, as swarm-agent does in realtime: no thread hand-off.
    dds::DataAvailableListener listener(reader.Handle(), [&] {
      std::lock_guard<std::mutex> lock(mutex);
      reader.Take(buffer);
      const std::int64_t now = shell::MonotonicNs();
      for (const auto& s : buffer) {
        samples.push_back({s.tick, now, now - s.sent_ns});
        done = done || s.stop;
      }
      if (done) stop.Trigger();
    });
    while (!signals.StopRequested()) {
      waitset.Wait(DDS_SECS(1));
      std::lock_guard<std::mutex> lock(mutex);
      if (done) break;
    }
  }
  std::ofstream out(o.out);
  for (const Sample& s : samples) out << s.tick << ' ' << s.taken_ns << ' ' << s.latency_ns << '\n';
  if (!out) {
    spdlog::error("cannot write {}", o.out);
    return 1;
  }
  return 0;
}

}  // namespace
}  // namespace swarm

int main(int argc, char** argv) {
  return swarm::shell::RunMain("swarm-dds-probe", [&] {
    CLI::App app{"swarm-dds-probe: one publisher, N subscribers, LeaderState at the swarm's rate"};
    app.require_subcommand(1);
    swarm::ProbeOptions o;
    CLI::App* pub = app.add_subcommand("pub", "publish LeaderState samples");
    swarm::shell::AddDomainOption(*pub, o.domain, o.discovery);
    swarm::shell::AddLogLevelOption(*pub, o.log_level);
    pub->add_option("--rate", o.rate_hz, "Hz")->check(CLI::Range(0.1, 10000.0));
    pub->add_option("--duration", o.duration_s, "s of publishing")->check(CLI::Range(0.1, 3600.0));
    pub->add_option("--subscribers", o.subscribers, "wait for this many subscribers first")
        ->check(CLI::NonNegativeNumber);
    pub->add_option("--match-timeout", o.match_timeout_s, "s to wait for them")
        ->check(CLI::Range(0.1, 3600.0));
    CLI::App* sub = app.add_subcommand("sub", "take samples, write their latencies at exit");
    swarm::shell::AddDomainOption(*sub, o.domain, o.discovery);
    swarm::shell::AddLogLevelOption(*sub, o.log_level);
    sub->add_option("--out", o.out, "latency file")->required();
    if (auto exit_status = swarm::shell::ParseCommandLine(app, argc, argv)) return *exit_status;
    return *pub ? swarm::Publish(o) : swarm::Subscribe(o);
  });
}

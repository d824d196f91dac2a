#include "idl/discovery.h"

#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace swarm::dds {

namespace {

constexpr ProcessRole kAllRoles[] = {ProcessRole::kCoordinator, ProcessRole::kLeader,
                                     ProcessRole::kTarget, ProcessRole::kAgent,
                                     ProcessRole::kClient};
constexpr std::uint32_t kMaxDomain = 232;
constexpr const char* kHeartbeatInterval = "1 s";  // 7400 + 250 * 232 + ... stays below 65536

// The fixed ports a hub binds: unicast discovery and unicast data.
std::vector<int> HubPorts(std::uint32_t domain) {
  std::vector<int> ports;
  for (ProcessRole role : kAllRoles) {
    if (const auto index = HubIndex(role)) {
      ports.push_back(UnicastDiscoveryPort(domain, *index));
      ports.push_back(UnicastDiscoveryPort(domain, *index) - kUnicastDiscoveryOffset +
                      kUnicastDataOffset);
    }
  }
  return ports;
}

std::string Seconds(double s) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g s", s);
  return buf;
}

// The fixed ports a mode binds in `domain`: star, the hubs' unicast ports; mesh, the
// multicast discovery and data ports every process binds (shared, SO_REUSEADDR).
std::vector<int> FixedPorts(std::uint32_t domain, DiscoveryMode mode) {
  if (mode == DiscoveryMode::kStar) return HubPorts(domain);
  const int base = kPortBase + kDomainGain * static_cast<int>(domain);
  return {base + kMulticastDiscoveryOffset, base + kMulticastDataOffset};
}

// The first fixed port of `domain` inside `ephemeral`, if any.
std::optional<int> EphemeralFixedPort(std::uint32_t domain, DiscoveryMode mode,
                                      PortRange ephemeral) {
  for (int port : FixedPorts(domain, mode)) {
    if (ephemeral.Contains(port)) return port;
  }
  return std::nullopt;
}

}  // namespace

std::string_view DiscoveryModeName(DiscoveryMode mode) noexcept {
  return mode == DiscoveryMode::kStar ? "star" : "mesh";
}

std::string_view ProcessRoleName(ProcessRole role) noexcept {
  switch (role) {
    case ProcessRole::kCoordinator:
      return "coordinator";
    case ProcessRole::kLeader:
      return "leader";
    case ProcessRole::kTarget:
      return "target";
    case ProcessRole::kAgent:
      return "agent";
    case ProcessRole::kClient:
      return "client";
  }
  return "?";
}

DiscoveryMode ParseDiscoveryMode(std::string_view text, std::string_view what) {
  if (text == "star") return DiscoveryMode::kStar;
  if (text == "mesh") return DiscoveryMode::kMesh;
  throw std::invalid_argument(std::string(what) + " = '" + std::string(text) +
                              "': must be star (agents discover only the leader and the "
                              "coordinator) or mesh (all-to-all multicast discovery)");
}

ProcessRole ParseProcessRole(std::string_view text, std::string_view what) {
  for (ProcessRole role : kAllRoles) {
    if (text == ProcessRoleName(role)) return role;
  }
  throw std::invalid_argument(std::string(what) + " = '" + std::string(text) +
                              "': must be coordinator, leader, target, agent or client");
}

std::optional<int> HubIndex(ProcessRole role) noexcept {
  switch (role) {
    case ProcessRole::kCoordinator:
      return 0;
    case ProcessRole::kLeader:
      return 1;
    case ProcessRole::kTarget:
      return 2;
    case ProcessRole::kAgent:
    case ProcessRole::kClient:
      return std::nullopt;
  }
  return std::nullopt;
}

std::vector<ProcessRole> PeersOf(ProcessRole role) {
  switch (role) {
    case ProcessRole::kCoordinator:  // records the leader, commands it; records the target
      return {ProcessRole::kLeader, ProcessRole::kTarget};
    case ProcessRole::kLeader:  // takes commands from the coordinator; rides the target
      return {ProcessRole::kCoordinator, ProcessRole::kTarget};
    case ProcessRole::kTarget:
      return {ProcessRole::kCoordinator, ProcessRole::kLeader};
    case ProcessRole::kAgent:  // LeaderState from the leader, its slot from the coordinator
      return {ProcessRole::kCoordinator, ProcessRole::kLeader};
    case ProcessRole::kClient:  // every CLI request goes to the coordinator
      return {ProcessRole::kCoordinator};
  }
  return {};
}

int UnicastDiscoveryPort(std::uint32_t domain, int index) noexcept {
  return kPortBase + kDomainGain * static_cast<int>(domain) + kUnicastDiscoveryOffset +
         kParticipantGain * index;
}

PortRange EphemeralPortRange() {
  PortRange range{32768, 60999};
  std::ifstream in("/proc/sys/net/ipv4/ip_local_port_range");
  int first = 0;
  int last = 0;
  if (in >> first >> last && first > 0 && last >= first && last <= 65535) range = {first, last};
  return range;
}

std::optional<std::string> CheckDomain(std::uint32_t domain, DiscoveryMode mode,
                                       PortRange ephemeral) {
  const std::string name = "domain " + std::to_string(domain);
  if (domain > kMaxDomain) {
    return name + ": DDSI maps a domain to UDP ports 7400 + 250 x domain + ..., which must " +
           "stay below 65536: use 0.." + std::to_string(kMaxDomain);
  }
  // The fixed ports must not be in the range the kernel hands out to every ephemeral
  // socket (every spoke's, and everybody else's), or one may already be taken.
  if (const auto port = EphemeralFixedPort(domain, mode, ephemeral)) {
    const std::vector<int> ports = FixedPorts(domain, mode);
    const bool star = mode == DiscoveryMode::kStar;
    return name + ": " + std::string(DiscoveryModeName(mode)) + " discovery binds fixed ports " +
           std::to_string(ports.front()) + ".." + std::to_string(ports.back()) +
           (star ? " (the hubs: coordinator, leader, target)"
                 : " (the multicast ports every process binds)") +
           ", and port " + std::to_string(*port) + " lies in the kernel's ephemeral port range " +
           std::to_string(ephemeral.first) + ".." + std::to_string(ephemeral.last) +
           " (/proc/sys/net/ipv4/ip_local_port_range), from which any process's socket may " +
           "already hold it; " + std::string(DiscoveryModeName(mode)) +
           " domains usable here: " + UsableDomains(mode, ephemeral);
  }
  return std::nullopt;
}

std::string UsableDomains(DiscoveryMode mode, PortRange ephemeral) {
  std::string out;
  std::optional<std::uint32_t> run_start;
  auto close = [&](std::uint32_t last) {
    if (!out.empty()) out += ", ";
    out += std::to_string(*run_start) + (last == *run_start ? "" : ".." + std::to_string(last));
    run_start.reset();
  };
  for (std::uint32_t d = 0; d <= kMaxDomain; ++d) {
    const bool ok = !EphemeralFixedPort(d, mode, ephemeral);
    if (ok && !run_start) run_start = d;
    if (!ok && run_start) close(d - 1);
  }
  if (run_start) close(kMaxDomain);
  return out;
}

std::string CycloneConfigXml(std::uint32_t domain, DiscoveryMode mode, ProcessRole role) {
  std::ostringstream x;
  const bool star = mode == DiscoveryMode::kStar;
  const std::optional<int> hub = HubIndex(role);
  x << "<CycloneDDS xmlns=\"https://cdds.io/config\">\n"
    << "  <Domain id=\"" << domain << "\">\n"
    << "    <!-- swarmform " << DiscoveryModeName(mode) << " discovery, role "
    << ProcessRoleName(role) << " (generated: idl/discovery.cpp) -->\n"
    << "    <General>\n";
  if (star) {
    x << "      <Interfaces><NetworkInterface name=\"lo\"/></Interfaces>\n"
      << "      <AllowMulticast>false</AllowMulticast>\n";
  } else {
    // lo lacks the MULTICAST flag; forcing it keeps discovery multicast (all-to-all).
    x << "      <Interfaces><NetworkInterface name=\"lo\" multicast=\"true\"/></Interfaces>\n"
      << "      <AllowMulticast>true</AllowMulticast>\n";
  }
  x << "    </General>\n"
    << "    <Discovery>\n";
  if (star) {
    x << "      <ParticipantIndex>" << (hub ? std::to_string(*hub) : "none")
      << "</ParticipantIndex>\n"
      << "      <Peers>\n";
    for (ProcessRole peer : PeersOf(role)) {
      x << "        <Peer address=\"127.0.0.1:" << UnicastDiscoveryPort(domain, *HubIndex(peer))
        << "\"/>  <!-- " << ProcessRoleName(peer) << " -->\n";
    }
    x << "      </Peers>\n"
      << "      <SPDPInterval>" << Seconds(hub ? kHubSpdpIntervalS : kSpokeSpdpIntervalS)
      << "</SPDPInterval>\n";
  } else {
    x << "      <ParticipantIndex>none</ParticipantIndex>\n"
      << "      <SPDPInterval>" << Seconds(0.8 * kLeaseDurationS) << "</SPDPInterval>\n";
  }
  x << "      <LeaseDuration>" << Seconds(kLeaseDurationS) << "</LeaseDuration>\n"
    << "    </Discovery>\n";
  if (star) {
    x << "    <Internal>\n";
    if (hub) {
      // A hub takes every spoke's traffic, in bursts (all agents answer one leader tick,
      // hundreds start at once): the largest socket buffer the host allows
      // (net.core.rmem_max), so bursts queue instead of being dropped.
      x << "      <SocketReceiveBufferSize min=\"default\" max=\"4 MiB\"/>\n";
    } else {
      // A spoke has one peer set and little traffic: one receive thread serves all its
      // sockets (one thread fewer per agent).
      x << "      <MultipleReceiveThreads>false</MultipleReceiveThreads>\n";
    }
    // A reliable writer with unacknowledged data heartbeats every matched reader at this
    // interval, and each answers. For a hub's discovery writers every newly started agent
    // is unacknowledged data, so at the default 100 ms a start of N agents made O(N^2)
    // heartbeat/acknack traffic: at N = 500 the hubs' discovery sockets dropped ~100 000
    // datagrams and matching took 16 s after the leader started; at 1 s it took 7.3 s
    // (the spawn itself 6.6 s). First transmissions do not wait for it; repairs of a lost
    // datagram do (rare on loopback); lockstep runs took the same time (9.5 s, Table I).
    x << "      <HeartbeatInterval min=\"20 ms\" minsched=\"20 ms\" max=\"8 s\">"
      << kHeartbeatInterval << "</HeartbeatInterval>\n"
      << "    </Internal>\n";
  }
  x << "  </Domain>\n"
    << "</CycloneDDS>\n";
  return x.str();
}

}  // namespace swarm::dds

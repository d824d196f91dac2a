#pragma once
// Who discovers whom: the Cyclone DDS configuration of each swarmform process, generated
// from (domain, discovery mode, role). Pure C++ (no DDS): the processes hand the text to
// dds_create_domain (idl/dds.h), the launcher writes it into the run folder
// (`swarm-coordinator dds-config`), and the tests check it without starting DDS.
//
// Star discovery (the default) gives the transport the shape of the traffic
// (docs/processes.md, "Discovery"): an agent needs the two virtual leaders and its own
// slot, never another agent, so it discovers exactly the leader and the coordinator.
//   - Multicast is off. The hubs (coordinator, leader, target) sit at fixed participant
//     indices, so their unicast discovery ports follow from the domain id alone:
//       port = 7400 + kDomainGain * domain + 10 + kParticipantGain * index   (DDSI 9.6.1.1)
//   - Every other process (agents, CLI clients) takes ephemeral ports (ParticipantIndex
//     none) and sends its SPDP announcement only to the hubs it talks to (its Peers). A hub
//     answers at the address the announcement carries, so it learns its spokes without
//     knowing them in advance, and no spoke ever hears of another spoke. No index is
//     assigned to spokes, hence no ceiling on their number (the 120-per-domain limit of
//     ParticipantIndex auto does not apply) and no start-order race for indices.
//   - The hubs list each other as Peers: whichever starts later finds the others at once.
//     Spokes must start after the hubs they name (the launcher does), else their first
//     announcement goes nowhere and is only repeated at kSpokeSpdpInterval.
//   - Fixed ports can collide in two ways: with the next domain's ports (they cannot with
//     3 hub indices and the default gains), and with the kernel's ephemeral port range,
//     from which every spoke's sockets (of any run) are drawn: a fixed port inside it may
//     already be held by another process's socket. CheckDomain refuses those domains, for
//     mesh discovery too (its multicast ports 7400 + 250 d and + 1 are fixed as well).
// Mesh discovery is the previous all-to-all configuration (multicast SPDP, every process
// a proxy of every other), kept selectable so the contrast can be measured in one run.
//
// Other star settings (measured in scripts/bench_swarm, see docs/processes.md): spokes use
// one receive thread for all their sockets, hubs ask for socket receive buffers up to
// 4 MiB, and reliable writers heartbeat at 1 s (at 100 ms a start of N agents made O(N^2)
// heartbeat traffic into the hubs). Every participant has a discovery lease of
// kLeaseDurationS. Mesh keeps the earlier all-to-all settings unchanged, for comparison.

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace swarm::dds {

enum class DiscoveryMode { kStar, kMesh };
enum class ProcessRole { kCoordinator, kLeader, kTarget, kAgent, kClient };

/// "star" / "mesh".
std::string_view DiscoveryModeName(DiscoveryMode mode) noexcept;
/// "coordinator", "leader", "target", "agent", "client".
std::string_view ProcessRoleName(ProcessRole role) noexcept;
/// Parses "star" or "mesh"; throws std::invalid_argument naming `what`, the value and the
/// choices.
DiscoveryMode ParseDiscoveryMode(std::string_view text, std::string_view what);
/// Parses a role name; throws std::invalid_argument.
ProcessRole ParseProcessRole(std::string_view text, std::string_view what);

/// Cyclone's default port gains (kept: ddsperf and other tools find a domain where they
/// expect it).
inline constexpr int kPortBase = 7400;
inline constexpr int kDomainGain = 250;
inline constexpr int kParticipantGain = 2;
inline constexpr int kUnicastDiscoveryOffset = 10;  // d1
inline constexpr int kUnicastDataOffset = 11;       // d3
inline constexpr int kMulticastDiscoveryOffset = 0;
inline constexpr int kMulticastDataOffset = 1;

/// Discovery lease of every participant: how long a killed process's proxy lingers.
/// Failure detection does not wait for it: writers carry 1 s liveliness leases (idl/dds.h).
inline constexpr double kLeaseDurationS = 30.0;
/// How often a hub re-announces itself (0.8 x lease would be Cyclone's default cap).
inline constexpr double kHubSpdpIntervalS = 5.0;
/// How often a spoke re-announces itself to its hubs: the retry for an announcement lost
/// in a start burst (measured: 200 agents all alive in 31 s at 24 s, 15.9 s at 2 s).
inline constexpr double kSpokeSpdpIntervalS = 2.0;

/// The fixed participant index of a hub role; nullopt for spokes (agent, client).
std::optional<int> HubIndex(ProcessRole role) noexcept;
/// The hubs a role announces itself to (its Peers) in star discovery.
std::vector<ProcessRole> PeersOf(ProcessRole role);

/// Unicast discovery port of participant `index` in `domain` (may exceed 65535: check).
int UnicastDiscoveryPort(std::uint32_t domain, int index) noexcept;

/// A closed range of UDP ports.
struct PortRange {
  int first = 0;
  int last = 0;
  bool Contains(int port) const noexcept { return port >= first && port <= last; }
};

/// The kernel's ephemeral port range (/proc/sys/net/ipv4/ip_local_port_range), or Linux's
/// default 32768..60999 if it cannot be read.
PortRange EphemeralPortRange();

/// Why `domain` cannot be used with `mode` on this host, or nullopt if it can. Every
/// fixed port the mode binds (star: the hubs'; mesh: the multicast ports) must be <= 65535
/// and outside `ephemeral`.
/// The message names the domain, the ports and the rule, and the usable domains.
std::optional<std::string> CheckDomain(std::uint32_t domain, DiscoveryMode mode,
                                       PortRange ephemeral);
/// The domains CheckDomain accepts, as "0..101" (empty if none).
std::string UsableDomains(DiscoveryMode mode, PortRange ephemeral);

/// The Cyclone XML for `role` in `domain` with `mode` (a complete <CycloneDDS> document
/// for domain id `domain`). Call CheckDomain first; this does not validate.
std::string CycloneConfigXml(std::uint32_t domain, DiscoveryMode mode, ProcessRole role);

}  // namespace swarm::dds

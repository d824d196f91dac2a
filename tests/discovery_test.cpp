// Who discovers whom (idl/discovery.h): the generated Cyclone configs and the port rules.
// No DDS is started here; the star topology as processes see it is checked in
// tests/multiprocess/test_swarm.py (DiscoveryTest).

#include "idl/discovery.h"

#include <gtest/gtest.h>

#include <string>

namespace swarm::dds {
namespace {

constexpr PortRange kLinuxDefault{32768, 60999};

int Count(const std::string& text, const std::string& what) {
  int n = 0;
  for (auto pos = text.find(what); pos != std::string::npos; pos = text.find(what, pos + 1)) ++n;
  return n;
}

TEST(Discovery, PortArithmeticIsDdsiWithDefaultGains) {
  // 7400 + 250 d + 10 + 2 i (DDSI-RTPS 9.6.1.1; the ddsperf check of docs used domain 7).
  EXPECT_EQ(UnicastDiscoveryPort(7, 0), 9160);
  EXPECT_EQ(UnicastDiscoveryPort(0, 1), 7412);
  EXPECT_EQ(UnicastDiscoveryPort(34, 2), 15914);
}

TEST(Discovery, HubsHaveFixedDistinctIndicesSpokesNone) {
  EXPECT_EQ(HubIndex(ProcessRole::kCoordinator), 0);
  EXPECT_EQ(HubIndex(ProcessRole::kLeader), 1);
  EXPECT_EQ(HubIndex(ProcessRole::kTarget), 2);
  EXPECT_FALSE(HubIndex(ProcessRole::kAgent));
  EXPECT_FALSE(HubIndex(ProcessRole::kClient));
}

TEST(Discovery, AgentsAnnounceThemselvesToLeaderAndCoordinatorOnly) {
  const std::string xml = CycloneConfigXml(34, DiscoveryMode::kStar, ProcessRole::kAgent);
  EXPECT_NE(xml.find("<Domain id=\"34\">"), std::string::npos);
  EXPECT_NE(xml.find("<AllowMulticast>false</AllowMulticast>"), std::string::npos);
  EXPECT_NE(xml.find("<ParticipantIndex>none</ParticipantIndex>"), std::string::npos);
  EXPECT_EQ(Count(xml, "<Peer "), 2);
  EXPECT_NE(xml.find("127.0.0.1:15910"), std::string::npos);  // coordinator
  EXPECT_NE(xml.find("127.0.0.1:15912"), std::string::npos);  // leader
  EXPECT_EQ(xml.find("127.0.0.1:15914"), std::string::npos);  // not the target
}

TEST(Discovery, ClientsKnowOnlyTheCoordinator) {
  const std::string xml = CycloneConfigXml(20, DiscoveryMode::kStar, ProcessRole::kClient);
  EXPECT_EQ(Count(xml, "<Peer "), 1);
  EXPECT_NE(xml.find("127.0.0.1:" + std::to_string(UnicastDiscoveryPort(20, 0))),
            std::string::npos);
}

TEST(Discovery, HubsSitAtTheirIndexAndKnowEachOther) {
  const std::string xml = CycloneConfigXml(20, DiscoveryMode::kStar, ProcessRole::kLeader);
  EXPECT_NE(xml.find("<ParticipantIndex>1</ParticipantIndex>"), std::string::npos);
  EXPECT_NE(xml.find("127.0.0.1:" + std::to_string(UnicastDiscoveryPort(20, 0))),
            std::string::npos);
  EXPECT_NE(xml.find("127.0.0.1:" + std::to_string(UnicastDiscoveryPort(20, 2))),
            std::string::npos);
}

TEST(Discovery, MeshIsMulticastAllToAll) {
  for (ProcessRole role : {ProcessRole::kAgent, ProcessRole::kCoordinator}) {
    const std::string xml = CycloneConfigXml(150, DiscoveryMode::kMesh, role);
    EXPECT_NE(xml.find("<AllowMulticast>true</AllowMulticast>"), std::string::npos);
    EXPECT_NE(xml.find("multicast=\"true\""), std::string::npos);
    EXPECT_EQ(Count(xml, "<Peer "), 0);
  }
}

TEST(Discovery, StarRefusesDomainsWhoseHubPortsAreEphemeral) {
  EXPECT_FALSE(CheckDomain(0, DiscoveryMode::kStar, kLinuxDefault));
  EXPECT_FALSE(CheckDomain(101, DiscoveryMode::kStar, kLinuxDefault));     // 32660..32665
  const auto why = CheckDomain(102, DiscoveryMode::kStar, kLinuxDefault);  // 32910..
  ASSERT_TRUE(why);
  EXPECT_NE(why->find("domain 102"), std::string::npos) << *why;
  EXPECT_NE(why->find("ephemeral port range 32768..60999"), std::string::npos) << *why;
  EXPECT_NE(why->find("usable here: 0..101"), std::string::npos) << *why;
  // Above the last ephemeral port, star works again.
  EXPECT_FALSE(CheckDomain(232, DiscoveryMode::kStar, kLinuxDefault));
  EXPECT_EQ(UsableDomains(DiscoveryMode::kStar, kLinuxDefault), "0..101, 215..232");
}

TEST(Discovery, MeshRefusesDomainsWhoseMulticastPortsAreEphemeral) {
  // Mesh binds 7400 + 250 d (SPDP multicast) and + 1 (data multicast) in every process.
  EXPECT_FALSE(CheckDomain(101, DiscoveryMode::kMesh, kLinuxDefault));     // 32650, 32651
  const auto why = CheckDomain(150, DiscoveryMode::kMesh, kLinuxDefault);  // 44900
  ASSERT_TRUE(why);
  EXPECT_NE(why->find("mesh discovery binds fixed ports 44900..44901"), std::string::npos) << *why;
  EXPECT_EQ(UsableDomains(DiscoveryMode::kMesh, kLinuxDefault), "0..101, 215..232");
  // A host with a narrower ephemeral range leaves more domains.
  EXPECT_EQ(UsableDomains(DiscoveryMode::kMesh, PortRange{50000, 60999}), "0..170, 215..232");
}

TEST(Discovery, RefusesDomainsBeyondThePortSpace) {
  for (DiscoveryMode mode : {DiscoveryMode::kStar, DiscoveryMode::kMesh}) {
    const auto why = CheckDomain(233, mode, kLinuxDefault);
    ASSERT_TRUE(why);
    EXPECT_NE(why->find("65536"), std::string::npos) << *why;
  }
}

TEST(Discovery, ParsesNamesAndRefusesOthers) {
  EXPECT_EQ(ParseDiscoveryMode("star", "x"), DiscoveryMode::kStar);
  EXPECT_EQ(ParseDiscoveryMode("mesh", "x"), DiscoveryMode::kMesh);
  try {
    ParseDiscoveryMode("ring", "SWARM_DISCOVERY");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("SWARM_DISCOVERY = 'ring'"), std::string::npos);
  }
  EXPECT_EQ(ParseProcessRole("agent", "role"), ProcessRole::kAgent);
  EXPECT_THROW(ParseProcessRole("robot", "role"), std::invalid_argument);
}

}  // namespace
}  // namespace swarm::dds

// Multi-process: the scheme's O(1)-per-agent traffic as a tested property. Agent
// processes must read the leaders and their own slot, and never AgentState; checked from
// outside through DDS's built-in discovery topics (who subscribes to what), with the
// coordinator as the positive control. Also: every process exits 0 on SIGTERM; and the
// run cannot start before the recorder and every agent's AgentState writer know each
// other (the run's first reports must reach the recording): a fresh run's coordinator
// subscribes to the leader only once it knows every agent's writer, and an agent
// subscribes to the leader only once its writer knows a reader of its slot's participant.

#include <dds/dds.h>
#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "idl/dds.h"
#include "idl/qos.h"
#include "idl/shell.h"
#include "idl/topics.h"
#include "idl/wire.h"
#include "leader/structure/virtual_structure.h"
#include "tests/support/test_domains.h"
#include "tests/support/test_support.h"

namespace {

using Clock = std::chrono::steady_clock;

std::string Guid(const dds_guid_t& g) {
  return std::string(reinterpret_cast<const char*>(g.v), 16);
}

namespace dds = swarm::dds;

// What the start-up tests share: a mesh domain of their own (this test's participant is
// no spoke of a star) and a participant with the three topics, standing in for the
// processes a test leaves out.
struct StandIn {
  explicit StandIn(std::uint32_t domain_offset)
      : domain(Use(swarm::test_support::TopologyDomain(domain_offset))),
        participant(domain, "startup test"),
        slots(participant),
        states(participant),
        leaders(participant) {}
  static std::uint32_t Use(std::uint32_t domain) {
    setenv("SWARM_DOMAIN", std::to_string(domain).c_str(), 1);
    setenv("CYCLONEDDS_URI",
           ("file://" + swarm::test_support::ConfigPath("cyclonedds.xml")).c_str(), 1);
    setenv("SWARM_DISCOVERY", "mesh", 1);
    return domain;
  }
  const std::uint32_t domain;
  const std::string scenario = swarm::test_support::ConfigPath("table1_hexagon.yaml");
  const dds::Participant participant;
  const dds::Topic<swarm_FormationSlot> slots;
  const dds::Topic<swarm_AgentState> states;
  const dds::Topic<swarm_LeaderState> leaders;
};

TEST(Topology, AgentsNeverSubscribeToAgentState) {
  const auto domain = static_cast<int>(swarm::test_support::TopologyDomain());
  setenv("SWARM_DOMAIN", std::to_string(domain).c_str(), 1);
  setenv("CYCLONEDDS_URI", ("file://" + swarm::test_support::ConfigPath("cyclonedds.xml")).c_str(),
         1);
  // An outside observer sees who subscribes to what only with all-to-all discovery; star
  // discovery has its own test (tests/multiprocess/test_swarm.py DiscoveryTest).
  setenv("SWARM_DISCOVERY", "mesh", 1);
  const std::string scenario = swarm::test_support::ConfigPath("table1_hexagon.yaml");
  // Stopped by PID when the test ends, however it ends.
  std::vector<std::unique_ptr<swarm::test_support::BackgroundChild>> children;
  for (const std::vector<std::string>& argv :
       {std::vector<std::string>{SWARM_COORDINATOR_EXE, "run", "--scenario", scenario},
        std::vector<std::string>{SWARM_AGENT_EXE, "--scenario", scenario, "--id", "1"},
        std::vector<std::string>{SWARM_AGENT_EXE, "--scenario", scenario, "--id", "2"}}) {
    children.push_back(std::make_unique<swarm::test_support::BackgroundChild>(argv));
    ASSERT_TRUE(children.back()->started()) << argv[0];
  }

  const dds_entity_t participant =
      dds_create_participant(static_cast<dds_domainid_t>(domain), nullptr, nullptr);
  ASSERT_GT(participant, 0);
  const dds_entity_t participants =
      dds_create_reader(participant, DDS_BUILTIN_TOPIC_DCPSPARTICIPANT, nullptr, nullptr);
  const dds_entity_t subscriptions =
      dds_create_reader(participant, DDS_BUILTIN_TOPIC_DCPSSUBSCRIPTION, nullptr, nullptr);
  ASSERT_GT(participants, 0);
  ASSERT_GT(subscriptions, 0);

  std::map<std::string, std::string> identity;          // participant guid -> user data
  std::map<std::string, std::set<std::string>> topics;  // participant guid -> topics
  auto by_identity = [&] {
    std::map<std::string, std::set<std::string>> out;
    for (const auto& [guid, topic_set] : topics) {
      const auto it = identity.find(guid);
      if (it != identity.end()) out[it->second].insert(topic_set.begin(), topic_set.end());
    }
    return out;
  };
  const auto until = Clock::now() + std::chrono::seconds(30);
  std::map<std::string, std::set<std::string>> seen;
  while (Clock::now() < until) {
    void* samples[64] = {nullptr};
    dds_sample_info_t infos[64];
    int n = dds_read(participants, samples, infos, 64, 64);
    for (int i = 0; i < n; ++i) {
      if (!infos[i].valid_data) continue;
      const auto* p = static_cast<const dds_builtintopic_participant_t*>(samples[i]);
      void* data = nullptr;
      size_t size = 0;
      if (dds_qget_userdata(p->qos, &data, &size) && data != nullptr) {
        identity[Guid(p->key)] = std::string(static_cast<const char*>(data), size);
        dds_free(data);
      }
    }
    if (n > 0) dds_return_loan(participants, samples, n);
    void* subs[256] = {nullptr};
    dds_sample_info_t sub_infos[256];
    n = dds_read(subscriptions, subs, sub_infos, 256, 256);
    for (int i = 0; i < n; ++i) {
      if (!sub_infos[i].valid_data) continue;
      const auto* e = static_cast<const dds_builtintopic_endpoint_t*>(subs[i]);
      topics[Guid(e->participant_key)].insert(e->topic_name);
    }
    if (n > 0) dds_return_loan(subscriptions, subs, n);
    seen = by_identity();
    // An agent subscribes to LeaderState once it has its first slot: wait for both.
    if (seen["swarm-agent 1"].count("swarm_FormationSlot") &&
        seen["swarm-agent 2"].count("swarm_FormationSlot") &&
        seen["swarm-agent 1"].count("swarm_LeaderState") &&
        seen["swarm-agent 2"].count("swarm_LeaderState") &&
        seen["swarm-coordinator"].count("swarm_AgentState")) {
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  dds_delete(participant);

  for (const char* agent : {"swarm-agent 1", "swarm-agent 2"}) {
    ASSERT_TRUE(seen.count(agent)) << agent << " never discovered";
    EXPECT_TRUE(seen[agent].count("swarm_LeaderState")) << agent;
    EXPECT_TRUE(seen[agent].count("swarm_FormationSlot")) << agent;
    EXPECT_FALSE(seen[agent].count("swarm_AgentState")) << agent << " reads other agents' states";
  }
  // Positive control: the same check does see the coordinator's AgentState reader.
  EXPECT_TRUE(seen["swarm-coordinator"].count("swarm_AgentState"));

  for (auto& child : children) {
    const pid_t pid = child->pid();
    EXPECT_EQ(child->Stop(), 0) << "pid " << pid << " did not exit 0 on SIGTERM";
  }
}

// The coordinator's half: a fresh run's coordinator subscribes to the leaders (which the
// leader's start waits for) only once its AgentState reader knows every agent's writer:
// with 5 of table1_hexagon's 6 this participant's LeaderState writer stays unmatched,
// with the sixth it matches.
TEST(Startup, CoordinatorSubscribesToTheLeaderOnceItKnowsEveryAgentsWriter) {
  StandIn in(1);
  swarm::test_support::BackgroundChild coordinator(
      {SWARM_COORDINATOR_EXE, "run", "--scenario", in.scenario, "--clock", "realtime"});
  ASSERT_TRUE(coordinator.started());
  dds::Reader<swarm_FormationSlot> slots(in.slots, dds::SlotQos());
  ASSERT_TRUE(slots.WaitForWriters(1, DDS_SECS(20))) << "no coordinator";
  dds::Writer<swarm_LeaderState> leader(in.leaders, dds::LeaderStateQos(dds::RunClock::kRealtime));
  std::vector<std::unique_ptr<dds::Writer<swarm_AgentState>>> agents;
  for (int k = 0; k < 5; ++k) {
    agents.push_back(std::make_unique<dds::Writer<swarm_AgentState>>(
        in.states, dds::AgentStateQos(dds::RunClock::kRealtime)));
  }
  std::this_thread::sleep_for(std::chrono::seconds(2));
  EXPECT_EQ(leader.PublicationMatchedCount(), 0u)
      << "the coordinator subscribed to the leader knowing 5 of 6 agents' writers";
  agents.push_back(std::make_unique<dds::Writer<swarm_AgentState>>(
      in.states, dds::AgentStateQos(dds::RunClock::kRealtime)));
  EXPECT_TRUE(leader.WaitForReaders(1, DDS_SECS(10)));
  EXPECT_EQ(coordinator.Stop(), 0);
}

// The agent's half: with its slot from this test's participant but no AgentState reader
// there, the agent does not subscribe to LeaderState (this participant's LeaderState
// writer stays unmatched); once a reader exists, it does.
TEST(Startup, AgentStartsOnlyOnceItsWriterKnowsTheRecorder) {
  StandIn in(2);
  dds::Writer<swarm_FormationSlot> slot_writer(in.slots, dds::SlotQos());
  dds::Writer<swarm_LeaderState> leader_writer(in.leaders,
                                               dds::LeaderStateQos(dds::RunClock::kRealtime));
  swarm::test_support::BackgroundChild agent(
      {SWARM_AGENT_EXE, "--scenario", in.scenario, "--id", "1", "--clock", "realtime"});
  ASSERT_TRUE(agent.started());
  ASSERT_TRUE(slot_writer.WaitForReaders(1, DDS_SECS(20))) << "no agent";
  slot_writer.Write(swarm::wire::SlotToWire(1, 0, "test", swarm::Slot{10.0, 0.5}));
  ASSERT_TRUE(slot_writer.WaitForAcks(DDS_SECS(10)));
  std::this_thread::sleep_for(std::chrono::seconds(2));
  EXPECT_EQ(leader_writer.PublicationMatchedCount(), 0u)
      << "the agent subscribed to the leaders before its writer knew a recorder";

  dds::Reader<swarm_AgentState> recorder(in.states,
                                         dds::AgentStateRecorderQos(dds::RunClock::kRealtime));
  EXPECT_TRUE(leader_writer.WaitForReaders(1, DDS_SECS(10)));
  EXPECT_EQ(agent.Stop(), 0);
}

// When a realtime agent's first step flies from: an agent whose LeaderState reader existed
// when the run began flies from t = 0 however late its first leader sample comes (its
// reader may learn of the leader's writer a discovery heartbeat late: seen in CI, 0.96 s,
// where a first sample more than 1 s into the run used to count as joining a running
// swarm); one started after the run began flies from its first sample. The leader is this
// test's participant: its samples say the run began at `run_start`, the first of them
// three seconds later.
TEST(Startup, FirstStepFromTZeroForAnAgentInAtTheStartOnlyOnes) {
  StandIn in(3);
  dds::Writer<swarm_FormationSlot> slot_writer(in.slots, dds::SlotQos());
  dds::Reader<swarm_AgentState> recorder(in.states,
                                         dds::AgentStateRecorderQos(dds::RunClock::kRealtime));
  dds::Writer<swarm_LeaderState> leader(in.leaders, dds::LeaderStateQos(dds::RunClock::kRealtime));
  for (std::uint32_t id : {1u, 2u}) {
    slot_writer.Write(swarm::wire::SlotToWire(id, 0, "test", swarm::Slot{10.0, 0.5}));
  }
  swarm::LeaderSnapshot snapshot;
  snapshot.leaders.vl2.p = Eigen::Vector2d(10.0, 0.0);
  const auto spawn_agent = [&](const char* id) {
    return std::make_unique<swarm::test_support::BackgroundChild>(std::vector<std::string>{
        SWARM_AGENT_EXE, "--scenario", in.scenario, "--id", id, "--clock", "realtime"});
  };
  // Publishes 20 Hz samples of a run that began at run_start, for `seconds`; returns the
  // first row each agent reported, by id.
  std::map<std::uint32_t, double> first_t;
  std::uint64_t tick = 0;
  const auto lead = [&](std::int64_t run_start, double seconds) {
    const auto until = Clock::now() + std::chrono::milliseconds(static_cast<int>(seconds * 1e3));
    while (Clock::now() < until) {
      const std::int64_t now = swarm::shell::MonotonicNs();
      leader.Write(swarm::wire::LeaderStateToWire(snapshot, tick++,
                                                  static_cast<double>(now - run_start) * 1e-9, 0,
                                                  swarm_RUN_CLOCK_REALTIME, false, now));
      std::vector<swarm_AgentState> batch;
      recorder.Take(batch);
      for (const auto& s : batch) first_t.emplace(s.agent_id, s.t);
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
  };

  auto in_at_start = spawn_agent("1");
  ASSERT_TRUE(in_at_start->started());
  ASSERT_TRUE(leader.WaitForReaders(1, DDS_SECS(20))) << "agent 1 never subscribed";
  const std::int64_t run_start = swarm::shell::MonotonicNs();  // after its reader existed
  std::this_thread::sleep_for(std::chrono::seconds(3));
  lead(run_start, 1.0);
  ASSERT_TRUE(first_t.count(1)) << "agent 1 never reported";
  EXPECT_NEAR(first_t[1], 0.0, 1e-6) << "agent 1's first row is not its initial state at t = 0";

  auto joining = spawn_agent("2");  // into the run, 4 s after it began
  ASSERT_TRUE(joining->started());
  ASSERT_TRUE(leader.WaitForReaders(2, DDS_SECS(20))) << "agent 2 never subscribed";
  lead(run_start, 1.0);
  ASSERT_TRUE(first_t.count(2)) << "agent 2 never reported";
  EXPECT_GT(first_t[2], 4.0) << "agent 2 came into a running swarm: from its first sample";
  EXPECT_EQ(in_at_start->Stop(), 0);
  EXPECT_EQ(joining->Stop(), 0);
}

}  // namespace

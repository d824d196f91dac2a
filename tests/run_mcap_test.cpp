// RunMcap on the inputs swarm-sim never produces: realtime recordings, whose agents do not
// share a time, and leaders that coincide (no frame B, so no slots). Whole swarm-sim runs
// are read back with @mcap/core by tests/mcap/run_mcap_test.py.

#include "sim/record/run_mcap.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "tests/support/scenarios.h"
#include "tests/support/test_support.h"

namespace swarm {
namespace {

using test_support::ReadAll;
using test_support::TempDir;

std::uint64_t Le(const std::string& b, std::size_t at, int size) {
  std::uint64_t v = 0;
  for (std::size_t i = 0; i < static_cast<std::size_t>(size); ++i) {
    v |= static_cast<std::uint64_t>(static_cast<unsigned char>(b.at(at + i))) << (8 * i);
  }
  return v;
}

struct Message {
  std::uint64_t log_time;
  nlohmann::json data;
};

/// The data section's messages by topic (magic, then records up to DataEnd).
std::map<std::string, std::vector<Message>> MessagesByTopic(const std::string& file) {
  std::map<std::uint64_t, std::string> topics;
  std::map<std::string, std::vector<Message>> out;
  std::size_t at = 8;
  while (at + 9 <= file.size()) {
    const auto op = static_cast<int>(Le(file, at, 1));
    const auto length = static_cast<std::size_t>(Le(file, at + 1, 8));
    const std::size_t c = at + 9;
    if (op == 0x0F) break;  // DataEnd
    if (op == 0x04) {
      const auto n = static_cast<std::size_t>(Le(file, c + 4, 4));
      topics[Le(file, c, 2)] = file.substr(c + 8, n);
    } else if (op == 0x05) {
      out[topics.at(Le(file, c, 2))].push_back(
          {Le(file, c + 6, 8), nlohmann::json::parse(file.substr(c + 22, length - 22))});
    }
    at = c + length;
  }
  return out;
}

AgentSample Agent(int id, double x, double y) {
  AgentSample a;
  a.id = id;
  a.state.x = x;
  a.state.y = y;
  return a;
}

LeaderSnapshot Leaders(Eigen::Vector2d vl1, Eigen::Vector2d vl2) {
  LeaderSnapshot s;
  s.leaders.vl1.p = vl1;
  s.leaders.vl2.p = vl2;
  return s;
}

TEST(RunMcap, RealtimeAgentsGetASceneUpdateEachAndSlotsNeedTwoDistinctLeaders) {
  const Scenario scenario = test_support::LoadConfigScenario("table1_hexagon.yaml");
  TempDir dir;
  const std::string path = dir.path() + "/run.mcap";
  {
    RunMcap mcap(path, scenario);
    mcap.BeginFormation(scenario.formation);
    // VL1 on VL2: frame B has no orientation, so no slot can be placed.
    mcap.RecordLeaders(0.0, Leaders({0, 0}, {0, 0}));
    mcap.RecordAgent(0.0, Agent(1, 1, 0));
    mcap.RecordAgent(0.0, Agent(2, 2, 0));
    mcap.RecordLeaders(1.0, Leaders({0, 0}, {10, 0}));
    // Realtime: each agent at its own instant.
    mcap.RecordAgent(1.001, Agent(1, 3, 0));
    mcap.RecordAgent(1.002, Agent(2, 4, 0));
    // Within the scene period of agent 2's last update: a data row, no scene update.
    mcap.RecordAgent(1.003, Agent(2, 5, 0));
    mcap.Finish();
  }
  const auto topics = MessagesByTopic(ReadAll(path));
  ASSERT_EQ(topics.count("/swarm/agents"), 1U);
  EXPECT_EQ(topics.at("/swarm/agents").size(), 5U);
  EXPECT_EQ(topics.at("/swarm/leaders").size(), 2U);

  const auto& agents = topics.at("/scene/agents");
  ASSERT_EQ(agents.size(), 3U);  // t = 0 (both agents), 1.001, 1.002
  EXPECT_EQ(agents[0].data["entities"].size(), 2U);
  EXPECT_EQ(agents[1].log_time, 1001000000U);
  ASSERT_EQ(agents[1].data["entities"].size(), 1U);
  EXPECT_EQ(agents[1].data["entities"][0]["id"], "agent/1");
  EXPECT_EQ(agents[2].data["entities"][0]["id"], "agent/2");
  EXPECT_EQ(agents[2].data["entities"][0]["arrows"][0]["pose"]["position"]["x"], 4.0);

  // Slots only once VL1 and VL2 differ: agent 1's slot of the hexagon from the leaders
  // of t = 1 (eq. 2.3, VL1 at the origin, frame B along x).
  const auto& slots = topics.at("/scene/slots");
  ASSERT_EQ(slots.size(), 2U);
  EXPECT_EQ(slots[0].log_time, 1001000000U);
  const auto& p = slots[0].data["entities"][0]["cubes"][0]["pose"]["position"];
  const Slot& slot = scenario.formation.slots[0];
  EXPECT_NEAR(p["x"].get<double>(), slot.d * std::cos(slot.alpha), 1e-6);
  EXPECT_NEAR(p["y"].get<double>(), slot.d * std::sin(slot.alpha), 1e-6);
  EXPECT_EQ(topics.at("/scene/leaders").size(), 2U);
}

TEST(RunMcap, AnUnwritablePathIsAnErrorNamingIt) {
  const Scenario scenario = test_support::LoadConfigScenario("table1_hexagon.yaml");
  TempDir dir;
  const std::string path = dir.path() + "/missing/run.mcap";
  try {
    RunMcap mcap(path, scenario);
    ADD_FAILURE() << "opened " << path;
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace swarm

// coordinator/process/status_table.h: the status JSON, its table and the run's facts read
// back from it (no DDS).
#include "coordinator/process/status_table.h"

#include <gtest/gtest.h>

#include <string>

namespace swarm {
namespace {

TEST(StatusTableTest, JsonTableAndTheRunsFactsAgree) {
  SwarmMonitor monitor(3, 1'000'000'000);
  monitor.Observe(1, 100, 42, 1, 0.5, 0.25, -0.125, ControlMode::kFeedbackLinearization);
  monitor.Observe(2, 100, 41, 1, 1e-4, 2e-4, 3e-4, ControlMode::kPolar);
  StatusFacts facts;
  facts.agent_count = 3;
  facts.leader = StatusFacts::Leader{42, 0.42, 1, "line"};
  facts.bad_samples = 2;
  const nlohmann::json j = StatusJson(facts, monitor, 200, true);
  EXPECT_EQ(j["alive"], 2);
  EXPECT_EQ(j["agents"].size(), 3u);
  EXPECT_FALSE(j["agents"][2].contains("pos_err"));
  const std::string table = FormatStatus(j);
  EXPECT_NE(table.find("leader: tick 42, t = 0.42 s, epoch 1 (line)"), std::string::npos) << table;
  EXPECT_NE(table.find("agents alive: 2 of 3"), std::string::npos) << table;
  EXPECT_NE(table.find("e_l [m^2]"), std::string::npos) << table;
  EXPECT_NE(table.find("    3  no     never seen"), std::string::npos) << table;

  const nlohmann::json brief = StatusJson(facts, monitor, 200, false);
  EXPECT_FALSE(brief.contains("agents"));
  const std::optional<RunFacts> run = RunFactsFromStatus(brief);
  ASSERT_TRUE(run);
  EXPECT_EQ(run->agent_count, 3);
  EXPECT_EQ(run->model, AgentModel::k2D);
  EXPECT_EQ(run->leader_tick, 42u);

  facts.model = AgentModel::k3D;
  facts.leader.reset();
  const nlohmann::json three_d = StatusJson(facts, SwarmMonitor(3, 1), 0, true);
  EXPECT_NE(FormatStatus(three_d).find("|E_xy| [m]"), std::string::npos);
  EXPECT_NE(FormatStatus(three_d).find("leader: not heard yet"), std::string::npos);
  EXPECT_EQ(RunFactsFromStatus(three_d)->model, AgentModel::k3D);
  EXPECT_FALSE(RunFactsFromStatus(three_d)->leader_tick);
  EXPECT_FALSE(RunFactsFromStatus(nlohmann::json::parse("{\"model\": \"2d\"}")));
  EXPECT_FALSE(RunFactsFromStatus(nlohmann::json::parse("[1]")));
}

}  // namespace
}  // namespace swarm

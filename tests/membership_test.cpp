#include "coordinator/plan/membership.h"

#include <gtest/gtest.h>

#include <cmath>

namespace swarm {
namespace {

constexpr double kPi = 3.14159265358979323846;

void Hear(SwarmMonitor& m, int id, std::int64_t now) {
  m.Observe(id, now, 0, 0, 0.0, 0.0, 0.0, ControlMode::kFeedbackLinearization);
}

TEST(MembershipTest, SilentMemberIsLostAndRejoinsWhenHeardAgain) {
  SwarmMonitor monitor(3, 1000);
  Membership members(3, 1000);
  // Agents never heard are still coming up: not lost.
  EXPECT_TRUE(members.Update(monitor, 5000).empty());
  for (int id = 1; id <= 3; ++id) Hear(monitor, id, 5000);
  EXPECT_TRUE(members.Update(monitor, 5500).empty());
  Hear(monitor, 1, 6200);
  Hear(monitor, 3, 6200);
  const auto lost = members.Update(monitor, 6200);
  ASSERT_EQ(lost.size(), 1u);
  EXPECT_EQ(lost[0].kind, MembershipChange::Kind::kLost);
  EXPECT_EQ(lost[0].id, 2);
  EXPECT_EQ(members.MemberCount(), 2);
  EXPECT_EQ(members.Mask(), (std::vector<bool>{true, false, true}));
  EXPECT_TRUE(members.Update(monitor, 6300).empty());  // reported once
  Hear(monitor, 2, 7000);
  const auto back = members.Update(monitor, 7000);
  ASSERT_EQ(back.size(), 1u);
  EXPECT_EQ(back[0].kind, MembershipChange::Kind::kRejoined);
  EXPECT_TRUE(members.IsMember(2));
}

TEST(MembershipTest, ARestoredMembershipWaitsForAgentsToBeHeard) {
  // A restarted coordinator: 1 and 2 members, 3 leaving, 4 lost, as journaled; every agent
  // has until 10000 to be heard by the new reader.
  SwarmMonitor monitor(4, 1000);
  Membership members(4, 1000);
  members.Restore(
      {MemberState::kMember, MemberState::kMember, MemberState::kLeaving, MemberState::kLost},
      10000);
  EXPECT_EQ(members.Mask(), (std::vector<bool>{true, true, false, false}));
  EXPECT_TRUE(members.Update(monitor, 9000).empty());  // nobody heard yet: still waiting
  Hear(monitor, 1, 9500);
  Hear(monitor, 3, 9500);  // still talking: leaving, not left
  EXPECT_TRUE(members.Update(monitor, 9600).empty());
  // After the deadline: 2, never heard, is lost (it died meanwhile); 4 stays lost.
  Hear(monitor, 1, 10100);
  Hear(monitor, 3, 10100);
  const auto changes = members.Update(monitor, 10200);
  ASSERT_EQ(changes.size(), 1u);
  EXPECT_EQ(changes[0].kind, MembershipChange::Kind::kLost);
  EXPECT_EQ(changes[0].id, 2);
  // 3 goes quiet: it has left; 4 is heard: it rejoins.
  Hear(monitor, 1, 11500);
  Hear(monitor, 4, 11500);
  const auto later = members.Update(monitor, 11500);
  ASSERT_EQ(later.size(), 2u);
  EXPECT_EQ(later[0].kind, MembershipChange::Kind::kLeft);
  EXPECT_EQ(later[0].id, 3);
  EXPECT_EQ(later[1].kind, MembershipChange::Kind::kRejoined);
  EXPECT_EQ(later[1].id, 4);
  EXPECT_THROW(members.Restore({MemberState::kMember}, 0), std::invalid_argument);
}

TEST(MembershipTest, LeavingAgentIsNotTakenBackWhileItTalks) {
  SwarmMonitor monitor(2, 1000);
  Membership members(2, 1000);
  Hear(monitor, 1, 0);
  Hear(monitor, 2, 0);
  EXPECT_TRUE(members.Leave(2));
  EXPECT_FALSE(members.Leave(2));  // not a member any more
  EXPECT_EQ(members.State(2), MemberState::kLeaving);
  Hear(monitor, 2, 900);
  EXPECT_TRUE(members.Update(monitor, 900).empty());
  Hear(monitor, 1, 2000);
  const auto left = members.Update(monitor, 2000);
  ASSERT_EQ(left.size(), 1u);
  EXPECT_EQ(left[0].kind, MembershipChange::Kind::kLeft);
  EXPECT_EQ(members.State(2), MemberState::kLost);
  // Before the run has begun only a departure counts.
  SwarmMonitor quiet(2, 1000);
  Membership early(2, 1000);
  early.Leave(1);
  EXPECT_EQ(early.Update(quiet, 0, false).at(0).kind, MembershipChange::Kind::kLeft);
  Hear(quiet, 2, 0);
  EXPECT_TRUE(early.Update(quiet, 5000, false).empty());  // not lost before the run
  // Started again later, it joins as any lost agent.
  Hear(monitor, 2, 5000);
  Hear(monitor, 1, 5000);
  EXPECT_EQ(members.Update(monitor, 5000).at(0).kind, MembershipChange::Kind::kRejoined);
  EXPECT_THROW(members.State(3), std::out_of_range);
}

TEST(RespaceTest, AllMembersKeepTheDesign) {
  const Formation hex = HexagonFormation(6);
  const RespacedFormation r = RespaceFormation(hex, std::vector<bool>(6, true), AgentModel::k2D);
  EXPECT_EQ(r.rule, RespaceRule::kAll);
  for (std::size_t i = 0; i < 6; ++i) EXPECT_EQ(r.formation.slots[i].alpha, hex.slots[i].alpha);
}

TEST(RespaceTest, PolygonSpreadsEvenlyOverSurvivorsOnTheSameCircle) {
  const Formation polygon = RegularPolygonFormation(8, 12.0, 0.3);
  std::vector<bool> members(8, true);
  members[2] = false;
  const RespacedFormation r = RespaceFormation(polygon, members, AgentModel::k2D);
  EXPECT_EQ(r.rule, RespaceRule::kCircle);
  std::vector<double> alphas;
  for (std::size_t i = 0; i < 8; ++i) {
    if (!members[i]) continue;
    EXPECT_DOUBLE_EQ(r.formation.slots[i].d, 12.0);
    alphas.push_back(r.formation.slots[i].alpha);
  }
  ASSERT_EQ(alphas.size(), 7u);
  EXPECT_NEAR(alphas[0], 0.3, 1e-12);  // the same phase
  for (std::size_t k = 1; k < alphas.size(); ++k) {
    EXPECT_NEAR(alphas[k] - alphas[k - 1], 2 * kPi / 7, 1e-12);
  }
  // The lost agent's entry is its designed slot, unused.
  EXPECT_DOUBLE_EQ(r.formation.slots[2].alpha, polygon.slots[2].alpha);
}

TEST(RespaceTest, FullCircleTurnsAsLittleAsItCanFromTheCurrentSlots) {
  // Seven on a circle, agent 4 lost: the six keep their order and move least in total.
  const Formation seven = RegularPolygonFormation(7, 10.0, 0.2);
  std::vector<bool> members(7, true);
  members[3] = false;
  const RespacedFormation r = RespaceFormation(seven, members, AgentModel::k2D, &seven);
  EXPECT_EQ(r.rule, RespaceRule::kCircle);
  auto travel = [&](const Formation& f) {
    double sum = 0.0;
    for (std::size_t i = 0; i < 7; ++i) {
      if (!members[i]) continue;
      sum += (SlotVector3D(f.slots[i]) - SlotVector3D(seven.slots[i])).squaredNorm();
    }
    return sum;
  };
  const double best = travel(r.formation);
  // Even spacing, in the same circular order.
  std::vector<double> alphas;
  for (std::size_t i = 0; i < 7; ++i) {
    if (members[i]) alphas.push_back(r.formation.slots[i].alpha);
  }
  for (std::size_t k = 1; k < alphas.size(); ++k) {
    EXPECT_NEAR(alphas[k] - alphas[k - 1], 2 * kPi / 6, 1e-12);
  }
  // No other turn of the six slots (same order) travels less.
  for (double dphase = -0.5; dphase <= 0.5; dphase += 0.01) {
    Formation turned = r.formation;
    for (std::size_t i = 0; i < 7; ++i) turned.slots[i].alpha += members[i] ? dphase : 0.0;
    EXPECT_GE(travel(turned), best - 1e-9) << dphase;
  }
  // Without the current slots: the design's phase.
  const RespacedFormation fixed = RespaceFormation(seven, members, AgentModel::k2D);
  EXPECT_NEAR(fixed.formation.slots[0].alpha, 0.2, 1e-12);
}

TEST(RespaceTest, HalfCircleStaysAHalfCircleSpacedPiOverM) {
  // Case II: N slots pi/N apart from alpha_1, in any order of the agents.
  Formation half{"surveillance", {}};
  const double alpha_1 = -0.4;
  for (int k = 0; k < 6; ++k) half.slots.push_back({10.0, alpha_1 + k * kPi / 6, 0.0});
  std::swap(half.slots[0], half.slots[4]);
  std::vector<bool> members(6, true);
  members[1] = false;
  const RespacedFormation r = RespaceFormation(half, members, AgentModel::k2D);
  EXPECT_EQ(r.rule, RespaceRule::kCircle);
  std::vector<double> alphas;
  for (std::size_t i = 0; i < 6; ++i) {
    if (members[i]) alphas.push_back(r.formation.slots[i].alpha);
  }
  EXPECT_NEAR(std::remainder(alphas[0] - alpha_1, 2 * kPi), 0.0, 1e-12);
  for (std::size_t k = 1; k < alphas.size(); ++k) {
    EXPECT_NEAR(alphas[k] - alphas[k - 1], kPi / 5, 1e-12);
  }
}

TEST(RespaceTest, BuiltinShapeIsGeneratedAgainForTheSurvivorsAtItsSpacing) {
  const Formation line = LineFormation(6, 4.0);
  std::vector<bool> members(6, true);
  members[0] = false;
  const RespacedFormation r = RespaceFormation(line, members, AgentModel::k2D);
  EXPECT_EQ(r.rule, RespaceRule::kBuiltin);
  const Formation five = LineFormation(5, 4.0);
  for (std::size_t i = 1; i < 6; ++i) {
    EXPECT_DOUBLE_EQ(r.formation.slots[i].d, five.slots[i - 1].d);
    EXPECT_DOUBLE_EQ(r.formation.slots[i].alpha, five.slots[i - 1].alpha);
  }
}

TEST(RespaceTest, OtherFormationsKeepTheirSlots) {
  Formation custom{"custom", {{3.0, 0.1, 0}, {7.0, 2.0, 0}, {5.0, -1.0, 0}}};
  const RespacedFormation r = RespaceFormation(custom, {true, false, true}, AgentModel::k2D);
  EXPECT_EQ(r.rule, RespaceRule::kKept);
  for (std::size_t i = 0; i < 3; ++i) EXPECT_EQ(r.formation.slots[i].d, custom.slots[i].d);
  EXPECT_THROW(RespaceFormation(custom, {true}, AgentModel::k2D), std::invalid_argument);
}

TEST(RespaceTest, PolicyNames) {
  EXPECT_EQ(AgentLossPolicyFromName("respace"), AgentLossPolicy::kRespace);
  EXPECT_EQ(AgentLossPolicyFromName("keep"), AgentLossPolicy::kKeep);
  EXPECT_FALSE(AgentLossPolicyFromName("Respace"));
}

}  // namespace
}  // namespace swarm

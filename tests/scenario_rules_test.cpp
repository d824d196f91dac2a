// The rules between a scenario's values (config/scenario/scenario_rules.h), on plain
// structs: no YAML, no files. The loader's tests check the same rules end to end, with
// the line each message points at.

#include "config/scenario/scenario_rules.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "agent/control/geometry.h"

namespace swarm {
namespace {

// A 10 m slot, the structure at 1 m/s turning at 0.3 rad/s: slots need up to 4 m/s.
Scenario Turning(double v_max) {
  Scenario sc;
  sc.duration = 10.0;
  sc.leader_initial.speed = 1.0;
  sc.leader.vl2_distance = 10.0;
  sc.leader.frame_mode = FrameMode::kRate;
  sc.leader.frame_rate = Sinusoid::Constant(0.3);
  sc.formation.slots = {Slot{10.0, 0.0}, Slot{5.0, kPi}};
  sc.controller.limits.v_max = v_max;
  return sc;
}

TEST(GuidanceRule, RefusesSlotsFasterThanTheSpeedLimit) {
  const auto broken = CheckGuidanceFeasible(Turning(1.5));
  ASSERT_TRUE(broken.has_value());
  EXPECT_EQ(broken->key, "controller.limits.v_max");
  EXPECT_TRUE(broken->names_value);
  EXPECT_NE(broken->rule.find("the slots need up to 4.000000 m/s"), std::string::npos)
      << broken->rule;
  EXPECT_FALSE(CheckGuidanceFeasible(Turning(4.5)).has_value());
  // No speed limit: nothing to check.
  EXPECT_FALSE(CheckGuidanceFeasible(Turning(std::numeric_limits<double>::infinity())));
}

TEST(GuidanceRule, AReshapeFartherOutCountsToo) {
  Scenario sc = Turning(4.5);
  FormationChange wider;
  wider.t = 1.0;
  wider.formation.slots = {Slot{20.0, 0.0}, Slot{5.0, kPi}};  // 1 + 20 * 0.3 = 7 m/s
  sc.reshapes.push_back(wider);
  const auto broken = CheckGuidanceFeasible(sc);
  ASSERT_TRUE(broken.has_value());
  EXPECT_NE(broken->rule.find("7.000000 m/s"), std::string::npos) << broken->rule;
}

TEST(RobustRule, RhoMustBoundTheDisturbance) {
  Scenario sc;
  sc.disturbance.omega.bias = 0.3;
  sc.disturbance.u.amplitude = 0.4;  // |[0.3, 0.4]| <= 0.5
  sc.controller.robust.enabled = true;
  sc.controller.robust.rho = 0.49;
  const auto broken = CheckRobustBound(sc);
  ASSERT_TRUE(broken.has_value());
  EXPECT_EQ(broken->key, "controller.robust.rho");
  EXPECT_NE(broken->rule.find("the disturbance bound 0.5"), std::string::npos) << broken->rule;
  sc.controller.robust.rho = 0.5;
  EXPECT_FALSE(CheckRobustBound(sc).has_value());
  sc.controller.robust.rho = 0.1;
  sc.controller.robust.enabled = false;  // no term, no promise to keep
  EXPECT_FALSE(CheckRobustBound(sc).has_value());
}

// Fig. 16: V in [7, 13], gamma = pi/2, L in [8, 12], d = 10, v_t = 10.
Scenario Fig16(double frame_rate) {
  Scenario sc;
  SurveillanceSetup& s = sc.surveillance;
  s.enabled = true;
  s.target.speed = 10.0;
  s.v_min = 7.0;
  s.v_max = 13.0;
  s.sensor.gamma = kPi / 2.0;
  s.sensor.l_min = 8.0;
  s.sensor.l_max = 12.0;
  s.frame_rate = frame_rate;
  return sc;
}

TEST(SurveillanceRule, ThePlanGivesTheFormationTheBandAndTheStartStates) {
  Scenario sc = Fig16(-0.3);
  SurveillanceRequest rq;
  rq.radius = 10.0;
  ASSERT_TRUE(DeriveSurveillance(rq, &sc).empty());
  EXPECT_EQ(sc.surveillance.n_star, 6);  // N_I* of Fig. 16
  ASSERT_EQ(sc.formation.slots.size(), 6u);
  ASSERT_EQ(sc.agents.size(), 6u);
  for (const Slot& slot : sc.formation.slots) EXPECT_DOUBLE_EQ(slot.d, 10.0);
  EXPECT_DOUBLE_EQ(sc.controller.limits.v_min, 7.0);
  EXPECT_DOUBLE_EQ(sc.controller.limits.v_max, 13.0);
  for (const UnicycleState& a : sc.agents) {
    EXPECT_GE(a.v, 7.0);
    EXPECT_LE(a.v, 13.0);
    EXPECT_NEAR(std::hypot(a.x, a.y), 10.0, 1e-9);  // on the circle about the target
  }
}

TEST(SurveillanceRule, OutsideThePlansRangeOrAgainstMinusNIsRefused) {
  SurveillanceRequest rq;
  rq.radius = 10.0;
  Scenario fast = Fig16(0.5);  // w = 5 m/s: slots need up to 15 > 13
  auto broken = DeriveSurveillance(rq, &fast);
  ASSERT_EQ(broken.size(), 1u);
  EXPECT_EQ(broken[0].key, "surveillance.frame_rate");
  EXPECT_TRUE(fast.formation.slots.empty());

  Scenario asked = Fig16(-0.3);
  rq.agent_count = 7;
  broken = DeriveSurveillance(rq, &asked);
  ASSERT_EQ(broken.size(), 1u);
  EXPECT_EQ(broken[0].key, "surveillance");
  EXPECT_FALSE(broken[0].names_value);
  EXPECT_NE(broken[0].rule.find("7 were asked for (-n)"), std::string::npos) << broken[0].rule;
}

TEST(SurveillanceRule, TheBandIsNotTheUsersToSet) {
  Scenario sc = Fig16(-0.3);
  sc.controller.limits.v_max = 20.0;
  SurveillanceRequest rq;
  rq.radius = 10.0;
  const auto broken = DeriveSurveillance(rq, &sc);
  ASSERT_EQ(broken.size(), 1u);
  EXPECT_EQ(broken[0].key, "controller.limits");
}

}  // namespace
}  // namespace swarm

#include "agent/control/agent_core.h"

#include <gtest/gtest.h>

#include <cmath>

#include "agent/control/geometry.h"

namespace swarm {
namespace {

VirtualLeaders Leaders() {
  VirtualLeaders l;
  l.vl1.v = {0, 1};
  l.vl2.p = {10, 0};
  l.vl2.v = {0, 1};
  return l;
}

TEST(AgentCoreTest, SameArithmeticAsTheController) {
  const UnicycleState z0{5, -8, 0.3, 2};
  AgentCore core(1, z0, ControllerOptions{});
  core.OfferSlot({0, "hexagon", {10, kPi / 6}});
  FormationController2D reference(ControllerOptions{}, {10, kPi / 6});
  UnicycleState z = z0;
  for (int k = 0; k < 100; ++k) {
    const AgentTickReport r = core.Step(0, Leaders(), 0.0, 0.01);
    const ControlOutput out = reference.Compute(z, ComputeLeaderGeometry(Leaders()));
    EXPECT_EQ(r.control.input.u, out.input.u);
    z = StepUnicycleRk4(z, out.input, 0.01);
  }
  EXPECT_EQ(core.state().x, z.x);
}

TEST(AgentCoreTest, SwitchesSlotWithTheEpochAndForgetsOlderOnes) {
  AgentCore core(1, {5, -8, 0.3, 2}, ControllerOptions{});
  core.OfferSlot({0, "a", {10, 0}});
  core.OfferSlot({1, "b", {12, 1}});
  EXPECT_TRUE(core.HasSlotFor(0));
  core.Step(0, Leaders(), 0.0, 0.01);
  EXPECT_EQ(core.current_epoch(), 0u);
  core.Step(1, Leaders(), 0.0, 0.01);
  EXPECT_EQ(core.current_epoch(), 1u);
  EXPECT_FALSE(core.HasSlotFor(0));
  core.OfferSlot({0, "old", {3, 0}});  // older than the epoch in force: ignored
  EXPECT_FALSE(core.HasSlotFor(0));
  EXPECT_THROW(core.Step(5, Leaders(), 0.0, 0.01), std::logic_error);
  EXPECT_THROW(core.OfferSlot({2, "bad", {-1, 0}}), std::invalid_argument);
}

TEST(AgentCoreTest, BrakesWithoutLeaders) {
  AgentCore core(1, {0, 0, 0, 2}, ControllerOptions{});
  for (int k = 0; k < 1000; ++k) core.Brake(0.0, 0.01);
  EXPECT_LT(core.state().v, 1e-3);
  EXPECT_EQ(core.Brake(0.0, 0.01).control.mode, ControlMode::kNoLeaders);
}

TEST(AgentCoreTest, BrakingRespectsTheSpeedBand) {
  // A UAV (v_min = 7) without leaders slows to v_min, never below (it cannot hover).
  ControllerOptions o;
  o.limits.v_min = 7.0;
  o.limits.v_max = 13.0;
  AgentCore core(1, {0, 0, 0, 10}, o);
  for (int k = 0; k < 1000; ++k) {
    const AgentTickReport r = core.Brake(0.0, 0.01);
    ASSERT_GE(r.state.v, 7.0 - 1e-12) << "tick " << k;
  }
  EXPECT_NEAR(core.state().v, 7.0, 1e-6);
  EXPECT_TRUE(core.Brake(0.0, 0.01).control.saturated);
}

}  // namespace
}  // namespace swarm

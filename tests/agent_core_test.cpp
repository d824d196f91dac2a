#include "agent/control/agent_core.h"

#include <gtest/gtest.h>

#include <cmath>

#include "agent/control/geometry.h"

namespace swarm {
namespace {

VirtualLeaders3D Leaders() {
  VirtualLeaders3D l;
  l.vl1.v = {0, 1, 0};
  l.vl2.p = {10, 0, 0};
  l.vl2.v = {0, 1, 0};
  return l;
}

VirtualLeaders Planar(const VirtualLeaders3D& l) {
  VirtualLeaders p;
  p.vl1 = {l.vl1.p.head<2>(), l.vl1.v.head<2>(), l.vl1.a.head<2>()};
  p.vl2 = {l.vl2.p.head<2>(), l.vl2.v.head<2>(), l.vl2.a.head<2>()};
  return p;
}

// The core's 2D step is the law with its explicit state and one RK4 step of the plant,
// bit for bit, and its report carries the state before the step.
TEST(AgentCoreTest, SameArithmeticAsTheController) {
  const UnicycleState z0{5, -8, 0.3, 2};
  AgentCore core = MakeAgentCore2D(1, z0, ControllerOptions{});
  EXPECT_EQ(core.model(), AgentModel::k2D);
  core.OfferSlot({0, "hexagon", {10, kPi / 6}});
  const FormationController2D reference(ControllerOptions{});
  ControllerState state = FormationController2D::Start({10, kPi / 6});
  UnicycleState z = z0;
  for (int k = 0; k < 100; ++k) {
    const double t = 0.01 * k;  // the law designed for the hold: tick times and the hold
    const AgentTickReport r = core.Step(0, Leaders(), t, 0.01);
    const ControlOutput out = reference.Compute(state, z, ComputeLeaderGeometry(Planar(Leaders())),
                                                HoldInterval{t, 0.01}, &state);
    ASSERT_EQ(r.id, 1);
    ASSERT_EQ(r.model, AgentModel::k2D);
    ASSERT_EQ(r.state.x, z.x);
    ASSERT_EQ(r.state.theta, z.theta);
    ASSERT_EQ(r.control.input.u, out.input.u);
    ASSERT_EQ(r.control.input.omega, out.input.omega);
    ASSERT_EQ(r.control.errors.e_theta, out.errors.e_theta);
    ASSERT_FALSE(r.detected);
    z = StepUnicycleRk4(z, out.input, 0.01);
  }
  EXPECT_EQ(core.Brake(0.0, 0.01).state.x, z.x);
}

// A 2D agent tracks the horizontal parts of the leaders: their z is the common climb of a
// 3D run and changes nothing.
TEST(AgentCoreTest, TwoDAgentIgnoresTheLeadersAltitude) {
  AgentCore flat = MakeAgentCore2D(1, {5, -8, 0.3, 2}, ControllerOptions{});
  AgentCore high = MakeAgentCore2D(1, {5, -8, 0.3, 2}, ControllerOptions{});
  flat.OfferSlot({0, "a", {10, 1}});
  high.OfferSlot({0, "a", {10, 1}});
  VirtualLeaders3D lifted = Leaders();
  lifted.vl1.p.z() = lifted.vl2.p.z() = 40.0;
  lifted.vl1.v.z() = lifted.vl2.v.z() = 0.5;
  for (int k = 0; k < 50; ++k) {
    const AgentTickReport a = flat.Step(0, Leaders(), 0.0, 0.01);
    const AgentTickReport b = high.Step(0, lifted, 0.0, 0.01);
    ASSERT_EQ(a.state.x, b.state.x);
    ASSERT_EQ(a.control.input.u, b.control.input.u);
  }
}

TEST(AgentCoreTest, ThreeDStepIsTheLawAndTheThreeDPlant) {
  const Unicycle3DState z0{5, -8, 2, 0.3, 0.1, 3};
  const Eigen::Vector3d b(4, -3, 1);
  AgentCore core = MakeAgentCore3D(2, z0, ControllerOptions3D{});
  EXPECT_EQ(core.model(), AgentModel::k3D);
  SlotAssignment a;
  a.slot_b = b;
  core.OfferSlot(a);
  const FormationController3D reference(ControllerOptions3D{});
  ControllerState3D state = FormationController3D::Start(b);
  Unicycle3DState z = z0;
  for (int k = 0; k < 100; ++k) {
    const double t = 0.01 * k;  // the law designed for the hold: tick times and the hold
    const AgentTickReport r = core.Step(0, Leaders(), t, 0.01);
    const ControlOutput3D out =
        reference.Compute(state, z, ComputeLeaderGeometry3D(Leaders()), {t, 0.01}, &state);
    ASSERT_EQ(r.id, 2);
    ASSERT_EQ(r.model, AgentModel::k3D);
    ASSERT_EQ(r.state_3d.z, z.z);
    ASSERT_EQ(r.control_3d.input.tau, out.input.tau);
    ASSERT_EQ(r.control_3d.E, out.E);
    z = StepUnicycle3DRk4(z, out.input, 0.01);
  }
}

TEST(AgentCoreTest, SwitchesSlotWithTheEpochAndForgetsOlderOnes) {
  AgentCore core = MakeAgentCore2D(1, {5, -8, 0.3, 2}, ControllerOptions{});
  core.OfferSlot({0, "a", {10, 0}});
  core.OfferSlot({1, "b", {12, 1}});
  EXPECT_TRUE(core.HasSlotFor(0));
  EXPECT_FALSE(core.current_epoch().has_value());
  EXPECT_EQ(core.Step(0, Leaders(), 0.0, 0.01).epoch, 0u);
  EXPECT_EQ(core.current_epoch(), 0u);
  EXPECT_EQ(core.Step(1, Leaders(), 0.0, 0.01).epoch, 1u);
  EXPECT_EQ(core.current_epoch(), 1u);
  EXPECT_FALSE(core.HasSlotFor(0));
  core.OfferSlot({0, "old", {3, 0}});  // older than the epoch in force: ignored
  EXPECT_FALSE(core.HasSlotFor(0));
  EXPECT_THROW(core.Step(5, Leaders(), 0.0, 0.01), std::logic_error);
  EXPECT_THROW(core.OfferSlot({2, "bad", {-1, 0}}), std::invalid_argument);
  EXPECT_EQ(core.Brake(0.0, 0.01).epoch, 1u);  // braking reports the epoch in force
}

// A reshape keeps the standstill hysteresis and restarts the e_theta branch
// (FormationController2D::Reslot), exactly as a hand-driven law does.
TEST(AgentCoreTest, ReshapeIsTheLawsReslot) {
  const UnicycleState z0{30, 40, 0.5, 0.0};  // at rest: the polar law takes over
  VirtualLeaders3D at_rest;                  // and holds a slot at rest
  at_rest.vl2.p = {10, 0, 0};
  AgentCore core = MakeAgentCore2D(1, z0, ControllerOptions{});
  core.OfferSlot({0, "a", {10, kPi / 6}});
  core.OfferSlot({1, "b", {14, -kPi / 2}});
  const FormationController2D law(ControllerOptions{});
  ControllerState state = FormationController2D::Start({10, kPi / 6});
  UnicycleState z = z0;
  bool saw_polar_carried = false;
  for (int k = 0; k < 400; ++k) {
    const std::uint32_t epoch = k < 200 ? 0 : 1;
    if (k == 200) {
      saw_polar_carried = state.polar_active;
      state = FormationController2D::Reslot(state, {14, -kPi / 2});
      EXPECT_EQ(state.polar_active, saw_polar_carried);
      EXPECT_FALSE(state.e_theta_branch.has_value());
    }
    const double t = 0.01 * k;
    const AgentTickReport r = core.Step(epoch, at_rest, t, 0.01);
    const ControlOutput out = law.Compute(state, z, ComputeLeaderGeometry(Planar(at_rest)),
                                          HoldInterval{t, 0.01}, &state);
    ASSERT_EQ(r.control.mode, out.mode) << "tick " << k;
    ASSERT_EQ(r.control.input.u, out.input.u) << "tick " << k;
    ASSERT_EQ(r.control.errors.e_theta, out.errors.e_theta) << "tick " << k;
    z = StepUnicycleRk4(z, out.input, 0.01);
  }
  EXPECT_TRUE(saw_polar_carried) << "premise: the polar law is in force at the reshape";
}

// The plant executes the command plus this agent's disturbance at the step's time.
TEST(AgentCoreTest, PlantExecutesTheDisturbedCommand) {
  InputDisturbance d;
  d.omega.amplitude = 0.2;
  d.omega.frequency = 0.5;
  d.u.amplitude = 0.1;
  d.u.frequency = 0.3;
  const UnicycleState z0{5, -8, 0.3, 2};
  AgentCore core = MakeAgentCore2D(3, z0, ControllerOptions{}, d);
  core.OfferSlot({0, "a", {10, 0}});
  UnicycleState z = z0;
  for (int k = 0; k < 50; ++k) {
    const double t = 0.01 * k;
    const AgentTickReport r = core.Step(0, Leaders(), t, 0.01);
    ASSERT_EQ(r.state.x, z.x);
    z = StepUnicycleRk4(z, Disturbed(r.control.input, DisturbanceAt(d, 3, t)), 0.01);
  }
  EXPECT_NE(DisturbanceAt(d, 3, 0.2).omega, 0.0);
}

// The 3D plant executes the command plus this agent's [delta_omega, delta_tau, delta_u] at
// the step's time, stepping and braking alike; the robust term is part of the command.
TEST(AgentCoreTest, ThreeDPlantExecutesTheDisturbedCommand) {
  InputDisturbance d;
  d.seed = 9;
  d.omega = {0.03, 0.02, 0.7, 0.0, 0.02, 0.5};
  d.tau = {-0.02, 0.03, 0.5, 1.0, 0.02, 0.1};
  d.u = {0.1, 0.1, 0.3, 0.0, 0.05, 0.5};
  ControllerOptions3D options;
  options.robust = {true, 0.3, 0.0, 0.1};
  const Unicycle3DState z0{5, -8, 2, 0.3, 0.1, 3};
  AgentCore core = MakeAgentCore3D(4, z0, options, d);
  SlotAssignment a;
  a.slot_b = {4, -3, 1};
  core.OfferSlot(a);
  const FormationController3D reference(options);
  ControllerState3D state = FormationController3D::Start(a.slot_b);
  Unicycle3DState z = z0;
  int robust_acted = 0;
  for (int k = 0; k < 300; ++k) {
    const double t = 0.01 * k;
    const AgentTickReport r = k < 250 ? core.Step(0, Leaders(), t, 0.01) : core.Brake(t, 0.01);
    const ControlOutput3D out =
        k < 250 ? reference.Compute(state, z, ComputeLeaderGeometry3D(Leaders()), {t, 0.01}, &state)
                : reference.Compute(state, z, LeaderGeometry3D{});
    ASSERT_EQ(r.state_3d.x, z.x) << "tick " << k;
    ASSERT_EQ(r.state_3d.z, z.z) << "tick " << k;
    ASSERT_EQ(r.state_3d.phi, z.phi) << "tick " << k;
    ASSERT_EQ(r.state_3d.v, z.v) << "tick " << k;
    ASSERT_EQ(r.control_3d.input.tau, out.input.tau) << "tick " << k;
    ASSERT_EQ(r.control_3d.robust.u, out.robust.u) << "tick " << k;
    if (out.robust.u != 0.0) ++robust_acted;
    z = StepUnicycle3DRk4(z, Disturbed(out.input, DisturbanceAt3D(d, 4, t)), 0.01);
  }
  EXPECT_GT(robust_acted, 100) << "premise: the term is in the command";
  EXPECT_NE(DisturbanceAt3D(d, 4, 0.2).tau, 0.0);
  // The disturbance moved the plant: without it the state differs.
  AgentCore clean = MakeAgentCore3D(4, z0, options);
  clean.OfferSlot(a);
  AgentTickReport last;
  for (int k = 0; k < 50; ++k) last = clean.Step(0, Leaders(), 0.01 * k, 0.01);
  AgentCore disturbed = MakeAgentCore3D(4, z0, options, d);
  disturbed.OfferSlot(a);
  AgentTickReport last_disturbed;
  for (int k = 0; k < 50; ++k) last_disturbed = disturbed.Step(0, Leaders(), 0.01 * k, 0.01);
  EXPECT_GT(std::abs(last.state_3d.phi - last_disturbed.state_3d.phi), 1e-4);
}

// With a sensor the report says whether VL1 lies in the footprint of the state before
// the step (eq. 4.6); without one it never does.
TEST(AgentCoreTest, DetectionIsTheSensorFootprintOfTheReportedState) {
  SensorParams sensor;
  sensor.gamma = kPi / 2;
  sensor.l_min = 0.0;
  sensor.l_max = 15.0;
  // Heading east 10 m south of VL1: the sensor axis (to the left) points at it.
  const UnicycleState z0{0, -10, 0.0, 2};
  AgentCore seeing = MakeAgentCore2D(1, z0, ControllerOptions{}, {}, sensor);
  AgentCore blind = MakeAgentCore2D(1, z0, ControllerOptions{});
  seeing.OfferSlot({0, "a", {10, -kPi / 2}});
  blind.OfferSlot({0, "a", {10, -kPi / 2}});
  bool seen = false, unseen = false;
  for (int k = 0; k < 600; ++k) {
    const AgentTickReport r = seeing.Step(0, Leaders(), 0.0, 0.05);
    const bool expected =
        Detects(r.state.Position(), r.state.theta, Leaders().vl1.p.head<2>(), sensor);
    ASSERT_EQ(r.detected, expected) << "tick " << k;
    seen = seen || r.detected;
    unseen = unseen || !r.detected;
    ASSERT_FALSE(blind.Step(0, Leaders(), 0.0, 0.05).detected);
  }
  EXPECT_TRUE(seen);
  EXPECT_TRUE(unseen);
}

TEST(AgentCoreTest, BrakesWithoutLeaders) {
  AgentCore core = MakeAgentCore2D(1, {0, 0, 0, 2}, ControllerOptions{});
  for (int k = 0; k < 1000; ++k) core.Brake(0.0, 0.01);
  const AgentTickReport r = core.Brake(0.0, 0.01);
  EXPECT_LT(r.state.v, 1e-3);
  EXPECT_EQ(r.control.mode, ControlMode::kNoLeaders);
  EXPECT_EQ(r.epoch, 0u);
}

// The leader-loss brake stops a ground robot at the full fallback deceleration (5 m/s^2):
// from 2 m/s in 0.4 s, exactly to 0 and never backwards.
TEST(AgentCoreTest, BrakeStopsAtTheFallbackDeceleration) {
  AgentCore core = MakeAgentCore2D(1, {0, 0, 0, 2}, ControllerOptions{});
  AgentTickReport r;
  for (int k = 0; k < 39; ++k) {
    r = core.Brake(0.0, 0.01);
    EXPECT_NEAR(r.control.input.u, -5.0, 1e-12) << "tick " << k;
  }
  EXPECT_NEAR(core.Brake(0.0, 0.01).state.v, 0.05, 1e-9);  // 39 ticks: 2 - 39 * 0.05
  r = core.Brake(0.0, 0.01);                               // at 0.4 s
  EXPECT_NEAR(r.state.v, 0.0, 1e-12);
  for (int k = 0; k < 100; ++k) {
    r = core.Brake(0.0, 0.01);
    EXPECT_NEAR(r.state.v, 0.0, 1e-12);
  }
  EXPECT_NEAR(r.state.x, 0.4, 1e-9);  // v^2 / (2 a): stopped 0.4 m on
}

TEST(AgentCoreTest, BrakingRespectsTheSpeedBand) {
  // A UAV (v_min = 7) without leaders slows to v_min, never below (it cannot hover).
  ControllerOptions o;
  o.limits.v_min = 7.0;
  o.limits.v_max = 13.0;
  AgentCore core = MakeAgentCore2D(1, {0, 0, 0, 10}, o);
  AgentTickReport r;
  for (int k = 0; k < 1000; ++k) {
    r = core.Brake(0.0, 0.01);
    ASSERT_GE(r.state.v, 7.0 - 1e-12) << "tick " << k;
  }
  EXPECT_NEAR(core.Brake(0.0, 0.01).state.v, 7.0, 1e-6);
  EXPECT_TRUE(r.control.saturated);
}

TEST(AgentCoreTest, ThreeDBrakesAlongTheVelocityBeforeAndAfterASlot) {
  AgentCore core = MakeAgentCore3D(1, {0, 0, 5, 0.2, 0.1, 3}, ControllerOptions3D{});
  AgentTickReport r = core.Brake(0.0, 0.01);  // no slot yet
  EXPECT_EQ(r.model, AgentModel::k3D);
  EXPECT_EQ(r.control_3d.mode, ControlMode3D::kNoLeaders);
  EXPECT_LT(r.control_3d.input.u, 0.0);
  SlotAssignment a;
  a.slot_b = {1, 2, 3};
  core.OfferSlot(a);
  core.Step(0, Leaders(), 0.0, 0.01);
  for (int k = 0; k < 2000; ++k) r = core.Brake(0.0, 0.01);
  EXPECT_LT(r.state_3d.v, 1e-3);
  EXPECT_EQ(r.control_3d.mode, ControlMode3D::kNoLeaders);
}

TEST(AgentCoreTest, EachModelRefusesTheSlotsItCannotTrack) {
  AgentCore flat = MakeAgentCore2D(1, {}, ControllerOptions{});
  AgentCore spatial = MakeAgentCore3D(1, {}, ControllerOptions3D{});
  SlotAssignment above;  // straight above VL1: a 3D slot only
  above.slot = {0, 0, 10};
  above.slot_b = {0, 0, 10};
  EXPECT_THROW(flat.OfferSlot(above), std::invalid_argument);
  EXPECT_NO_THROW(spatial.OfferSlot(above));
  SlotAssignment nan_slot = above;
  nan_slot.slot_b.z() = std::nan("");
  EXPECT_THROW(spatial.OfferSlot(nan_slot), std::invalid_argument);
  // Invalid options are refused when the core is made.
  ControllerOptions bad;
  bad.gains.angle.lambda = -1;
  EXPECT_THROW(MakeAgentCore2D(1, {}, bad), std::invalid_argument);
  EXPECT_THROW(AgentCore(1, nullptr), std::invalid_argument);
}

// StepLeaders derives the 3D geometry from the planar one: it must be what
// ComputeLeaderGeometry3D gives, to the bit, or the 3D runners would drift apart.
TEST(AgentCoreTest, StepLeadersGeometryIsEachLawsOwn) {
  std::uint64_t seed = 7;
  auto uniform = [&seed](double lo, double hi) {
    seed = seed * 6364136223846793005ull + 1442695040888963407ull;
    return lo + (hi - lo) * static_cast<double>(seed >> 11) * 0x1.0p-53;
  };
  auto random_point = [&] {
    PointKinematics3D k;
    k.p = {uniform(-50, 50), uniform(-50, 50), uniform(-10, 30)};
    k.v = {uniform(-5, 5), uniform(-5, 5), uniform(-1, 1)};
    k.a = {uniform(-1, 1), uniform(-1, 1), uniform(-0.2, 0.2)};
    return k;
  };
  for (int i = 0; i < 2000; ++i) {
    VirtualLeaders3D l{random_point(), random_point()};
    if (i % 10 == 0) l.vl2.p.head<2>() = l.vl1.p.head<2>();  // no horizontal direction
    const StepLeaders s(l);
    const LeaderGeometry3D g3 = ComputeLeaderGeometry3D(l);
    ASSERT_EQ(s.geometry_3d.valid, g3.valid) << i;
    ASSERT_EQ(s.geometry_3d.phi_v, g3.phi_v) << i;
    ASSERT_EQ(s.geometry_3d.phi_v_dot, g3.phi_v_dot) << i;
    ASSERT_EQ(s.geometry_3d.phi_v_ddot, g3.phi_v_ddot) << i;
    ASSERT_EQ(s.geometry_3d.vl1.p, g3.vl1.p) << i;
    ASSERT_EQ(s.geometry_3d.vl1.a, g3.vl1.a) << i;
    const LeaderGeometry g2 = ComputeLeaderGeometry(Planar(l));
    ASSERT_EQ(s.geometry.phi_v, g2.phi_v) << i;
    ASSERT_EQ(s.geometry.phi_v_ddot, g2.phi_v_ddot) << i;
    ASSERT_EQ(s.geometry.q, g2.q) << i;
  }
}

TEST(AgentCoreTest, AssignSlotCarriesTheSlotVector) {
  const SlotAssignment a = AssignSlot(4, "two_ring", {10, 0.5, -3});
  EXPECT_EQ(a.epoch, 4u);
  EXPECT_EQ(a.formation, "two_ring");
  EXPECT_EQ(a.slot.d, 10);
  EXPECT_EQ(a.slot_b, SlotVector3D({10, 0.5, -3}));
}

}  // namespace
}  // namespace swarm

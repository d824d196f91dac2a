#include "idl/wire.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace swarm::wire {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kPiForTest = 3.14159265358979323846;

swarm_LeaderState GoodLeader() {
  LeaderSnapshot snap;
  snap.leaders.vl1 = {{1, 2}, {0, 1}, {0.1, 0}};
  snap.leaders.vl2 = {{11, 2}, {0, 2}, {0, 0.2}};
  snap.vs.frame_angle = 0.3;
  return LeaderStateToWire(snap, 7, 0.07, 2, swarm_RUN_CLOCK_LOCKSTEP, false, 123);
}

TEST(WireTest, LeaderStateRoundTrip) {
  const swarm_LeaderState s = GoodLeader();
  EXPECT_FALSE(ValidateLeaderState(s).has_value());
  const VirtualLeaders l = LeadersFromWire(s);
  EXPECT_EQ(l.vl2.p.x(), 11);
  EXPECT_EQ(l.vl1.a.x(), 0.1);
  EXPECT_EQ(s.tick, 7u);
  EXPECT_EQ(s.epoch, 2u);
}

TEST(WireTest, LeaderStateWithNaNOrUnknownClockIsRejected) {
  swarm_LeaderState s = GoodLeader();
  s.vl2_a[1] = kNaN;
  EXPECT_EQ(ValidateLeaderState(s).value(),
            "LeaderState: a leader position, velocity or acceleration is not finite");
  s = GoodLeader();
  s.frame_rate = std::numeric_limits<double>::infinity();
  EXPECT_TRUE(ValidateLeaderState(s).has_value());
  s = GoodLeader();
  s.run_clock = 9;
  EXPECT_EQ(ValidateLeaderState(s).value(), "LeaderState.run_clock = 9 is unknown");
}

// A time or tick no run comes near would overflow the agents' ns arithmetic and the
// view's tick loops: refused at the wire.
TEST(WireTest, LeaderStateBeyondTheTimeOrTickBoundsIsRejected) {
  swarm_LeaderState s = GoodLeader();
  s.t = 1e12;
  EXPECT_TRUE(ValidateLeaderState(s).has_value());
  s = GoodLeader();
  s.tick = std::numeric_limits<std::uint64_t>::max();
  EXPECT_TRUE(ValidateLeaderState(s).has_value());
  s = GoodLeader();
  s.t = kMaxRunTimeS;
  s.tick = kMaxTick;
  EXPECT_FALSE(ValidateLeaderState(s).has_value());
}

TEST(WireTest, LeaderMotionCarriesTheStructuresRates) {
  LeaderSnapshot snap;
  snap.leaders.vl1 = {{1, 2}, {0, 1}, {0.1, 0}};
  snap.leaders.vl2 = {{11, 2}, {0, 2}, {0, 0.2}};
  snap.vs.frame_angle = 0.3;
  snap.vs.path_heading = 0.4;
  snap.vs.speed = 1.5;
  snap.frame_rate = 0.02;
  snap.frame_accel = 0.003;
  snap.frame_jerk = -0.004;
  snap.path_rate = 0.05;
  snap.path_accel = 0.006;
  snap.speed_rate = 0.07;
  snap.speed_accel = 0.008;
  snap.vertical = {12, 0.5, 0.09, -0.01};
  const swarm_LeaderState s =
      LeaderStateToWire(snap, 7, 0.07, 2, swarm_RUN_CLOCK_REALTIME, false, 9);
  const LeaderMotion m = LeaderMotionFromWire(s);
  EXPECT_EQ(m.leaders.vl1.p.z(), 12);
  EXPECT_EQ(m.leaders.vl2.v.z(), 0.5);
  EXPECT_EQ(m.frame_angle, 0.3);
  EXPECT_EQ(m.path_heading, 0.4);
  EXPECT_EQ(m.speed, 1.5);
  EXPECT_EQ(m.frame_rate, 0.02);
  EXPECT_EQ(m.frame_accel, 0.003);
  EXPECT_EQ(m.frame_jerk, -0.004);
  EXPECT_EQ(m.path_rate, 0.05);
  EXPECT_EQ(m.path_accel, 0.006);
  EXPECT_EQ(m.speed_rate, 0.07);
  EXPECT_EQ(m.speed_accel, 0.008);
  EXPECT_EQ(m.climb_jerk, -0.01);
  const LeaderSnapshot back = SnapshotFromWire(s);
  EXPECT_EQ(back.frame_jerk, -0.004);
  EXPECT_EQ(back.vertical.z_dddot, -0.01);
  swarm_LeaderState bad = s;
  bad.frame_jerk = kNaN;
  EXPECT_EQ(ValidateLeaderState(bad).value(), "LeaderState: a frame or path value is not finite");
  bad = s;
  bad.climb_jerk = std::numeric_limits<double>::infinity();
  EXPECT_TRUE(ValidateLeaderState(bad).has_value());
}

TEST(WireTest, SlotIsValidatedForKeyAndValues) {
  const swarm_FormationSlot s = SlotToWire(3, 1, "line", {9, 0.5});
  EXPECT_FALSE(ValidateSlot(s, 3).has_value());
  EXPECT_EQ(ValidateSlot(s, 4).value(), "FormationSlot for agent 3 reached agent 4");
  swarm_FormationSlot bad = s;
  bad.d = -1;
  EXPECT_EQ(ValidateSlot(bad, 3).value(), "FormationSlot.d must be finite and > 0");
  bad = s;
  bad.alpha = kNaN;
  EXPECT_EQ(ValidateSlot(bad, 3).value(), "FormationSlot.alpha must be finite");
  const SlotAssignment a = SlotFromWire(s);
  EXPECT_EQ(a.formation, "line");
  EXPECT_EQ(a.slot.d, 9);
  EXPECT_THROW(SlotToWire(1, 1, std::string(40, 'x'), {1, 0}), std::length_error);
}

TEST(WireTest, AgentStateIsValidatedForIdValuesAndMode) {
  AgentTickReport r;
  r.state = {1, 2, 0.5, 3};
  r.control.pos_err = 0.25;
  r.control.mode = ControlMode::kPolar;
  const swarm_AgentState s = AgentStateToWire(2, 11, 0.11, r);
  EXPECT_FALSE(ValidateAgentState(s, 6).has_value());
  EXPECT_EQ(ValidateAgentState(s, 1).value(), "AgentState from unknown agent id 2");
  swarm_AgentState bad = s;
  bad.agent_id = 0;
  EXPECT_TRUE(ValidateAgentState(bad, 6).has_value());
  bad = s;
  bad.v = kNaN;
  EXPECT_EQ(ValidateAgentState(bad, 6).value(), "AgentState of agent 2: state is not finite");
  bad = s;
  bad.pos_err = kNaN;
  EXPECT_EQ(ValidateAgentState(bad, 6).value(), "AgentState of agent 2: errors are not finite");
  bad = s;
  bad.mode = 77;
  EXPECT_EQ(ValidateAgentState(bad, 6).value(), "AgentState of agent 2: unknown mode 77");
  const AgentObservation o = AgentStateFromWire(s);
  EXPECT_EQ(o.report.control.mode, ControlMode::kPolar);
  EXPECT_EQ(o.report.state.v, 3);
  EXPECT_EQ(o.tick, 11u);
}

TEST(WireTest, LeaderZRoundTrip) {
  LeaderSnapshot snap;
  snap.leaders.vl1 = {{1, 2}, {0, 1}, {0.1, 0}};
  snap.leaders.vl2 = {{11, 2}, {0, 2}, {0, 0.2}};
  snap.vertical = {4.5, 0.5, -0.02};
  const swarm_LeaderState s =
      LeaderStateToWire(snap, 1, 0.01, 0, swarm_RUN_CLOCK_LOCKSTEP, false, 0);
  EXPECT_EQ(s.vl1_p[2], 4.5);
  EXPECT_EQ(s.vl2_v[2], 0.5);
  EXPECT_EQ(s.vl2_a[2], -0.02);
  const VirtualLeaders3D l = Leaders3DFromWire(s);
  EXPECT_EQ(l.vl1.p, Eigen::Vector3d(1, 2, 4.5));
  EXPECT_EQ(l.vl2.v, Eigen::Vector3d(0, 2, 0.5));
  EXPECT_EQ(l.vl1.a, Eigen::Vector3d(0.1, 0, -0.02));
  // A 2D agent sees the horizontal part only.
  EXPECT_EQ(LeadersFromWire(s).vl1.p, Eigen::Vector2d(1, 2));
  const LeaderSnapshot back = SnapshotFromWire(s);
  EXPECT_EQ(back.vertical.z, 4.5);
  EXPECT_EQ(back.vertical.z_dot, 0.5);
  EXPECT_EQ(back.vertical.z_ddot, -0.02);
  // The recorder's view equals the leader's (lockstep byte-identity relies on it).
  EXPECT_EQ(Leaders3DFromSnapshot(back).vl2.p, Leaders3DFromSnapshot(snap).vl2.p);
  swarm_LeaderState bad = s;
  bad.vl2_a[2] = kNaN;
  EXPECT_TRUE(ValidateLeaderState(bad).has_value());
}

TEST(WireTest, SlotVectorRoundTripAndNaNRejectedIn3D) {
  const Slot slot{10, 0.5, -3};
  const swarm_FormationSlot s = SlotToWire(2, 4, "two_ring", slot);
  EXPECT_EQ(s.slot_b[0], 10 * std::cos(0.5));
  EXPECT_EQ(s.slot_b[1], 10 * std::sin(0.5));
  EXPECT_EQ(s.slot_b[2], -3);
  EXPECT_FALSE(ValidateSlot(s, 2, AgentModel::k3D).has_value());
  const SlotAssignment a = SlotFromWire(s);
  EXPECT_EQ(a.slot_b, SlotVector3D(slot));
  EXPECT_EQ(a.slot.z, -3);
  for (int i = 0; i < 3; ++i) {
    swarm_FormationSlot bad = s;
    bad.slot_b[i] = kNaN;
    EXPECT_EQ(ValidateSlot(bad, 2, AgentModel::k3D).value(), "FormationSlot.slot_b must be finite");
    bad.slot_b[i] = std::numeric_limits<double>::infinity();
    EXPECT_EQ(ValidateSlot(bad, 2, AgentModel::k3D).value(), "FormationSlot.slot_b must be finite");
  }
  // d = 0 (straight above VL1) is a 3D slot, not a 2D one.
  const swarm_FormationSlot above = SlotToWire(2, 4, "octahedron", {0, 0, 10});
  EXPECT_FALSE(ValidateSlot(above, 2, AgentModel::k3D).has_value());
  EXPECT_EQ(ValidateSlot(above, 2).value(), "FormationSlot.d must be finite and > 0");
  // The core refuses a non-finite vector too, should a caller skip the validation.
  AgentCore core = MakeAgentCore3D(2, {}, ControllerOptions3D{});
  SlotAssignment nan_slot = a;
  nan_slot.slot_b.z() = kNaN;
  EXPECT_THROW(core.OfferSlot(nan_slot), std::invalid_argument);
}

TEST(WireTest, AgentState3DRoundTripAndValidation) {
  AgentTickReport r;
  r.model = AgentModel::k3D;
  r.epoch = 3;
  r.state_3d = {1, 2, 3, 0.5, 0.1, 2};
  r.control_3d.input = {0.2, -0.3, 0.4};
  r.control_3d.E = {0.3, -0.4, 1.2};
  r.control_3d.pos_err = r.control_3d.E.norm();
  r.control_3d.mode = ControlMode3D::kClimbSingular;
  r.control_3d.saturated = true;
  const swarm_AgentState s = AgentStateToWire(2, 11, 0.11, r);
  EXPECT_FALSE(ValidateAgentState(s, 6, AgentModel::k3D).has_value());
  EXPECT_EQ(s.p[2], 3);
  EXPECT_EQ(s.phi, 0.1);
  EXPECT_EQ(s.tau, -0.3);
  EXPECT_DOUBLE_EQ(s.e_l, 0.5);  // |E_xy|
  EXPECT_EQ(s.e_theta, 1.2);     // E_z
  const AgentObservation o = AgentStateFromWire(s, AgentModel::k3D);
  EXPECT_EQ(o.report.state_3d.z, 3);
  EXPECT_EQ(o.report.state_3d.phi, 0.1);
  EXPECT_EQ(o.report.control_3d.input.tau, -0.3);
  EXPECT_EQ(o.report.control_3d.E, r.control_3d.E);
  EXPECT_EQ(o.report.control_3d.pos_err, r.control_3d.pos_err);
  EXPECT_EQ(o.report.control_3d.mode, ControlMode3D::kClimbSingular);
  EXPECT_TRUE(o.report.control_3d.saturated);
  swarm_AgentState bad = s;
  bad.e[1] = kNaN;
  EXPECT_EQ(ValidateAgentState(bad, 6, AgentModel::k3D).value(),
            "AgentState of agent 2: 3D state is not finite");
  bad = s;
  bad.tau = kNaN;
  EXPECT_TRUE(ValidateAgentState(bad, 6, AgentModel::k3D).has_value());
  bad = s;
  bad.mode = 4;  // valid in 2D (ControlMode), not a ControlMode3D
  EXPECT_EQ(ValidateAgentState(bad, 6, AgentModel::k3D).value(),
            "AgentState of agent 2: unknown 3D mode 4");
}

TEST(WireTest, TargetStateRoundTripAndPlausibility) {
  TargetObservation o;
  o.tick = 5;
  o.t = 0.05;
  o.position = {3, -4};
  o.heading = 0.7;
  o.speed = 10;
  o.omega = 1.2;
  o.omega_dot = -0.3;
  o.stamp_ns = 99;
  swarm_TargetState s = TargetStateToWire(o);
  EXPECT_FALSE(ValidateTargetState(s));
  const TargetObservation back = TargetStateFromWire(s);
  EXPECT_EQ(back.position, o.position);
  EXPECT_EQ(back.omega_dot, o.omega_dot);
  EXPECT_EQ(back.stamp_ns, 99);
  for (auto bad :
       {+[](swarm_TargetState& x) { x.omega = kNaN; }, +[](swarm_TargetState& x) { x.speed = -1; },
        +[](swarm_TargetState& x) { x.speed = 1e6; },
        +[](swarm_TargetState& x) { x.omega = 1e308; },
        +[](swarm_TargetState& x) { x.omega_dot = 1e300; },
        +[](swarm_TargetState& x) { x.p[0] = 1e300; }}) {
    swarm_TargetState x = s;
    bad(x);
    EXPECT_TRUE(ValidateTargetState(x));
  }
}

TEST(WireTest, TargetExtrapolationFollowsTheArc) {
  TargetObservation o;
  o.position = {0, 0};
  o.heading = 0;
  o.speed = 2;
  o.omega = 0.5;  // a circle of radius 4 about (0, 4)
  const TargetObservation half = ExtrapolateTarget(o, kPiForTest / 0.5);
  EXPECT_NEAR(half.position.x(), 0.0, 1e-12);
  EXPECT_NEAR(half.position.y(), 8.0, 1e-12);
  EXPECT_NEAR(half.heading, kPiForTest, 1e-12);
  o.omega = 0.0;  // a line
  EXPECT_NEAR(ExtrapolateTarget(o, 1.5).position.x(), 3.0, 1e-12);
  // Turning ever faster: psi(s) = omega_dot s^2 / 2, against a fine midpoint sum.
  o.omega_dot = 0.8;
  const double tau = 0.2;
  const TargetObservation turning = ExtrapolateTarget(o, tau);
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  const int n = 200000;
  for (int k = 0; k < n; ++k) {
    const double s = (k + 0.5) * tau / n;
    sum += (tau / n) * 2.0 * Eigen::Vector2d(std::cos(0.4 * s * s), std::sin(0.4 * s * s));
  }
  EXPECT_NEAR((turning.position - o.position - sum).norm(), 0.0, 1e-10);
  EXPECT_NEAR(turning.heading, 0.4 * tau * tau, 1e-15);
  EXPECT_NEAR(turning.omega, 0.8 * tau, 1e-15);
}

// ---- requests ----------------------------------------------------------------------

TEST(WireTest, ReshapeRoundTripKeepsEverySlotExactly) {
  Formation f = TwoRingFormation(6, 10.0, 5.0, 0.3);
  f.name = "rings";
  ReshapeWire w(ReshapeCommand{f, 1234, std::nullopt});
  EXPECT_EQ(w.sample.slots._length, 6u);
  EXPECT_EQ(w.sample.slots._buffer, w.slots.data());
  EXPECT_FALSE(ValidateReshape(w.sample, 6, AgentModel::k3D).has_value());
  const ReshapeCommand back = ReshapeFromWire(w.sample);
  EXPECT_EQ(back.formation.name, "rings");
  EXPECT_EQ(back.at_tick, 1234);
  ASSERT_EQ(back.formation.slots.size(), f.slots.size());
  for (std::size_t i = 0; i < f.slots.size(); ++i) {
    // Bit for bit: the coordinator publishes what swarm-sim uses (slot_b from the same Slot).
    EXPECT_EQ(back.formation.slots[i].d, f.slots[i].d);
    EXPECT_EQ(back.formation.slots[i].alpha, f.slots[i].alpha);
    EXPECT_EQ(back.formation.slots[i].z, f.slots[i].z);
  }
  // Moving keeps the buffer the sample points into.
  const ReshapeWire moved(std::move(w));
  EXPECT_EQ(moved.sample.slots._buffer, moved.slots.data());
  EXPECT_THROW(
      ReshapeWire(ReshapeCommand{Formation{std::string(33, 'n'), f.slots}, -1, std::nullopt}),
      std::length_error);
}

TEST(WireTest, ReshapeCarriesItsAssignment) {
  // Unset: the scenario's (0 on the wire); set: the policy, both ways.
  const ReshapeWire scenario(ReshapeCommand{HexagonFormation(), -1, std::nullopt});
  EXPECT_EQ(scenario.sample.assignment, swarm_RESHAPE_ASSIGN_SCENARIO);
  EXPECT_FALSE(ReshapeFromWire(scenario.sample).assignment.has_value());
  for (const AssignmentPolicy p : {AssignmentPolicy::kFixed, AssignmentPolicy::kMinTravel}) {
    const ReshapeWire w(ReshapeCommand{HexagonFormation(), -1, p});
    EXPECT_EQ(w.sample.assignment, p == AssignmentPolicy::kFixed ? swarm_RESHAPE_ASSIGN_FIXED
                                                                 : swarm_RESHAPE_ASSIGN_MIN_TRAVEL);
    EXPECT_FALSE(ValidateReshape(w.sample, 6, AgentModel::k2D).has_value());
    EXPECT_EQ(ReshapeFromWire(w.sample).assignment, p);
  }
  // A value no CLI sends is refused, by name.
  swarm_ReshapeRequest r = scenario.sample;
  r.assignment = 3;
  EXPECT_EQ(ValidateReshape(r, 6, AgentModel::k2D).value(),
            "assignment = 3: must be 0 (the scenario's), 1 (fixed) or 2 (min_travel)");
}

TEST(WireTest, ReshapeIsValidatedForTheRun) {
  const ReshapeWire hexagon(ReshapeCommand{HexagonFormation(), -1, std::nullopt});
  EXPECT_FALSE(ValidateReshape(hexagon.sample, 6, AgentModel::k2D).has_value());
  // Wrong agent count.
  EXPECT_EQ(ValidateReshape(hexagon.sample, 7, AgentModel::k2D).value(),
            "formation 'hexagon'.slots: has 6 slots for 7 agents; the slot count must equal the "
            "agent count");
  // NaN and a bad distance, each named.
  Formation bad = HexagonFormation();
  bad.slots[2].alpha = kNaN;
  bad.slots[4].d = -1;
  const ReshapeWire nan(ReshapeCommand{bad, -1, std::nullopt});
  const std::string why = ValidateReshape(nan.sample, 6, AgentModel::k2D).value();
  EXPECT_NE(why.find("slots[2].alpha = nan: must be finite"), std::string::npos) << why;
  EXPECT_NE(why.find("slots[4].d = -1: must be finite and > 0"), std::string::npos) << why;
  // A 3D slot (z != 0) in a 2D run.
  Formation lifted = HexagonFormation();
  lifted.slots[0].z = 2.0;
  const ReshapeWire up(ReshapeCommand{lifted, -1, std::nullopt});
  EXPECT_TRUE(ValidateReshape(up.sample, 6, AgentModel::k2D).has_value());
  EXPECT_FALSE(ValidateReshape(up.sample, 6, AgentModel::k3D).has_value());
  // A bad tick, and no name.
  swarm_ReshapeRequest r = hexagon.sample;
  r.at_tick = -2;
  EXPECT_EQ(ValidateReshape(r, 6, AgentModel::k2D).value(),
            "at_tick = -2: must be a tick >= 0 (or -1: the next)");
  r = hexagon.sample;
  r.formation[0] = '\0';
  EXPECT_EQ(ValidateReshape(r, 6, AgentModel::k2D).value(), "the formation has no name");
  // No slots at all.
  r = hexagon.sample;
  r.slots._length = 0;
  EXPECT_TRUE(ValidateReshape(r, 6, AgentModel::k2D).has_value());
}

TEST(WireTest, EpochSwitchNeedsAnEpochAndATick) {
  swarm_EpochSwitchRequest r{};
  r.epoch = 1;
  r.at_tick = -1;
  EXPECT_FALSE(ValidateEpochSwitch(r).has_value());
  r.at_tick = 20000;
  EXPECT_FALSE(ValidateEpochSwitch(r).has_value());
  r.at_tick = -5;
  EXPECT_EQ(ValidateEpochSwitch(r).value(), "at_tick = -5: must be a tick >= 0 (or -1: the next)");
  r.at_tick = 3;
  r.epoch = 0;
  EXPECT_TRUE(ValidateEpochSwitch(r).has_value());
}

TEST(WireTest, GuideMustBeFiniteAndBounded) {
  EXPECT_FALSE(ValidateGuide(2.0, 0.1).has_value());
  EXPECT_FALSE(ValidateGuide(-kMaxGuideSpeed, kMaxGuideTurnRate).has_value());
  EXPECT_EQ(ValidateGuide(kNaN, 0.0).value(), "guide --speed nan: must be finite, |v| <= 1000 m/s");
  EXPECT_EQ(ValidateGuide(1.0, std::numeric_limits<double>::infinity()).value(),
            "guide --omega inf: must be finite, |omega| <= 100 rad/s");
  EXPECT_TRUE(ValidateGuide(1001.0, 0.0).has_value());
  EXPECT_TRUE(ValidateGuide(0.0, -100.5).has_value());
}

}  // namespace
}  // namespace swarm::wire

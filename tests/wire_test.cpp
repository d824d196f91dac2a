#include "idl/wire.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace swarm::wire {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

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

TEST(WireTest, ExtrapolationIsConstantAcceleration) {
  const VirtualLeaders l = ExtrapolateLeaders(LeadersFromWire(GoodLeader()), 2.0);
  EXPECT_DOUBLE_EQ(l.vl1.p.x(), 1 + 0.5 * 0.1 * 4);
  EXPECT_DOUBLE_EQ(l.vl1.p.y(), 2 + 2.0);
  EXPECT_DOUBLE_EQ(l.vl1.v.x(), 0.2);
}

TEST(WireTest, SlotIsValidatedForKeyAndValues) {
  const swarm_FormationSlot s = SlotToWire(3, 1, "line", {9, 0.5}, FormationGains{});
  EXPECT_FALSE(ValidateSlot(s, 3).has_value());
  EXPECT_EQ(ValidateSlot(s, 4).value(), "FormationSlot for agent 3 reached agent 4");
  swarm_FormationSlot bad = s;
  bad.d = -1;
  EXPECT_EQ(ValidateSlot(bad, 3).value(), "FormationSlot.d must be finite and > 0");
  bad = s;
  bad.alpha = kNaN;
  EXPECT_EQ(ValidateSlot(bad, 3).value(), "FormationSlot.alpha must be finite");
  bad = s;
  bad.gains[2] = 0;
  EXPECT_EQ(ValidateSlot(bad, 3).value(), "FormationSlot.gains must be finite and > 0");
  const SlotAssignment a = SlotFromWire(s);
  EXPECT_EQ(a.formation, "line");
  EXPECT_EQ(a.slot.d, 9);
  EXPECT_THROW(SlotToWire(1, 1, std::string(40, 'x'), {1, 0}, FormationGains{}), std::length_error);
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
  EXPECT_EQ(o.control.mode, ControlMode::kPolar);
  EXPECT_EQ(o.state.v, 3);
  EXPECT_EQ(o.tick, 11u);
}

}  // namespace
}  // namespace swarm::wire

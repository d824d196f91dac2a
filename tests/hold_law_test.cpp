// The law designed for the sample-and-hold (docs/math.md section 8): its design pieces,
// and the Table I run's accuracy with both laws (issue #13's targets).

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "agent/control/formation_controller.h"
#include "agent/control/hold_design.h"
#include "config/scenario/scenario.h"
#include "config/scenario/scenario_loader.h"
#include "sim/runner/simulation.h"
#include "tests/support/scenarios.h"
#include "tests/support/test_support.h"

namespace swarm {
namespace {

// The ZOH double integrator e'' = a (a held over dt) from (e, e') under a.
Eigen::Vector2d HeldDoubleIntegrator(const Eigen::Vector2d& chi, double a, double dt) {
  return {chi.x() + chi.y() * dt + 0.5 * a * dt * dt, chi.y() + a * dt};
}

TEST(HoldDesignTest, PhiIsTheClosedLoopSolutionAfterOneHold) {
  const double g = 0.4, l = 0.5, dt = 0.05;
  const HoldChannelDesign d = DesignHoldChannel(g, l, dt);
  const ChannelGains gains{l, g};
  const double e0 = 3.0, e0_dot = -1.5;
  const Eigen::Vector2d next = d.Map({e0, e0_dot});
  EXPECT_NEAR(next.x(), ClosedLoopError(gains, e0, e0_dot, dt), 1e-14);
  // e'(dt) by a central difference of the closed form.
  const double h = 1e-5;
  const double rate =
      (ClosedLoopError(gains, e0, e0_dot, dt + h) - ClosedLoopError(gains, e0, e0_dot, dt - h)) /
      (2 * h);
  EXPECT_NEAR(next.y(), rate, 1e-9);
  const Eigen::Vector2d exact = ExactChannelMap(g, l, dt, e0, e0_dot);
  EXPECT_DOUBLE_EQ(exact.x(), next.x());
  EXPECT_DOUBLE_EQ(exact.y(), next.y());
}

TEST(HoldDesignTest, RepeatedPolesAreTheLimit) {
  const HoldChannelDesign near = DesignHoldChannel(0.5, 0.5 + 1e-9, 0.01);
  const HoldChannelDesign same = DesignHoldChannel(0.5, 0.5, 0.01);
  EXPECT_NEAR(near.phi12, same.phi12, 1e-12);
  EXPECT_NEAR(near.s21, same.s21, 1e-12);
  EXPECT_NEAR(near.kd1, same.kd1, 1e-6 * std::abs(same.kd1));
  EXPECT_THROW(DesignHoldChannel(0.0, 0.5, 0.01), std::invalid_argument);
  EXPECT_THROW(DesignHoldChannel(0.5, 0.5, 0.0), std::invalid_argument);
}

// Section 8.2: in the designed coordinates the held double integrator that matches c.y
// each hold follows Phi exactly, in both components, for any state.
TEST(HoldDesignTest, DesignedCoordinatesMakeTheHeldDoubleIntegratorExact) {
  for (double dt : {0.001, 0.01, 0.05, 0.2}) {
    const HoldChannelDesign d = DesignHoldChannel(0.4, 0.5, dt);
    for (const Eigen::Vector2d& chi : {Eigen::Vector2d(1, 0), Eigen::Vector2d(-2, 3)}) {
      const Eigen::Vector2d y = d.Designed(chi.x(), chi.y());
      const double a = d.HeldAcceleration(chi.x(), chi.y(), d.Matched(d.Map(y)));
      const Eigen::Vector2d next = HeldDoubleIntegrator(chi, a, dt);
      const Eigen::Vector2d y_next = d.Designed(next.x(), next.y());
      const Eigen::Vector2d want = d.Map(y);
      EXPECT_NEAR(y_next.x(), want.x(), 1e-12 * chi.norm()) << "dt " << dt;
      EXPECT_NEAR(y_next.y(), want.y(), 1e-12 * chi.norm()) << "dt " << dt;
    }
  }
}

// Section 8.3: the residual the law cannot place (orthogonal to c) leaves no steady-state
// error in e: C (I - Phi)^-1 r = 0 for c.r = 0.
TEST(HoldDesignTest, UnplacedResidualLeavesNoSteadyStateError) {
  const HoldChannelDesign d = DesignHoldChannel(0.4, 0.5, 0.05);
  const Eigen::Vector2d r(d.c2, -d.c1);  // c.r = 0
  Eigen::Vector2d y = Eigen::Vector2d::Zero();
  for (int k = 0; k < 100000; ++k) y = d.Map(y) + r;
  EXPECT_NEAR(y.x(), 0.0, 1e-9 * r.norm());
}

TEST(HoldDesignTest, DeviationDecaysDeadbeat) {
  const HoldChannelDesign d = DesignHoldChannel(0.4, 0.5, 0.01);
  // d+ = Phi d + g a with a = -kd.d: zero after two holds.
  const double dt = d.dt;
  const Eigen::Vector2d g(0.5 * dt * dt, d.s21 * 0.5 * dt * dt + d.s22 * dt);
  Eigen::Vector2d dev(1e-3, -2e-3);
  for (int k = 0; k < 2; ++k) dev = d.Map(dev) - g * (d.kd1 * dev.x() + d.kd2 * dev.y());
  EXPECT_LT(dev.norm(), 1e-15);
}

TEST(HoldDesignTest, LawNamesRoundTrip) {
  for (ControlLaw law : {ControlLaw::kHold, ControlLaw::kContinuous}) {
    EXPECT_EQ(ControlLawFromName(ControlLawName(law)), law);
  }
  EXPECT_FALSE(ControlLawFromName("zoh").has_value());
}

TEST(HoldDesignTest, AccelerationTrendIsExactForAQuadratic) {
  AccelerationHistory<double> h;
  auto a = [](double t) { return 1.0 + 0.5 * t - 0.25 * t * t; };
  h.Add(0.0, a(0.0), 0.1);
  EXPECT_EQ(h.Trend(0.0).jerk, 0.0);
  h.Add(0.1, a(0.1), 0.2);
  h.Add(0.3, a(0.3), 0.1);  // unequal spacing
  const AccelerationTrend<double> tr = h.Trend(0.0);
  EXPECT_NEAR(tr.jerk, 0.5 - 0.5 * 0.3, 1e-12);
  EXPECT_NEAR(tr.snap, -0.5, 1e-12);
  h.Add(0.5, a(0.5), 0.1);  // not 0.3 + 0.1: a gap, the history restarts
  EXPECT_EQ(h.count, 1);
}

// Max pos_err over the agents at the ticks of t = 20, 40, 60 s of the Table I run.
struct RunErrors {
  double at20 = 0, at40 = 0, at60 = 0;
};

// The max pos_err over the agents (2D or 3D) at t = 20, 40, 60 s of a run of `sc`.
RunErrors ErrorsAtTwentyFortySixty(const Scenario& sc) {
  Simulation sim(sc);
  RunErrors r;
  const long k20 = sc.TickOf(20), k40 = sc.TickOf(40), k60 = sc.TickOf(60);
  double* at = nullptr;
  Simulation::TickObserver observer;
  observer.on_agent = [&at](const AgentSample& s) {
    const double pos_err = s.model == AgentModel::k3D ? s.control_3d.pos_err : s.control.pos_err;
    if (at) *at = std::max(*at, pos_err);
  };
  while (!sim.done()) {
    const long k = sim.tick();
    at = k == k20 ? &r.at20 : k == k40 ? &r.at40 : k == k60 ? &r.at60 : nullptr;
    sim.Tick(observer);
  }
  return r;
}

RunErrors TableOneRun(double dt, ControlLaw law) {
  Scenario sc = test_support::LoadConfigScenario("table1_hexagon.yaml");
  sc.dt = dt;
  sc.controller.law = law;
  return ErrorsAtTwentyFortySixty(sc);
}

void Print(const char* run, double dt, ControlLaw law, const RunErrors& r) {
  std::printf("%s dt %.3f law %-10s max pos_err t=20 %.3e  t=40 %.3e  t=60 %.3e m\n", run, dt,
              std::string(ControlLawName(law)).c_str(), r.at20, r.at40, r.at60);
}

// Issue #13: the Table I run at dt = 0.01 s within 1e-6 m by t = 60 s (the continuous-time
// loop reaches 3.2e-8 m), and today's law 700 times further off.
TEST(HoldLawTest, TableOneAtTenMillisecondsIsWithinOneMicrometre) {
  const RunErrors hold = TableOneRun(0.01, ControlLaw::kHold);
  const RunErrors continuous = TableOneRun(0.01, ControlLaw::kContinuous);
  Print("table1", 0.01, ControlLaw::kHold, hold);
  Print("table1", 0.01, ControlLaw::kContinuous, continuous);
  EXPECT_LE(hold.at60, 1e-6);
  EXPECT_GT(continuous.at60, 100 * hold.at60);
}

// Issue #13: at 20 Hz with no sub-steps, within 1e-4 m by t = 60 s.
TEST(HoldLawTest, TableOneAtTwentyHertzIsWithinATenthOfAMillimetre) {
  const RunErrors hold = TableOneRun(0.05, ControlLaw::kHold);
  const RunErrors continuous = TableOneRun(0.05, ControlLaw::kContinuous);
  Print("table1", 0.05, ControlLaw::kHold, hold);
  Print("table1", 0.05, ControlLaw::kContinuous, continuous);
  EXPECT_LE(hold.at60, 1e-4);
  EXPECT_GT(continuous.at60, 100 * hold.at60);
}

// 3D (math.md 8.7): the climbing octahedron (config/climbing_octahedron_short.yaml: the
// structure climbs at 0.5 + 0.2 sin(0.5 t) m/s while it turns at 0.1 rad/s) flown for 60 s
// without its reshape, max pos_err over the agents at t = 20, 40, 60 s.
RunErrors OctahedronRun(double dt, ControlLaw law) {
  Scenario sc = test_support::LoadConfigScenario("climbing_octahedron_short.yaml");
  sc.dt = dt;
  sc.duration = 60.0;
  sc.reshapes.clear();
  sc.controller_3d.law = law;
  return ErrorsAtTwentyFortySixty(sc);
}

// The targets of the 2D Table I run for the 3D law: within 1e-6 m at dt = 0.01 s and
// 1e-4 m at 20 Hz by t = 60 s, both far below eq. 2.16 held.
TEST(HoldLawTest, ThreeDOctahedronMeetsTheTableOneTargets) {
  for (const double dt : {0.01, 0.05}) {
    const RunErrors hold = OctahedronRun(dt, ControlLaw::kHold);
    const RunErrors continuous = OctahedronRun(dt, ControlLaw::kContinuous);
    Print("octahedron 3D", dt, ControlLaw::kHold, hold);
    Print("octahedron 3D", dt, ControlLaw::kContinuous, continuous);
    EXPECT_LE(hold.at60, dt < 0.02 ? 1e-6 : 1e-4) << "dt " << dt;
    EXPECT_GT(continuous.at60, 100 * hold.at60) << "dt " << dt;
  }
}

// Both laws are deterministic functions of the run: the same run twice is the same to the
// bit (the lockstep processes rely on it).
TEST(HoldLawTest, HoldLawIsDeterministic) {
  const RunErrors a = TableOneRun(0.05, ControlLaw::kHold);
  const RunErrors b = TableOneRun(0.05, ControlLaw::kHold);
  EXPECT_EQ(a.at20, b.at20);
  EXPECT_EQ(a.at60, b.at60);
}

TEST(HoldLawTest, TheDesignAppliesToShortTurnsAtASpeedThatKeepsItsSign) {
  const double dt = 0.01, singular = 0.01;
  EXPECT_TRUE(HoldDesignApplies({0.5 * kHoldMaxTurn / dt, 1.0}, 1.0, dt, singular));
  EXPECT_TRUE(HoldDesignApplies({-kHoldMaxTurn / dt, 0.0}, -2.0, dt, singular));
  EXPECT_FALSE(HoldDesignApplies({1.01 * kHoldMaxTurn / dt, 0.0}, 1.0, dt, singular));
  EXPECT_FALSE(HoldDesignApplies({0.0, -150.0}, 1.0, dt, singular));  // through v = 0
  EXPECT_FALSE(HoldDesignApplies({0.0, -99.5}, 1.0, dt, singular));   // ends below 0.01 m/s
  EXPECT_TRUE(HoldDesignApplies({0.0, -98.0}, 1.0, dt, singular));
  EXPECT_FALSE(HoldDesignApplies({0.0, 150.0}, -1.0, dt, singular));
  EXPECT_FALSE(HoldDesignApplies({std::nan(""), 0.0}, 1.0, dt, singular));
}

// Agents far off their slots under high gains (the 300-gon of config/polygon30.yaml: gains
// 0.8/0.7, agents up to 60 m away at 1.5 m/s) turn more than kHoldMaxTurn in one hold or
// brake through v = 0 in the first second; there the law holds eq. 2.9 for the step. Without
// that, the design's correction grew without bound and agent 3 went to NaN within 1.5 s.
TEST(HoldLawTest, FarFromTheirSlotsAgentsStayFiniteAndSettle) {
  const Scenario sc = LoadScenarioFile(test_support::ConfigPath("polygon30.yaml"), 300);
  Simulation sim(sc);
  bool finite = true;
  double worst_end = 0.0;
  const long last = sc.TickCount();
  Simulation::TickObserver observer;
  observer.on_agent = [&](const AgentSample& s) {
    finite = finite && std::isfinite(s.state.x) && std::isfinite(s.state.y) &&
             std::isfinite(s.state.v) && std::isfinite(s.control.input.omega);
    if (sim.tick() == last) worst_end = std::max(worst_end, s.control.pos_err);
  };
  while (!sim.done()) sim.Tick(observer);
  EXPECT_TRUE(finite);
  EXPECT_LT(worst_end, 1e-6);
}

}  // namespace
}  // namespace swarm

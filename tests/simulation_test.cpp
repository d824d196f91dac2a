#include "sim/runner/simulation.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "agent/control/geometry.h"
#include "config/scenario/scenario_loader.h"
#include "tests/support/scenarios.h"

namespace swarm {
namespace {

Scenario Load(const std::string& name) { return test_support::LoadConfigScenario(name); }

// pos_err per tick and agent of a whole run.
struct Trace {
  std::vector<double> t;
  std::vector<std::vector<double>> pos_err;  // [tick][agent]
  std::vector<ControlMode> modes;
};

Trace RunScenario(const Scenario& scenario) {
  Simulation sim(scenario);
  Trace tr;
  while (!sim.done()) {
    tr.t.push_back(sim.time());
    tr.pos_err.emplace_back(scenario.agents.size());
    Simulation::TickObserver obs;
    obs.on_agent = [&](const AgentSample& s) {
      tr.pos_err.back()[static_cast<std::size_t>(s.id - 1)] = s.control.pos_err;
      tr.modes.push_back(s.control.mode);
    };
    sim.Tick(obs);
  }
  return tr;
}

double MaxPosErrBetween(const Trace& tr, double from, double to) {
  double worst = 0.0;
  for (std::size_t k = 0; k < tr.t.size(); ++k) {
    if (tr.t[k] < from - 1e-9 || tr.t[k] >= to - 1e-9) continue;
    for (double e : tr.pos_err[k]) worst = std::max(worst, e);
  }
  return worst;
}

TEST(SimulationTest, TableOneHexagonConvergesBy40Seconds) {
  const Scenario sc = Load("table1_hexagon.yaml");
  const Trace tr = RunScenario(sc);
  EXPECT_GT(MaxPosErrBetween(tr, 0.0, 1.0), 10.0);  // it starts far from the formation
  EXPECT_LT(MaxPosErrBetween(tr, 40.0, sc.duration + 1), 1e-3);
  for (ControlMode m : tr.modes) ASSERT_EQ(m, ControlMode::kFeedbackLinearization);
}

TEST(SimulationTest, TransformationSpikesAndReconvergesWithin25Seconds) {
  const Scenario sc = Load("table3_transformation.yaml");
  ASSERT_EQ(sc.reshapes.size(), 2u);
  const Trace tr = RunScenario(sc);
  const double t_line = sc.reshapes[0].t, t_triangle = sc.reshapes[1].t;
  // Converged to the line before the triangle reshape, and the reshape is a spike.
  EXPECT_LT(MaxPosErrBetween(tr, t_line + 25, t_triangle), 1e-3);
  EXPECT_GT(MaxPosErrBetween(tr, t_line, t_line + 0.01), 1.0);
  EXPECT_GT(MaxPosErrBetween(tr, t_triangle, t_triangle + 0.01), 1.0);
  EXPECT_LT(MaxPosErrBetween(tr, t_triangle + 25, sc.duration + 1), 1e-3);
  // Just before each reshape the agents were already closer than after it.
  EXPECT_LT(MaxPosErrBetween(tr, t_triangle - 0.01, t_triangle), 1e-3);
}

// How long after `from` every agent stays within `tolerance` until `to` (s), or +inf if
// the formation is not within tolerance by `to`.
double SettleAfter(const Trace& tr, double from, double to, double tolerance) {
  double settled = from;
  bool inside_at_end = false;
  for (std::size_t k = 0; k < tr.t.size(); ++k) {
    if (tr.t[k] < from - 1e-9 || tr.t[k] >= to - 1e-9) continue;
    const double worst = *std::max_element(tr.pos_err[k].begin(), tr.pos_err[k].end());
    inside_at_end = worst < tolerance;
    if (!inside_at_end) settled = tr.t[k + 1 < tr.t.size() ? k + 1 : k];
  }
  return inside_at_end ? settled - from : std::numeric_limits<double>::infinity();
}

// Issue #12: with `assignment: min_travel` the Table III/IV run hands the line's and the
// triangle's slots to the agents nearest them (from the slots in force), so the largest
// jump at the line reshape drops from 24.2 m (agents 3 and 6 crossing the formation) to
// 10.4 m, and the formation is back within tolerance sooner after both reshapes. The
// errors decay exponentially (poles -0.6, -0.7), so the gain is logarithmic in the jump:
// measured 20.66 -> 19.14 s after the line, 20.35 -> 19.43 s after the triangle.
TEST(SimulationTest, MinTravelAssignmentSettlesTheTransformationSooner) {
  Scenario fixed = Load("table3_transformation.yaml");
  ASSERT_EQ(fixed.assignment, AssignmentPolicy::kFixed);  // the paper's rule by default
  Scenario least = fixed;
  least.assignment = AssignmentPolicy::kMinTravel;
  const Trace a = RunScenario(fixed), b = RunScenario(least);
  const double t_line = fixed.reshapes[0].t, t_triangle = fixed.reshapes[1].t;
  const double tol = fixed.tolerance;
  // The largest jump at each reshape.
  EXPECT_GT(MaxPosErrBetween(a, t_line, t_line + 0.001), 24.0);
  EXPECT_LT(MaxPosErrBetween(b, t_line, t_line + 0.001), 10.5);
  EXPECT_GT(MaxPosErrBetween(a, t_triangle, t_triangle + 0.001), 25.0);
  EXPECT_LT(MaxPosErrBetween(b, t_triangle, t_triangle + 0.001), 14.0);
  // Back within tolerance after each reshape: over a second sooner after the line, most
  // of one after the triangle.
  const double line_fixed = SettleAfter(a, t_line, t_triangle, tol);
  const double line_least = SettleAfter(b, t_line, t_triangle, tol);
  const double triangle_fixed = SettleAfter(a, t_triangle, fixed.duration + 1, tol);
  const double triangle_least = SettleAfter(b, t_triangle, fixed.duration + 1, tol);
  EXPECT_NEAR(line_fixed, 20.66, 0.05);
  EXPECT_NEAR(triangle_fixed, 20.35, 0.05);
  EXPECT_LT(line_least, line_fixed - 1.0);
  EXPECT_LT(triangle_least, triangle_fixed - 0.5);
}

// The runner reports the formation as assigned (the recorder writes those slots per id), and
// holds it as the formation in force (the next reshape is assigned from it). That the agents
// track it shows in the jumps above.
TEST(SimulationTest, MinTravelFormationIsAPermutationOfTheScenarios) {
  Scenario sc = Load("table3_transformation.yaml");
  sc.assignment = AssignmentPolicy::kMinTravel;
  sc.duration = 21;
  Simulation sim(sc);
  std::vector<Formation> seen;
  Simulation::TickObserver obs;
  obs.on_formation = [&](const Formation& f) { seen.push_back(f); };
  while (!sim.done()) sim.Tick(obs);
  ASSERT_EQ(seen.size(), 1u);
  const Formation expected =
      AssignFormation(sc.formation, sc.reshapes[0].formation, AssignmentPolicy::kMinTravel);
  ASSERT_EQ(sim.formation().slots.size(), 6u);
  bool differs = false;
  for (std::size_t i = 0; i < 6; ++i) {
    EXPECT_EQ(seen[0].slots[i].d, expected.slots[i].d);
    EXPECT_EQ(seen[0].slots[i].alpha, expected.slots[i].alpha);
    EXPECT_EQ(sim.formation().slots[i].d, expected.slots[i].d);
    differs = differs || expected.slots[i].d != sc.reshapes[0].formation.slots[i].d ||
              expected.slots[i].alpha != sc.reshapes[0].formation.slots[i].alpha;
  }
  EXPECT_TRUE(differs);  // not the fixed assignment
}

TEST(SimulationTest, RunsAreDeterministic) {
  Scenario sc = Load("table3_transformation.yaml");
  sc.duration = 25;
  Simulation a(sc), b(sc);
  std::vector<AgentSample> last_a(sc.agents.size()), last_b(sc.agents.size());
  Simulation::TickObserver obs_a, obs_b;
  obs_a.on_agent = [&](const AgentSample& s) { last_a[static_cast<std::size_t>(s.id - 1)] = s; };
  obs_b.on_agent = [&](const AgentSample& s) { last_b[static_cast<std::size_t>(s.id - 1)] = s; };
  while (!a.done()) {
    a.Tick(obs_a);
    b.Tick(obs_b);
  }
  for (std::size_t i = 0; i < sc.agents.size(); ++i) {
    EXPECT_EQ(last_a[i].state.x, last_b[i].state.x);
    EXPECT_EQ(last_a[i].state.theta, last_b[i].state.theta);
  }
}

TEST(SettleTrackerTest, SettleTimeIsFirstTimeAfterLastViolation) {
  SettleTracker tr(1, 1.0);
  tr.BeginSegment(0.0);
  tr.Observe(0, 0.0, 5.0);
  tr.Observe(0, 1.0, 0.5);
  tr.Observe(0, 2.0, 2.0);
  tr.Observe(0, 3.0, 0.5);
  tr.Observe(0, 4.0, 0.4);
  EXPECT_EQ(tr.SettleTime(0), 3.0);
  tr.BeginSegment(4.5);
  tr.Observe(0, 5.0, std::nan(""));  // NaN counts as outside
  EXPECT_EQ(tr.SettleTime(0), SettleTracker::kNever);
  tr.Observe(0, 6.0, 0.1);
  EXPECT_EQ(tr.SettleTime(0), 6.0);
  ASSERT_EQ(tr.segments().size(), 2u);
  EXPECT_EQ(tr.segments()[0].settle_time[0], 3.0);
  EXPECT_EQ(tr.segments()[1].settle_time[0], 6.0);
  // How each segment ended: its last row's time and pos_err.
  EXPECT_EQ(tr.segments()[0].end, 4.0);
  EXPECT_EQ(tr.segments()[0].end_pos_err[0], 0.4);
  EXPECT_EQ(tr.segments()[1].start, 4.5);
  EXPECT_EQ(tr.segments()[1].end, 6.0);
  EXPECT_EQ(tr.segments()[1].end_pos_err[0], 0.1);
}

}  // namespace
}  // namespace swarm

namespace swarm {
namespace {

// Fig. 8/9: the formation's orientation follows the frame angle Theta_B, not the path
// heading, and the agents' own headings differ from both.
void ExpectOrientationFollowsFrame(const std::string& file, double omega) {
  const Scenario sc = Load(file);
  Simulation sim(sc);
  std::vector<UnicycleState> z(sc.agents.size());
  double max_frame_err = 0, max_path_gap = 0, max_heading_gap = 0;
  while (!sim.done()) {
    const double t = sim.time();
    LeaderSnapshot snap;
    Simulation::TickObserver obs;
    obs.on_leaders = [&](const LeaderSnapshot& s) { snap = s; };
    obs.on_agent = [&](const AgentSample& s) { z[static_cast<std::size_t>(s.id - 1)] = s.state; };
    sim.Tick(obs);
    if (t < 40.0) continue;  // converged (pos_err < 1e-3 m from ~25 s)
    // Triangle slots 4 (alpha = pi, d = 7.5) and 1 (alpha = 0, d = 15) lie on frame B's x axis.
    const Eigen::Vector2d axis = z[0].Position() - z[3].Position();
    const double orientation = std::atan2(axis.y(), axis.x());
    EXPECT_NEAR(snap.vs.frame_angle, omega * t, 1e-6);
    max_frame_err = std::max(max_frame_err, std::abs(WrapAngle(orientation - snap.vs.frame_angle)));
    max_path_gap =
        std::max(max_path_gap, std::abs(WrapAngle(snap.vs.path_heading - snap.vs.frame_angle)));
    for (const auto& a : z) {
      max_heading_gap =
          std::max(max_heading_gap, std::abs(WrapAngle(a.theta - snap.vs.frame_angle)));
    }
  }
  EXPECT_LT(max_frame_err, 1e-4) << file;
  EXPECT_GT(max_path_gap, 0.5) << file << ": the path must turn away from the frame";
  EXPECT_GT(max_heading_gap, 0.5) << file << ": agents' headings differ from the formation's";
}

TEST(GuidanceTest, Fig8TranslationKeepsTheFrameStill) {
  ExpectOrientationFollowsFrame("fig8_translation.yaml", 0.0);
}

TEST(GuidanceTest, Fig9RotationTurnsTheFrameAtOmega) {
  ExpectOrientationFollowsFrame("fig9_rotation.yaml", 0.1);
}

}  // namespace
}  // namespace swarm

namespace swarm {
namespace {

// The paper's hexagon still converges under limits that bind early in the transient.
TEST(SimulationTest, TableOneConvergesUnderInputLimits) {
  const Scenario sc = Load("table1_hexagon_limited.yaml");
  Simulation sim(sc);
  bool saturated = false;
  double worst_late = 0.0;
  while (!sim.done()) {
    const double t = sim.time();
    Simulation::TickObserver obs;
    obs.on_agent = [&](const AgentSample& s) {
      saturated = saturated || s.control.saturated;
      ASSERT_LE(std::abs(s.control.input.omega), sc.controller.limits.omega_max);
      if (t >= 40.0) worst_late = std::max(worst_late, s.control.pos_err);
    };
    sim.Tick(obs);
  }
  EXPECT_TRUE(saturated);
  EXPECT_LT(worst_late, 1e-3);
}

// Issue #4: agents starting at v = 0 (FL singular, the polar law takes over) never
// command omega or u beyond their limits, and still gather into the formation.
TEST(SimulationTest, AgentsFromRestNeverCommandBeyondTheirLimits) {
  Scenario sc = Load("stationary_hexagon.yaml");
  sc.controller.limits.omega_max = 0.5;
  sc.controller.limits.u_max = 0.3;
  sc.controller.limits.v_min = -1.0;
  sc.controller.limits.v_max = 1.0;
  Simulation sim(sc);
  bool saturated = false;
  double final_err = 0.0;
  while (!sim.done()) {
    Simulation::TickObserver obs;
    obs.on_agent = [&](const AgentSample& s) {
      ASSERT_LE(std::abs(s.control.input.omega), 0.5) << "agent " << s.id << " t " << sim.time();
      ASSERT_LE(std::abs(s.control.input.u), 0.3) << "agent " << s.id << " t " << sim.time();
      ASSERT_LE(std::abs(s.state.v), 1.0 + 1e-9) << "agent " << s.id << " t " << sim.time();
      saturated = saturated || s.control.saturated;
      if (sim.tick() == sc.TickCount()) final_err = std::max(final_err, s.control.pos_err);
    };
    sim.Tick(obs);
  }
  EXPECT_TRUE(saturated);
  // Slower than unlimited, but it gets there: every agent within tolerance after 120 s.
  EXPECT_LT(final_err, sc.tolerance);
}

}  // namespace
}  // namespace swarm

namespace swarm {
namespace {

struct Trace3D {
  std::vector<double> t;
  std::vector<std::vector<AgentSample>> samples;  // [tick][agent]
};

Trace3D RunScenario3D(const Scenario& scenario) {
  Simulation sim(scenario);
  Trace3D tr;
  while (!sim.done()) {
    tr.t.push_back(sim.time());
    tr.samples.emplace_back(scenario.AgentCount());
    Simulation::TickObserver obs;
    obs.on_agent = [&](const AgentSample& s) {
      EXPECT_EQ(s.model, AgentModel::k3D) << "a 2D sample in a 3D run";
      tr.samples.back()[static_cast<std::size_t>(s.id - 1)] = s;
    };
    sim.Tick(obs);
  }
  return tr;
}

TEST(Simulation3DTest, ClimbingTwoRingConvergesBelowOneMillimetre) {
  const Scenario sc = Load("climbing_two_ring.yaml");
  ASSERT_EQ(sc.model, AgentModel::k3D);
  const Trace3D tr = RunScenario3D(sc);
  const auto& last = tr.samples.back();
  ASSERT_EQ(last.size(), 8u);
  for (const AgentSample& s : last) {
    EXPECT_LT(s.control_3d.pos_err, 1e-3) << "agent " << s.id;
    EXPECT_EQ(s.control_3d.mode, ControlMode3D::kFeedbackLinearization) << "agent " << s.id;
  }
  // Still below the tolerance over the last 20 s, not only at the end.
  for (std::size_t k = 0; k < tr.t.size(); ++k) {
    if (tr.t[k] < 40.0) continue;
    for (const AgentSample& s : tr.samples[k]) {
      ASSERT_LT(s.control_3d.pos_err, 1e-3) << "agent " << s.id << " at t = " << tr.t[k];
    }
  }
  // The formation climbs with the leaders: the upper ring ends 5 m above VL1 (z = 30 m at
  // 0.5 m/s for 60 s), the lower ring 5 m below.
  EXPECT_NEAR(last[0].state_3d.z, 30.0 - 5.0, 1e-3);
  EXPECT_NEAR(last[7].state_3d.z, 30.0 + 5.0, 1e-3);
}

TEST(Simulation3DTest, ErrorFollowsTheDesignedLinearDynamicsInFeedbackLinearization) {
  Scenario sc = Load("climbing_two_ring.yaml");
  // Distinct per-axis poles, so a mixed-up axis would show.
  sc.controller_3d.gains.j = {0.8, 0.5, 1.1};
  sc.controller_3d.gains.k = {0.6, 0.3, 0.9};
  sc.duration = 12.0;
  const Trace3D tr = RunScenario3D(sc);
  const std::size_t k0 = 1000;  // t = 1 s
  for (std::size_t i = 0; i < sc.AgentCount(); ++i) {
    const ControlOutput3D& c0 = tr.samples[k0][i].control_3d;
    ASSERT_EQ(c0.mode, ControlMode3D::kFeedbackLinearization);
    double worst = 0.0;
    for (std::size_t k = k0; k < tr.t.size(); ++k) {
      const ControlOutput3D& c = tr.samples[k][i].control_3d;
      ASSERT_EQ(c.mode, ControlMode3D::kFeedbackLinearization) << "t = " << tr.t[k];
      const Eigen::Vector3d predicted =
          ClosedLoopError3D(sc.controller_3d.gains, c0.E, c0.E_dot, tr.t[k] - tr.t[k0]);
      worst = std::max(worst, (c.E - predicted).norm());
    }
    // The held input over dt = 1 ms perturbs the designed dynamics by O(dt): allow 1e-3
    // of the initial error, far below what a wrong pole or axis would give.
    EXPECT_LT(worst, 1e-3 * c0.E.norm()) << "agent " << i + 1;
  }
}

TEST(Simulation3DTest, FlatThreeDRunMatchesTheTwoDSlotPoints) {
  // A 3D run with z = 0 slots and no climb tracks the 2D slot points r_v1 + d h(phi_v +
  // alpha): b = (d cos alpha, d sin alpha, 0) is the same point.
  Scenario sc = Load("climbing_two_ring.yaml");
  sc.leader.climb_rate = Sinusoid{};
  sc.formation = RegularPolygonFormation(8, 10.0);
  sc.duration = 40.0;
  Simulation sim(sc);
  std::vector<AgentSample> last(8);
  LeaderSnapshot snap;
  while (!sim.done()) {
    Simulation::TickObserver obs;
    obs.on_leaders = [&](const LeaderSnapshot& s) { snap = s; };
    obs.on_agent = [&](const AgentSample& s) { last[static_cast<std::size_t>(s.id - 1)] = s; };
    sim.Tick(obs);
  }
  const LeaderGeometry g = ComputeLeaderGeometry(snap.leaders);
  for (std::size_t i = 0; i < 8; ++i) {
    const Eigen::Vector2d p2 = SlotPosition(g, sc.formation.slots[i]);
    EXPECT_NEAR(last[i].state_3d.x, p2.x(), 1e-3);
    EXPECT_NEAR(last[i].state_3d.y, p2.y(), 1e-3);
    EXPECT_NEAR(last[i].state_3d.z, 0.0, 1e-3);
  }
}

}  // namespace
}  // namespace swarm

// The disturbed Table I run (config/table1_disturbed.yaml) with and without the Lyapunov
// redesign (config/table1_robust.yaml, eq. 3.6-3.12), and the disturbed 3D climbing
// two-ring (config/climbing_two_ring_disturbed.yaml / _robust.yaml, math.md 5.3): what the
// term buys in closed loop, through the in-process runner. The term's algebra is
// tests/robust_redesign_test.cpp and tests/robust_redesign3d_test.cpp.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "agent/control/formation_controller.h"
#include "agent/control/input_disturbance.h"
#include "agent/control/robust_redesign3d.h"
#include "config/scenario/scenario_loader.h"
#include "sim/runner/simulation.h"
#include "tests/support/scenarios.h"
#include "tests/support/test_support.h"

namespace swarm {
namespace {

Scenario Load(const std::string& name) { return test_support::LoadConfigScenario(name); }

// Largest per-channel |(e, e')| and the input total variation of each agent after t0.
struct SteadyState {
  double distance = 0.0;
  double angle = 0.0;
  double pos_err = 0.0;
  double omega_variation = 0.0;  ///< max over agents of sum |omega_k+1 - omega_k|, t >= t0
  double delta_variation = 0.0;  ///< the same for the disturbance delta_omega itself
  bool all_fl = true;
};

SteadyState RunSteady(const Scenario& scenario, double t0) {
  Simulation sim(scenario);
  SteadyState s;
  std::vector<double> last_omega(scenario.agents.size(), NAN);
  std::vector<double> variation(scenario.agents.size(), 0.0);
  std::vector<double> last_delta(scenario.agents.size(), NAN);
  std::vector<double> delta_variation(scenario.agents.size(), 0.0);
  Simulation::TickObserver obs;
  obs.on_agent = [&](const AgentSample& a) {
    if (sim.time() < t0) return;
    const FormationErrors& e = a.control.errors;
    s.distance = std::max(s.distance, std::hypot(e.e_l, e.e_l_dot));
    s.angle = std::max(s.angle, std::hypot(e.e_theta, e.e_theta_dot));
    s.pos_err = std::max(s.pos_err, a.control.pos_err);
    s.all_fl = s.all_fl && a.control.mode == ControlMode::kFeedbackLinearization;
    const auto i = static_cast<std::size_t>(a.id - 1);
    if (!std::isnan(last_omega[i])) variation[i] += std::abs(a.control.input.omega - last_omega[i]);
    last_omega[i] = a.control.input.omega;
    const double delta = DisturbanceAt(scenario.disturbance, a.id, sim.time()).omega;
    if (!std::isnan(last_delta[i])) delta_variation[i] += std::abs(delta - last_delta[i]);
    last_delta[i] = delta;
  };
  while (!sim.done()) sim.Tick(obs);
  s.omega_variation = *std::max_element(variation.begin(), variation.end());
  s.delta_variation = *std::max_element(delta_variation.begin(), delta_variation.end());
  return s;
}

class DisturbedRunTest : public ::testing::Test {
 protected:
  static constexpr double kSteadyFrom = 40.0;  // s; Table I settles by 35 s undisturbed
};

TEST_F(DisturbedRunTest, NominalLawLeavesASteadyErrorTheRedesignRemoves) {
  const Scenario robust = Load("table1_robust.yaml");
  Scenario nominal = Load("table1_disturbed.yaml");
  ASSERT_TRUE(robust.controller.robust.enabled);
  ASSERT_FALSE(nominal.controller.robust.enabled);
  ASSERT_GE(robust.controller.robust.rho, robust.disturbance.NormBound());

  const SteadyState n = RunSteady(nominal, kSteadyFrom);
  const SteadyState r = RunSteady(robust, kSteadyFrom);
  // The nominal law: a measurable steady error (tens of cm).
  EXPECT_GT(n.pos_err, 0.1);
  // The redesign: inside the derived bounds, and two orders of magnitude better.
  const RobustBound bound = RobustUltimateBound(robust.controller.gains, robust.controller.robust);
  EXPECT_LT(r.distance, bound.distance);
  EXPECT_LT(r.angle, bound.angle);
  EXPECT_LT(r.pos_err, n.pos_err / 30.0);
  EXPECT_TRUE(r.all_fl);
  // No chattering: the robust input moves no more than the nominal one plus what it takes
  // to cancel the disturbance's own steps and swings.
  EXPECT_LT(r.omega_variation, n.omega_variation + 1.5 * r.delta_variation);
}

TEST_F(DisturbedRunTest, WithoutTheBoundaryLayerTheTermChatters) {
  Scenario robust = Load("table1_robust.yaml");
  const SteadyState layer = RunSteady(robust, kSteadyFrom);
  robust.controller.robust.epsilon = 1e-9;  // the unit-vector law of eq. (3.10) alone
  const SteadyState bare = RunSteady(robust, kSteadyFrom);
  // The discontinuous law switches sign every few ticks: its omega varies by orders of
  // magnitude more than with the layer (what the layer is for).
  EXPECT_GT(bare.omega_variation, 30.0 * layer.omega_variation);
}

TEST(DisturbedRunLoaderTest, RhoBelowTheDisturbanceBoundIsRefused) {
  const std::string text =
      "name: x\nduration: 1\ncontroller: {robust: {rho: 0.1, epsilon: 1}}\n"
      "disturbance: {u: {bias: 0.2}}\n"
      "agents: [{x: 1, y: 0, theta: 0, v: 1}]\nformation: polygon\n";
  try {
    ParseScenario(text, "inline.yaml");
    FAIL() << "expected a ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("controller.robust.rho = 0.1"), std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("disturbance bound"), std::string::npos) << e.what();
  }
}

// ---------------------------------------------------------------------------------------
// 3D (math.md 5.3)

// The worst over agents and ticks after t0 of what the derived bound is about.
struct SteadyState3D {
  double pos_err = 0.0;          ///< |E|, m
  double velocity = 0.0;         ///< |E'|, m/s
  double lyapunov = 0.0;         ///< V = chi^T P chi
  double tau_variation = 0.0;    ///< max over agents of sum |tau_k+1 - tau_k|, t >= t0
  double delta_variation = 0.0;  ///< the same for delta_tau itself
  bool all_fl = true;            ///< mode fl throughout
  bool none_saturated = true;    ///< no soft bound, blend or limit acted
  double final_pos_err = 0.0;    ///< max over agents at the last tick
};

SteadyState3D RunSteady3D(const Scenario& scenario, double t0) {
  Simulation sim(scenario);
  SteadyState3D s;
  const std::size_t n = scenario.AgentCount();
  std::vector<double> last_tau(n, NAN), variation(n, 0.0), last_delta(n, NAN), dvar(n, 0.0);
  Simulation::TickObserver obs;
  obs.on_agent = [&](const AgentSample& a) {
    if (sim.time() < t0) return;
    const ControlOutput3D& c = a.control_3d;
    s.pos_err = std::max(s.pos_err, c.pos_err);
    s.velocity = std::max(s.velocity, c.E_dot.norm());
    s.lyapunov = std::max(s.lyapunov, RobustLyapunov3D(scenario.controller_3d.gains, c.E, c.E_dot));
    s.all_fl = s.all_fl && c.mode == ControlMode3D::kFeedbackLinearization;
    s.none_saturated = s.none_saturated && !c.saturated;
    const auto i = static_cast<std::size_t>(a.id - 1);
    if (!std::isnan(last_tau[i])) variation[i] += std::abs(c.input.tau - last_tau[i]);
    last_tau[i] = c.input.tau;
    const double delta = DisturbanceAt3D(scenario.disturbance, a.id, sim.time()).tau;
    if (!std::isnan(last_delta[i])) dvar[i] += std::abs(delta - last_delta[i]);
    last_delta[i] = delta;
    if (sim.tick() == scenario.TickCount()) s.final_pos_err = std::max(s.final_pos_err, c.pos_err);
  };
  while (!sim.done()) sim.Tick(obs);
  s.tau_variation = *std::max_element(variation.begin(), variation.end());
  s.delta_variation = *std::max_element(dvar.begin(), dvar.end());
  return s;
}

class DisturbedRun3DTest : public ::testing::Test {
 protected:
  static constexpr double kSteadyFrom = 40.0;  // s; the undisturbed two-ring settles by 18 s
};

TEST_F(DisturbedRun3DTest, NominalLawStaysOutsideTheBoundTheRedesignEndsInside) {
  const Scenario robust = Load("climbing_two_ring_robust.yaml");
  const Scenario nominal = Load("climbing_two_ring_disturbed.yaml");
  ASSERT_EQ(robust.model, AgentModel::k3D);
  ASSERT_TRUE(robust.controller_3d.robust.enabled);
  ASSERT_FALSE(nominal.controller_3d.robust.enabled);
  ASSERT_GE(robust.controller_3d.robust.rho, robust.disturbance.NormBound());
  ASSERT_FALSE(robust.disturbance.tau.Zero()) << "premise: all three channels disturbed";
  // The two files differ only by the term.
  ASSERT_EQ(robust.disturbance.seed, nominal.disturbance.seed);
  ASSERT_EQ(robust.disturbance.NormBound(), nominal.disturbance.NormBound());
  ASSERT_EQ(robust.dt, nominal.dt);
  ASSERT_EQ(robust.controller_3d.gains.j, nominal.controller_3d.gains.j);

  const RobustBound3D bound =
      RobustUltimateBound3D(robust.controller_3d.gains, robust.controller_3d.robust);
  const SteadyState3D n = RunSteady3D(nominal, kSteadyFrom);
  const SteadyState3D r = RunSteady3D(robust, kSteadyFrom);
  std::printf(
      "3D disturbed two-ring after %.0f s: max pos_err nominal %.4g m, robust %.4g m; "
      "final %.4g / %.4g m; derived bound |E| <= %.4g m (V <= %.4g; robust max V %.4g)\n",
      kSteadyFrom, n.pos_err, r.pos_err, n.final_pos_err, r.final_pos_err, bound.position,
      bound.level, r.lyapunov);
  // The nominal law: outside the derived bound all the way to the end.
  EXPECT_GT(n.final_pos_err, bound.position);
  EXPECT_GT(n.pos_err, bound.position);
  EXPECT_GT(n.lyapunov, bound.level);
  // The redesign: inside the derived bounds (the premise: fl throughout, nothing clipped).
  EXPECT_TRUE(r.all_fl);
  EXPECT_TRUE(r.none_saturated);
  EXPECT_LT(r.lyapunov, bound.level);
  EXPECT_LT(r.pos_err, bound.position);
  EXPECT_LT(r.velocity, bound.velocity);
  EXPECT_LT(r.pos_err, n.pos_err / 10.0);
  // No chattering: tau moves no more than the nominal law's plus what it takes to cancel
  // the disturbance's own steps and swings.
  EXPECT_LT(r.tau_variation, n.tau_variation + 1.5 * r.delta_variation);
}

TEST_F(DisturbedRun3DTest, WithoutTheBoundaryLayerTheTermChatters) {
  Scenario robust = Load("climbing_two_ring_robust.yaml");
  const SteadyState3D layer = RunSteady3D(robust, kSteadyFrom);
  robust.controller_3d.robust.epsilon = 1e-9;  // the unit-vector law of eq. (3.10) alone
  const SteadyState3D bare = RunSteady3D(robust, kSteadyFrom);
  EXPECT_GT(bare.tau_variation, 30.0 * layer.tau_variation);
}

TEST(DisturbedRun3DLoaderTest, RhoBelowTheThreeChannelBoundIsRefused) {
  // |[0.03, 0.2, 0.1]| > 0.2: tau counts in 3D.
  const std::string text =
      "name: x\nmodel: 3d\nduration: 1\ncontroller: {robust: {rho: 0.2, epsilon: 1}}\n"
      "disturbance: {omega: {bias: 0.03}, tau: {bias: 0.2}, u: {bias: 0.1}}\n"
      "agents: [{x: 1, y: 0, z: 0, theta: 0, v: 1}, {x: 0, y: 1, z: 0, theta: 0, v: 1}, "
      "{x: -1, y: 0, z: 0, theta: 0, v: 1}, {x: 0, y: -1, z: 0, theta: 0, v: 1}]\n"
      "formation: two_ring\n";
  try {
    ParseScenario(text, "inline.yaml");
    FAIL() << "expected a ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("controller.robust.rho = 0.2"), std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("delta_tau"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace swarm

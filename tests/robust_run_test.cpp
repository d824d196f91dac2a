// The disturbed Table I run (config/table1_disturbed.yaml) with and without the Lyapunov
// redesign (config/table1_robust.yaml, eq. 3.6-3.12): what the term buys in closed loop,
// through the in-process runner. The term's algebra is tests/robust_redesign_test.cpp.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "agent/control/formation_controller.h"
#include "agent/control/input_disturbance.h"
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

}  // namespace
}  // namespace swarm

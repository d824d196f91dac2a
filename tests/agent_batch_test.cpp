// The batch (sim/runner/agent_batch.h) against the per-agent path it must equal to 1e-12:
// every reported field of every agent at every tick, for the repository's 2D scenarios
// (each law, limits, robust term, disturbance, sensor, reshapes, standstill), on one and
// two threads, and a swarm whose size is not a multiple of the vector width.

#include "sim/runner/agent_batch.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "agent/control/geometry.h"
#include "coordinator/plan/formation.h"
#include "leader/structure/virtual_structure.h"
#include "sim/runner/simulation.h"
#include "tests/support/scenarios.h"

namespace swarm {
namespace {

constexpr double kTolerance = 1e-12;  // relative, floored at 1 (absolute below 1)

// Every agent's report of every tick.
std::vector<AgentTickReport> RunTicks(const Scenario& scenario, const RunnerOptions& options,
                                      AgentBatch2D::LaneCounts* lanes = nullptr) {
  Simulation sim(scenario, options);
  std::vector<AgentTickReport> rows;
  Simulation::TickObserver observer;
  observer.on_agent = [&](const AgentSample& s) { rows.push_back(s); };
  while (!sim.done()) sim.Tick(observer);
  if (lanes && sim.batch()) *lanes = sim.batch()->lane_counts();
  return rows;
}

struct Mismatch {
  double worst = 0.0;  // the largest |a - b| / max(1, |a|)
  std::string where;
  std::string first;  // the first field beyond kTolerance, by row
};

void Compare(double a, double b, const char* field, const AgentTickReport& r, Mismatch& m) {
  const double scale = std::max(1.0, std::abs(a));
  const double diff = (std::isnan(a) && std::isnan(b)) ? 0.0 : std::abs(a - b) / scale;
  if (!(diff <= kTolerance) && m.first.empty()) {
    std::ostringstream text;
    text.precision(17);
    text << field << " of agent " << r.id << ": " << a << " against " << b;
    m.first = text.str();
  }
  if (!(diff <= m.worst)) {
    m.worst = std::isnan(diff) ? std::numeric_limits<double>::infinity() : diff;
    m.where = std::string(field) + " of agent " + std::to_string(r.id) + " (" + std::to_string(a) +
              " against " + std::to_string(b) + ")";
  }
}

// The largest relative difference over every field the record and the observers read.
Mismatch CompareRuns(const std::vector<AgentTickReport>& expected,
                     const std::vector<AgentTickReport>& actual) {
  Mismatch m;
  EXPECT_EQ(expected.size(), actual.size());
  for (std::size_t k = 0; k < std::min(expected.size(), actual.size()); ++k) {
    const AgentTickReport& a = expected[k];
    const AgentTickReport& b = actual[k];
    EXPECT_EQ(a.id, b.id);
    EXPECT_EQ(a.epoch, b.epoch);
    EXPECT_EQ(a.control.mode, b.control.mode) << "agent " << a.id << " row " << k;
    EXPECT_EQ(a.control.saturated, b.control.saturated) << "agent " << a.id << " row " << k;
    EXPECT_EQ(a.detected, b.detected) << "agent " << a.id << " row " << k;
    Compare(a.state.x, b.state.x, "x", a, m);
    Compare(a.state.y, b.state.y, "y", a, m);
    Compare(a.state.theta, b.state.theta, "theta", a, m);
    Compare(a.state.v, b.state.v, "v", a, m);
    Compare(a.control.input.omega, b.control.input.omega, "omega", a, m);
    Compare(a.control.input.u, b.control.input.u, "u", a, m);
    Compare(a.control.pos_err, b.control.pos_err, "pos_err", a, m);
    Compare(a.control.robust.omega, b.control.robust.omega, "robust.omega", a, m);
    Compare(a.control.robust.u, b.control.robust.u, "robust.u", a, m);
    const FormationErrors& ea = a.control.errors;
    const FormationErrors& eb = b.control.errors;
    Compare(ea.e_l, eb.e_l, "e_l", a, m);
    Compare(ea.e_l_dot, eb.e_l_dot, "e_l_dot", a, m);
    Compare(ea.e_theta, eb.e_theta, "e_theta", a, m);
    Compare(ea.e_theta_dot, eb.e_theta_dot, "e_theta_dot", a, m);
    Compare(ea.D, eb.D, "D", a, m);
    Compare(ea.B, eb.B, "B", a, m);
    Compare(ea.C, eb.C, "C", a, m);
    Compare(ea.DD, eb.DD, "DD", a, m);
    Compare(ea.BB, eb.BB, "BB", a, m);
    Compare(ea.CC, eb.CC, "CC", a, m);
    Compare(ea.rho2, eb.rho2, "rho2", a, m);
  }
  return m;
}

// `scenario` shortened to `seconds` (its reshapes inside them kept).
Scenario Shortened(Scenario scenario, double seconds) {
  scenario.duration = std::min(scenario.duration, seconds);
  scenario.reshapes.erase(
      std::remove_if(scenario.reshapes.begin(), scenario.reshapes.end(),
                     [&](const FormationChange& c) { return c.t >= scenario.duration; }),
      scenario.reshapes.end());
  return scenario;
}

void ExpectBatchEqualsPerAgent(const Scenario& scenario, bool expect_per_agent_lanes,
                               bool expect_vector_lanes = true) {
  const std::vector<AgentTickReport> expected = RunTicks(scenario, {});
  for (int threads : {1, 2}) {
    AgentBatch2D::LaneCounts lanes;
    const std::vector<AgentTickReport> actual = RunTicks(scenario, {true, threads}, &lanes);
    const Mismatch m = CompareRuns(expected, actual);
    EXPECT_LE(m.worst, kTolerance) << scenario.name << " on " << threads << " thread(s): worst at "
                                   << m.where << "; first beyond it: " << m.first;
    if (AgentBatchVectorized() && expect_vector_lanes) {
      EXPECT_GT(lanes.vector, 0u) << scenario.name;
    }
    if (expect_per_agent_lanes) {
      EXPECT_GT(lanes.per_agent, 0u) << scenario.name;
    }
  }
}

class AgentBatchScenarioTest : public ::testing::TestWithParam<const char*> {};

TEST_P(AgentBatchScenarioTest, EqualsThePerAgentPath) {
  const Scenario scenario = Shortened(test_support::LoadConfigScenario(GetParam()), 30.0);
  ExpectBatchEqualsPerAgent(scenario, false);
}

INSTANTIATE_TEST_SUITE_P(RepositoryScenarios, AgentBatchScenarioTest,
                         ::testing::Values("table1_hexagon.yaml", "table1_hexagon_limited.yaml",
                                           "table1_robust.yaml", "table1_disturbed.yaml",
                                           "table3_transformation.yaml", "fig8_translation.yaml",
                                           "fig9_rotation.yaml", "polygon30.yaml",
                                           "surveillance_fig16.yaml"),
                         [](const ::testing::TestParamInfo<const char*>& param) {
                           std::string name = param.param;
                           name = name.substr(0, name.find('.'));
                           std::replace(name.begin(), name.end(), '-', '_');
                           return name;
                         });

TEST(AgentBatchTest, TheContinuousLawEqualsThePerAgentPath) {
  Scenario scenario = Shortened(test_support::LoadConfigScenario("table3_transformation.yaml"), 30);
  scenario.controller.law = ControlLaw::kContinuous;
  ExpectBatchEqualsPerAgent(scenario, false);
}

TEST(AgentBatchTest, AgentsAtRestTakeThePerAgentLawAndStillAgree) {
  // Agents that start at rest run the standstill hysteresis and the polar law, which the
  // batch leaves to FormationController2D, then the regular law in the vector lanes.
  Scenario scenario = Shortened(test_support::LoadConfigScenario("table1_hexagon.yaml"), 20.0);
  for (UnicycleState& z : scenario.agents) z.v = 0.0;
  ExpectBatchEqualsPerAgent(scenario, true);
  // A formation at rest: the polar law throughout.
  ExpectBatchEqualsPerAgent(test_support::LoadConfigScenario("stationary_hexagon.yaml"), true,
                            false);
}

TEST(AgentBatchTest, ASwarmThatIsNotAMultipleOfTheVectorWidth) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Scenario sc;
  sc.name = "random_103";
  sc.dt = 0.01;
  sc.duration = 8.0;
  sc.leader = ChapterTwoLeaderParams();
  sc.leader_initial = ChapterTwoLeaderStart();
  const int n = 103;
  sc.formation = RegularPolygonFormation(n, 20.0);
  for (int i = 0; i < n; ++i) {
    const double alpha = kTwoPi * i / n;
    sc.agents.push_back({-10 + 20 * std::cos(alpha) + 15 * u(rng),
                         -20 + 20 * std::sin(alpha) + 15 * u(rng), kPi * u(rng), 4 + 3 * u(rng)});
  }
  ExpectBatchEqualsPerAgent(sc, false);
}

TEST(AgentBatchTest, WithoutAnObserverTheStatesStillAgree) {
  // Simulation steps the batch without reports when nobody observes: what it leaves for
  // the next step must be what the reported path leaves. Both runners go unobserved until
  // the last tick, whose rows (the state before it and its control) are compared.
  const Scenario scenario = Shortened(test_support::LoadConfigScenario("polygon30.yaml"), 10.0);
  Simulation per_agent(scenario);
  Simulation batch(scenario, {true, 2});
  std::vector<AgentTickReport> expected, actual;
  Simulation::TickObserver to_expected, to_actual;
  to_expected.on_agent = [&](const AgentSample& s) { expected.push_back(s); };
  to_actual.on_agent = [&](const AgentSample& s) { actual.push_back(s); };
  while (per_agent.tick() < scenario.TickCount()) {
    per_agent.Tick();
    batch.Tick();
  }
  per_agent.Tick(to_expected);
  batch.Tick(to_actual);
  ASSERT_EQ(expected.size(), scenario.agents.size());
  const Mismatch m = CompareRuns(expected, actual);
  EXPECT_LE(m.worst, kTolerance) << "worst at " << m.where;
}

TEST(AgentBatchTest, RefusesWhatItCannotRun) {
  const Scenario three_d = test_support::LoadConfigScenario("climbing_two_ring.yaml");
  EXPECT_FALSE(AgentBatchRefusal(three_d).empty());
  try {
    Simulation sim(three_d, {true, 1});
    FAIL() << "a 3D run was accepted by the batch";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("2D agents only"), std::string::npos) << e.what();
  }
  const Scenario flat = test_support::LoadConfigScenario("table1_hexagon.yaml");
  EXPECT_TRUE(AgentBatchRefusal(flat).empty());
  EXPECT_THROW(Simulation(flat, {true, 0}), std::invalid_argument);
}

}  // namespace
}  // namespace swarm

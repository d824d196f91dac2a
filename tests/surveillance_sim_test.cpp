// Chapter IV in process: the surveillance scenarios of config/ (Fig. 16, 17 and their
// counter-examples) flown by swarm-sim's Simulation with the recorder's tally, and the
// loader's rules for the surveillance section.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>

#include "config/scenario/scenario_loader.h"
#include "sim/record/run_recorder.h"
#include "sim/runner/simulation.h"
#include "tests/support/scenarios.h"

namespace swarm {
namespace {

namespace fs = std::filesystem;

Scenario Load(const std::string& name) { return test_support::LoadConfigScenario(name); }

SurveillanceSummary Fly(const Scenario& sc) {
  const fs::path dir =
      fs::temp_directory_path() / ("swarm-surv-" + sc.name + "-" + std::to_string(::getpid()));
  RunRecorder rec(dir.string(), sc);
  Simulation sim(sc);
  rec.BeginFormation(0.0, sc.formation);
  Simulation::TickObserver obs;
  obs.on_leaders = [&](const LeaderSnapshot& s) { rec.RecordLeaders(sim.tick(), sim.time(), s); };
  obs.on_agent = [&](const AgentSample& a) { rec.RecordAgent(sim.tick(), sim.time(), a); };
  while (!sim.done()) sim.Tick(obs);
  const RunSummary summary = rec.Finish(0.0);
  fs::remove_all(dir);
  return summary.surveillance;
}

TEST(SurveillanceSimTest, Fig16PlannedSixCoverTheTargetWithinTheSpeedBand) {
  const Scenario sc = Load("surveillance_fig16.yaml");
  ASSERT_EQ(sc.agents.size(), 6u);  // N_I* = ceil(5.714)
  EXPECT_EQ(sc.surveillance.n_star, 6);
  EXPECT_EQ(sc.surveillance.n_naive, 4);
  const SurveillanceSummary s = Fly(sc);
  ASSERT_TRUE(s.enabled);
  EXPECT_DOUBLE_EQ(s.coverage, 1.0);
  EXPECT_EQ(s.longest_gap_s, 0.0);
  EXPECT_EQ(s.speed_breach_ticks, 0);
  EXPECT_GE(s.min_speed, 7.0 - 1e-9);
  EXPECT_LE(s.max_speed, 13.0 + 1e-9);
}

TEST(SurveillanceSimTest, Fig16NaiveFourLeaveGaps) {
  const Scenario sc = Load("surveillance_fig16_naive.yaml");
  ASSERT_EQ(sc.agents.size(), 4u);
  const SurveillanceSummary s = Fly(sc);
  EXPECT_LT(s.coverage, 0.9);
  EXPECT_GT(s.longest_gap_s, 0.5);
  EXPECT_EQ(s.speed_breach_ticks, 0);
}

TEST(SurveillanceSimTest, Fig17ThreeOnAHalfCircleCover) {
  const Scenario sc = Load("surveillance_fig17.yaml");
  ASSERT_EQ(sc.agents.size(), 3u);  // N_II* = ceil(2.99889)
  EXPECT_EQ(sc.surveillance.planned_case, SurveillanceCase::kCaseII);
  EXPECT_TRUE(sc.surveillance.half_circle);
  const SurveillanceSummary s = Fly(sc);
  EXPECT_DOUBLE_EQ(s.coverage, 1.0);
  EXPECT_EQ(s.speed_breach_ticks, 0);
}

TEST(SurveillanceSimTest, Fig17SpinningBackwardsLosesTheTarget) {
  const Scenario sc = Load("surveillance_fig17_reversed.yaml");
  const SurveillanceSummary s = Fly(sc);
  EXPECT_LT(s.coverage, 0.1);
  EXPECT_EQ(s.speed_breach_ticks, 0);  // the speeds are fine; the sensors look away
}

TEST(SurveillanceSimTest, TheBandFlownWithAnExplicitCountCoversWithGapsInsideTheSpeedBand) {
  const Scenario sc = Load("surveillance_band.yaml");
  EXPECT_EQ(sc.surveillance.planned_case, SurveillanceCase::kBand);
  ASSERT_EQ(sc.agents.size(), 4u);
  const SurveillanceSummary s = Fly(sc);
  EXPECT_GT(s.coverage, 0.8);
  EXPECT_LT(s.coverage, 1.0);
  EXPECT_GT(s.longest_gap_s, 0.1);
  EXPECT_EQ(s.speed_breach_ticks, 0);  // slots slower than V_min are left, not obeyed
}

// Realtime recordings tally coverage per leader period by sample time: a period no agent
// reported (a stall) counts as unseen, not as skipped.
TEST(SurveillanceSimTest, RecorderCountsUnreportedPeriodsAsGaps) {
  Scenario sc = Load("surveillance_fig17.yaml");
  const fs::path dir = fs::temp_directory_path() / ("swarm-gap-" + std::to_string(::getpid()));
  RunRecorder rec(dir.string(), sc, 0.05);
  rec.BeginFormation(0.0, sc.formation);
  AgentSample a{1, sc.agents[0], {}, true};
  for (long bucket : {0L, 1L, 4L, 5L}) {  // periods 2 and 3 missing
    rec.RecordAgent(0, 0.05 * static_cast<double>(bucket) + 0.01, a, bucket);
  }
  const SurveillanceSummary s = rec.Finish(0.0).surveillance;
  fs::remove_all(dir);
  EXPECT_DOUBLE_EQ(s.coverage, 4.0 / 6.0);
  EXPECT_NEAR(s.longest_gap_s, 0.1, 1e-12);
}

// With a detection hold (realtime recordings), periods nobody reported in are judged by
// the agents' last readings while those are at most the hold old, gaps after that.
TEST(SurveillanceSimTest, RecorderHoldsEachAgentsReadingUntilItGoesStale) {
  Scenario sc = Load("surveillance_fig17.yaml");
  const fs::path dir = fs::temp_directory_path() / ("swarm-hold-" + std::to_string(::getpid()));
  RunRecorder rec(dir.string(), sc, 0.05, 0.25);
  rec.BeginFormation(0.0, sc.formation);
  AgentSample a{1, sc.agents[0], {}, true};
  // Periods 2..6 start at most 0.25 s after the reading at 0.06 s; 7..19 do not.
  for (long bucket : {0L, 1L, 20L}) {
    rec.RecordAgent(0, 0.05 * static_cast<double>(bucket) + 0.01, a, bucket);
  }
  const SurveillanceSummary s = rec.Finish(0.0).surveillance;
  fs::remove_all(dir);
  EXPECT_DOUBLE_EQ(s.coverage, 8.0 / 21.0);
  EXPECT_NEAR(s.longest_gap_s, 13 * 0.05, 1e-12);
}

// Agents report at slightly different instants: in a period where only a blind agent
// reported, a seeing agent's reading from just before still stands.
TEST(SurveillanceSimTest, HeldReadingCoversAPeriodOnlyABlindAgentReportedIn) {
  Scenario sc = Load("surveillance_fig17.yaml");
  const fs::path dir = fs::temp_directory_path() / ("swarm-held-" + std::to_string(::getpid()));
  RunRecorder rec(dir.string(), sc, 0.05, 0.25);
  rec.BeginFormation(0.0, sc.formation);
  AgentSample seeing{1, sc.agents[0], {}, true};
  AgentSample blind{2, sc.agents[1], {}, false};
  rec.RecordAgent(0, 0.01, seeing, 0);
  rec.RecordAgent(0, 0.02, blind, 0);
  rec.RecordAgent(0, 0.06, blind, 1);  // agent 1's report for period 1 comes late, in 2
  rec.RecordAgent(0, 0.101, seeing, 2);
  rec.RecordAgent(0, 0.102, blind, 2);
  const SurveillanceSummary s = rec.Finish(0.0).surveillance;
  fs::remove_all(dir);
  EXPECT_DOUBLE_EQ(s.coverage, 1.0);
}

const std::string kBase =
    "name: s\ndt: 0.01\nduration: 1\n"
    "surveillance:\n"
    "  target: {position: [0, 0], heading: 0, speed: 10}\n"
    "  uav: {v_min: 7, v_max: 13}\n"
    "  sensor: {gamma: pi/2, l_min: 8, l_max: 12}\n"
    "  frame_rate: -0.3\n";

std::vector<std::string> ErrorsOf(const std::string& yaml, std::optional<int> n = std::nullopt) {
  try {
    ParseScenario(yaml, "s.yaml", n);
  } catch (const ConfigError& e) {
    return e.messages();
  }
  ADD_FAILURE() << "no ConfigError for:\n" << yaml;
  return {};
}

void ExpectOne(const std::vector<std::string>& m, const std::string& needle) {
  ASSERT_EQ(m.size(), 1u) << (m.empty() ? "" : m[0]);
  EXPECT_NE(m[0].find(needle), std::string::npos) << m[0];
}

TEST(SurveillanceLoaderTest, PlansTheCountAndPutsAgentsOnTheirSlots) {
  const Scenario sc = ParseScenario(kBase, "s.yaml");
  ASSERT_EQ(sc.agents.size(), 6u);
  EXPECT_EQ(sc.controller.limits.v_min, 7.0);
  EXPECT_EQ(sc.controller.limits.v_max, 13.0);
  EXPECT_EQ(sc.leader.frame_mode, FrameMode::kRate);
  EXPECT_DOUBLE_EQ(sc.leader.frame_rate.Value(0.0), -0.3);
  // Each UAV starts on its slot with the slot's speed: zero position error at t = 0.
  Simulation sim(sc);
  Simulation::TickObserver obs;
  obs.on_agent = [](const AgentSample& a) { EXPECT_LT(a.control.pos_err, 1e-9); };
  sim.Tick(obs);
  EXPECT_EQ(ParseScenario(kBase, "s.yaml", 6).agents.size(), 6u);
}

TEST(SurveillanceLoaderTest, RefusesWhatTheTargetOrThePlannerDecides) {
  ExpectOne(ErrorsOf(kBase + "leader: {speed: 1}\n"), "leader: not allowed in a surveillance");
  ExpectOne(ErrorsOf(kBase + "formation: hexagon\n"), "formation: not allowed in a surveillance");
  ExpectOne(ErrorsOf(kBase, 5), "the run has 6 UAVs (the planner's N*), but 5 were asked");
  ExpectOne(ErrorsOf(kBase + "controller: {limits: {v_max: 20}}\n"),
            "controller.limits.v_min/v_max: not allowed");
}

TEST(SurveillanceLoaderTest, InfeasibleFrameRateAndTheBandAreRefusedWithTheReason) {
  std::string fast = kBase;
  fast.replace(fast.find("frame_rate: -0.3"), 16, "frame_rate: -0.5");
  ExpectOne(ErrorsOf(fast + "  count: 6\n"),
            "surveillance.frame_rate = -0.5: infeasible: the slots need speeds in [5, 15] m/s, "
            "outside the UAVs' [7, 13]");
  // With count: plan the plan's own range rules first.
  ExpectOne(ErrorsOf(fast),
            "surveillance.frame_rate = -0.5: must lie in the plan's range "
            "[-0.29999999999999999, 0.29999999999999999] rad/s (case I, N* = 6)");
  // Fig. 17 spun backwards: the speeds fit, but N* covers only for Theta' > 0.
  std::string backwards = kBase;
  backwards.replace(backwards.find("speed: 10"), 9, "speed: 2.5");
  backwards.replace(backwards.find("gamma: pi/2"), 11, "gamma: 0.4");
  backwards.replace(backwards.find("frame_rate: -0.3"), 16, "frame_rate: -1");
  ExpectOne(ErrorsOf(backwards), "must lie in the plan's range");
  EXPECT_NO_THROW(ParseScenario(backwards + "  count: 3\n  spacing: half\n", "s.yaml"));
  std::string band = kBase;
  band.replace(band.find("speed: 10"), 9, "speed: 5");
  band.replace(band.find("frame_rate: -0.3"), 16, "frame_rate: 0.1");
  const auto m = ErrorsOf(band + "agents: [{x: 0, y: 0, theta: 0, v: 8}]\n");
  ExpectOne(m, "surveillance.count = plan: no plan for these inputs");
  EXPECT_NE(m[0].find("band"), std::string::npos) << m[0];
  // An explicit count flies the band anyway (with gaps, measured, not refused).
  EXPECT_NO_THROW(ParseScenario(band + "  count: 4\n", "s.yaml"));
}

TEST(SurveillanceLoaderTest, BadValuesNameTheirKey) {
  std::string bad = kBase;
  bad.replace(bad.find("gamma: pi/2"), 11, "gamma: 0");
  EXPECT_FALSE(ErrorsOf(bad).empty());
  ExpectOne(ErrorsOf(kBase + "  count: many\n"), "surveillance.count = many: must be `plan`");
  ExpectOne(ErrorsOf(kBase + "  spacing: third\n"), "surveillance.spacing = third");
  std::string neg = kBase;
  neg.replace(neg.find("speed: 10"), 9, "speed: -1");
  ExpectOne(ErrorsOf(neg), "surveillance.target.speed = -1: must be >= 0");
}

}  // namespace
}  // namespace swarm

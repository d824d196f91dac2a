// sim/runner/surveillance_flight.h: the band advice as flown. The planner's advice for
// config/surveillance_band.yaml (AdviseBandAsFlown over BandFlightOver) against what the
// file flies with the advised count, spacing and Theta' (the loader, swarm-sim's
// Simulation and the recorder's summary), N = 2, 3, 4, 6 and the N it says reaches 0.99.

#include "sim/runner/surveillance_flight.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "config/scenario/scenario_loader.h"
#include "sim/record/run_recorder.h"
#include "sim/runner/simulation.h"
#include "tests/support/scenarios.h"

namespace swarm {
namespace {

namespace fs = std::filesystem;

std::string BandYaml() {
  std::ifstream in(std::string(SWARM_SOURCE_DIR) + "/config/surveillance_band.yaml");
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// config/surveillance_band.yaml with `key: old` replaced by `key: value`.
std::string Replace(std::string yaml, const std::string& old_line, const std::string& new_line) {
  const auto at = yaml.find(old_line);
  EXPECT_NE(at, std::string::npos) << old_line;
  if (at != std::string::npos) yaml.replace(at, old_line.size(), new_line);
  return yaml;
}

// The band file edited to fly `f`, as a person following the advice would edit it.
Scenario BandFileFlying(const BandFormation& f) {
  char rate[64];
  std::snprintf(rate, sizeof rate, "%.17g", f.theta_rate);
  std::string yaml = BandYaml();
  yaml = Replace(yaml, "  count: 4\n", "  count: " + std::to_string(f.n) + "\n");
  yaml = Replace(yaml, "  frame_rate: 0.8\n", std::string("  frame_rate: ") + rate + "\n");
  yaml =
      Replace(yaml, "  spacing: full\n", f.half_circle ? "  spacing: half\n" : "  spacing: full\n");
  return ParseScenario(yaml, "surveillance_band.yaml");
}

// What swarm-sim reports for a scenario: Simulation, RunRecorder, summary.json's numbers.
SurveillanceSummary FlownBySwarmSim(const Scenario& sc) {
  const fs::path dir =
      fs::temp_directory_path() /
      ("swarm-flight-" + std::to_string(sc.AgentCount()) + "-" + std::to_string(::getpid()));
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

TEST(SurveillanceFlightTest, AFlightTalliesWhatTheRecorderTallies) {
  const Scenario sc = test_support::LoadConfigScenario("surveillance_band.yaml");
  const BandFlightTally flown = FlySurveillance(sc);
  const SurveillanceSummary recorded = FlownBySwarmSim(sc);
  EXPECT_EQ(flown.coverage, recorded.coverage);
  EXPECT_EQ(flown.longest_gap_s, recorded.longest_gap_s);
  EXPECT_EQ(flown.min_speed, recorded.min_speed);
  EXPECT_EQ(flown.max_speed, recorded.max_speed);
  EXPECT_EQ(flown.speed_breach_ticks, recorded.speed_breach_ticks);
}

TEST(SurveillanceFlightTest, AnotherFormationIsWhatTheEditedFileFlies) {
  const Scenario sc = test_support::LoadConfigScenario("surveillance_band.yaml");
  const BandFormation f{6, true, 0.55};
  const Scenario derived = WithBandFormation(sc, f);
  const Scenario edited = BandFileFlying(f);
  ASSERT_EQ(derived.agents.size(), 6u);
  ASSERT_EQ(edited.agents.size(), 6u);
  for (std::size_t i = 0; i < 6; ++i) {
    EXPECT_EQ(derived.formation.slots[i].alpha, edited.formation.slots[i].alpha);
    EXPECT_EQ(derived.agents[i].Position(), edited.agents[i].Position());
    EXPECT_EQ(derived.agents[i].v, edited.agents[i].v);
  }
  EXPECT_EQ(derived.leader.frame_rate.Value(0.0), 0.55);
  EXPECT_EQ(derived.controller.limits.v_min, 7.0);
  EXPECT_EQ(derived.controller.limits.v_max, 13.0);
  // V_max is a rule in the band too: a circle spinning faster than (V_max - v_t)/d is
  // refused with the loader's message.
  EXPECT_THROW(WithBandFormation(sc, {2, false, 0.9}), std::invalid_argument);
}

// The table: the advice and the edited file's run agree within 0.02 for N = 2, 3,
// 4, 6 (they are the same flight, so they agree exactly while the advice flies what the
// file flies), and the advice names the N that reaches coverage 0.99.
TEST(SurveillanceFlightTest, TheBandAdviceIsWhatIsFlown) {
  const Scenario sc = test_support::LoadConfigScenario("surveillance_band.yaml");
  const auto start = std::chrono::steady_clock::now();
  const FlownBandAdvice advice =
      AdviseBandAsFlown(SurveillanceInputsOf(sc.surveillance), BandFlightOver(sc));
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("advice: %d flights, %.2f s\n", advice.flights, seconds);
  ASSERT_GE(advice.options.size(), 6u);
  for (const FlownBandOption& o : advice.options) {
    std::printf("  N %2d  %s  Theta' %.3f  advised %.4f  rejoin-at-once %.4f  gap %.2f s\n",
                o.formation.n, o.formation.half_circle ? "pi/N " : "2pi/N", o.formation.theta_rate,
                o.flown.coverage, o.kinematic_coverage, o.flown.longest_gap_s);
  }
  for (int n : {2, 3, 4, 6}) {
    const FlownBandOption& o = advice.options[static_cast<std::size_t>(n - 1)];
    ASSERT_EQ(o.formation.n, n);
    const SurveillanceSummary flown = FlownBySwarmSim(BandFileFlying(o.formation));
    std::printf("  N %d: advised %.4f, flown %.4f\n", n, o.flown.coverage, flown.coverage);
    EXPECT_NEAR(o.flown.coverage, flown.coverage, 0.02) << "N = " << n;
    EXPECT_EQ(flown.speed_breach_ticks, 0);
  }
  // The N it names for 0.99 (12 with this build's law; the figures move with the law),
  // both sides of the threshold confirmed by the edited file's run.
  std::printf("  N for 0.99: %d\n", advice.n_for_goal);
  for (std::size_t i = 0; i + 1 < advice.options.size(); ++i) {
    EXPECT_LT(advice.options[i].flown.coverage, 0.99);
  }
  if (advice.n_for_goal == 0) {
    EXPECT_EQ(advice.options.size(), 12u);
    EXPECT_LT(advice.options.back().flown.coverage, 0.99);
    return;
  }
  EXPECT_EQ(advice.options.back().formation.n, advice.n_for_goal);
  EXPECT_GE(advice.options.back().flown.coverage, 0.99);
  EXPECT_GE(FlownBySwarmSim(BandFileFlying(advice.options.back().formation)).coverage, 0.99);
  if (advice.n_for_goal > 1) {
    const BandFormation below = advice.options[advice.options.size() - 2].formation;
    EXPECT_LT(FlownBySwarmSim(BandFileFlying(below)).coverage, 0.99);
  }
}

}  // namespace
}  // namespace swarm

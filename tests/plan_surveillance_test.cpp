// coordinator/process/plan_surveillance.h: plan-surveillance's report and exit statuses
// (no DDS).
#include "coordinator/process/plan_surveillance.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

namespace swarm {
namespace {

int Plan(const PlanSurveillanceArgs& args, std::string* out, std::string* err) {
  std::ostringstream o, e;
  const int rc = PlanSurveillanceCommand(args, o, e);
  *out = o.str();
  *err = e.str();
  return rc;
}

TEST(PlanSurveillanceTest, CaseIPlanTextAndJson) {
  PlanSurveillanceArgs args;
  args.v_min = "7";
  args.v_max = "13";
  args.gamma = "1.5708";
  args.v_target = "10";
  args.range = "8:12";
  std::string out, err;
  EXPECT_EQ(Plan(args, &out, &err), 0) << err;
  EXPECT_EQ(out.rfind("case          I\n", 0), 0u) << out;
  EXPECT_NE(out.find("N*            6  (ceil(5.71427235); naive ceil(2 pi/gamma) = 4)\n"),
            std::string::npos)
      << out;
  EXPECT_NE(out.find("              6    -1.047198     -60.0000\n"), std::string::npos) << out;
  args.json = true;
  EXPECT_EQ(Plan(args, &out, &err), 0);
  const nlohmann::json j = nlohmann::json::parse(out);
  EXPECT_EQ(j["case"], "I");
  EXPECT_EQ(j["plan"]["n_star"], 6);
}

TEST(PlanSurveillanceTest, BadArgumentsExit2NamingTheOption) {
  PlanSurveillanceArgs args;
  args.v_min = "x";
  args.v_max = "13";
  args.gamma = "1.5708";
  std::string out, err;
  EXPECT_EQ(Plan(args, &out, &err), 2);
  EXPECT_NE(err.find("swarm-coordinator plan-surveillance: --vmin = 'x': must be a number\n"),
            std::string::npos)
      << err;
  EXPECT_NE(err.find("--vt is required"), std::string::npos) << err;
  EXPECT_TRUE(out.empty());
}

// The flown advice: per N the best circle up to the first N covering the goal, which the
// report names. The coverage figures are those of the agents' law in this build (they
// move with it), so the checks here are of the report, not of the figures: those are
// checked against swarm-sim in surveillance_flight_test.cpp.
void ExpectFlownAdviceReachesItsN(const nlohmann::json& flown, double goal) {
  ASSERT_TRUE(flown.is_object());
  const nlohmann::json& options = flown["options"];
  ASSERT_FALSE(options.empty());
  for (std::size_t i = 0; i < options.size(); ++i) {
    EXPECT_EQ(options[i]["n"], static_cast<int>(i) + 1);
    EXPECT_GT(options[i]["theta_rate"].get<double>(), 0.0);
    EXPECT_LE(options[i]["theta_rate"].get<double>(), flown["theta_rate_cap"].get<double>());
    EXPECT_EQ(options[i]["speed_breach_ticks"], 0);
    if (i + 1 < options.size()) {
      EXPECT_LT(options[i]["coverage"].get<double>(), goal);
    }
  }
  if (flown["n_for_goal"].is_null()) {
    EXPECT_EQ(options.size(), 12u);
  } else {
    EXPECT_EQ(flown["n_for_goal"], options.size());
    EXPECT_GE(options.back()["coverage"].get<double>(), goal);
  }
}

TEST(PlanSurveillanceTest, TheBandHasNoPlanButAdvice) {
  PlanSurveillanceArgs args;
  args.v_min = "7";
  args.v_max = "13";
  args.gamma = "1.5708";
  args.v_target = "5";
  args.json = true;
  std::string out, err;
  EXPECT_EQ(Plan(args, &out, &err), 1);
  EXPECT_NE(err.find("no plan (case band)"), std::string::npos) << err;
  EXPECT_NE(err.find("  feasible if you lower V_min to v_t = 5 or less"), std::string::npos);
  const nlohmann::json j = nlohmann::json::parse(out);
  // The rejoin-at-once estimate: two UAVs pi apart cover every phase.
  EXPECT_EQ(j["band_advice"]["options"][1]["coverage"], 1.0);
  const nlohmann::json& flown = j["band_advice_flown"];
  EXPECT_EQ(flown["target"], "on a straight line");
  EXPECT_EQ(flown["duration"], 60.0);
  EXPECT_EQ(flown["dt"], 0.01);
  ExpectFlownAdviceReachesItsN(flown, 0.99);
  if (flown["options"].size() >= 2) {
    EXPECT_EQ(flown["options"][1]["kinematic_coverage"], 1.0);
  }

  args.json = false;
  EXPECT_EQ(Plan(args, &out, &err), 1);
  EXPECT_NE(out.find("target on a straight line;"), std::string::npos) << out;
  EXPECT_NE(out.find("   N  spacing  Theta' [rad/s]  coverage  longest gap [s]  rejoin at once\n"),
            std::string::npos)
      << out;
  if (!flown["n_for_goal"].is_null()) {
    char line[160];
    std::snprintf(line, sizeof line, "the smallest N covering >= 0.99 as flown: %d (%.4f at",
                  flown["n_for_goal"].get<int>(),
                  flown["options"].back()["coverage"].get<double>());
    EXPECT_NE(out.find(line), std::string::npos) << line << "\n" << out;
  }
}

// With the band's scenario file the target turns as the file says; the advice is flown
// for it (here up to the first N covering 0.9).
TEST(PlanSurveillanceTest, TheBandFlownAsTheScenarioFileFliesIt) {
  PlanSurveillanceArgs args;
  args.scenario = std::string(SWARM_SOURCE_DIR) + "/config/surveillance_band.yaml";
  args.coverage_goal = "0.9";
  args.json = true;
  std::string out, err;
  EXPECT_EQ(Plan(args, &out, &err), 1) << err;
  EXPECT_NE(err.find("no plan (case band)"), std::string::npos) << err;
  const nlohmann::json j = nlohmann::json::parse(out);
  const nlohmann::json& flown = j["band_advice_flown"];
  EXPECT_EQ(flown["target"],
            "turning at omega_t = 0.5 sin(0.3 t) rad/s as " + args.scenario + " flies it")
      << flown["target"];
  EXPECT_EQ(flown["duration"], 60.0);
  EXPECT_EQ(flown["coverage_goal"], 0.9);
  EXPECT_NEAR(flown["theta_rate_cap"].get<double>(), 0.8, 1e-15);
  ExpectFlownAdviceReachesItsN(flown, 0.9);
}

TEST(PlanSurveillanceTest, ScenarioExcludesTheInputOptionsAndTheGoalIsAFraction) {
  PlanSurveillanceArgs args;
  args.scenario = std::string(SWARM_SOURCE_DIR) + "/config/surveillance_band.yaml";
  args.v_min = "7";
  std::string out, err;
  EXPECT_EQ(Plan(args, &out, &err), 2);
  EXPECT_NE(err.find("--vmin: not with --scenario"), std::string::npos) << err;
  args.v_min.clear();
  args.scenario = std::string(SWARM_SOURCE_DIR) + "/config/table1_hexagon.yaml";
  EXPECT_EQ(Plan(args, &out, &err), 2);
  EXPECT_NE(err.find("not a surveillance scenario"), std::string::npos) << err;
  args.scenario = "/nonexistent.yaml";
  EXPECT_EQ(Plan(args, &out, &err), 2);
  EXPECT_NE(err.find("--scenario"), std::string::npos) << err;
  PlanSurveillanceArgs goal;
  goal.v_min = "7";
  goal.v_max = "13";
  goal.gamma = "pi/2";
  goal.v_target = "5";
  goal.coverage_goal = "1.5";
  EXPECT_EQ(Plan(goal, &out, &err), 2);
  EXPECT_NE(err.find("--coverage-goal = 1.5: must be in (0, 1]"), std::string::npos) << err;
  goal.coverage_goal = "most";
  EXPECT_EQ(Plan(goal, &out, &err), 2);
  EXPECT_NE(err.find("--coverage-goal = 'most': must be a number"), std::string::npos) << err;
}

}  // namespace
}  // namespace swarm

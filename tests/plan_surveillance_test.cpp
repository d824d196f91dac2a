// coordinator/process/plan_surveillance.h: plan-surveillance's report and exit statuses
// (no DDS).
#include "coordinator/process/plan_surveillance.h"

#include <gtest/gtest.h>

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

TEST(PlanSurveillanceTest, TheBandHasNoPlanButAdvice) {
  PlanSurveillanceArgs args;
  args.v_min = "7";
  args.v_max = "13";
  args.gamma = "1.5708";
  args.v_target = "5";
  std::string out, err;
  EXPECT_EQ(Plan(args, &out, &err), 1);
  EXPECT_NE(err.find("no plan (case band)"), std::string::npos) << err;
  EXPECT_NE(err.find("  feasible if you lower V_min to v_t = 5 or less"), std::string::npos);
  // Flown for a target on a straight line, two UAVs pi apart cover fully, as the
  // rejoin-at-once estimate says (docs/math.md section 6.7).
  EXPECT_NE(out.find("target on a straight line;"), std::string::npos) << out;
  EXPECT_NE(out.find("the smallest N covering >= 0.99 as flown: 2 (1.0000 at Theta' = 0.8, "
                     "2pi/N spacing)"),
            std::string::npos)
      << out;
  args.json = true;
  EXPECT_EQ(Plan(args, &out, &err), 1);
  const nlohmann::json j = nlohmann::json::parse(out);
  EXPECT_EQ(j["band_advice_flown"]["n_for_goal"], 2);
  EXPECT_EQ(j["band_advice_flown"]["options"][1]["coverage"], 1.0);
  EXPECT_EQ(j["band_advice_flown"]["options"][1]["kinematic_coverage"], 1.0);
  EXPECT_EQ(j["band_advice"]["options"][1]["coverage"], 1.0);
}

// With the band's scenario file the target turns as the file says, and the flown advice
// falls short of the rejoin-at-once estimate (here up to the first N covering 0.9).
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
  ASSERT_EQ(flown["n_for_goal"], 4);  // 0.81, 0.88, 0.91 for N = 2, 3, 4
  EXPECT_NEAR(flown["options"][3]["coverage"].get<double>(), 0.9083, 1e-4);
  EXPECT_EQ(flown["options"][3]["theta_rate"], 0.8);
  EXPECT_LT(flown["options"][1]["coverage"].get<double>(), 0.85);
  EXPECT_EQ(flown["options"][1]["kinematic_coverage"], 1.0);
  EXPECT_EQ(flown["options"][3]["speed_breach_ticks"], 0);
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

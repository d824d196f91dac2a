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
  EXPECT_NE(out.find("(coverage 1 from N = 2 on; --json lists every N)"), std::string::npos) << out;
}

}  // namespace
}  // namespace swarm

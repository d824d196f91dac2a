// The coordinator's parts that need no DDS (coordinator/process: cli_requests,
// status_table, plan_surveillance): what the command line checks before it sends, the
// status table, and plan-surveillance's report.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>

#include "coordinator/process/cli_requests.h"
#include "coordinator/process/plan_surveillance.h"
#include "coordinator/process/status_table.h"

namespace swarm {
namespace {

RunFacts RunOf(int n, AgentModel model = AgentModel::k2D) {
  RunFacts r;
  r.agent_count = n;
  r.model = model;
  return r;
}

// A formation file in a temporary folder, removed at the end of the test.
class FormationFile {
 public:
  explicit FormationFile(const std::string& yaml) {
    char dir[] = "/tmp/coordinator_cli_test_XXXXXX";
    folder_ = mkdtemp(dir);
    path_ = folder_ + "/formation.yaml";
    std::ofstream(path_) << yaml;
  }
  ~FormationFile() {
    std::remove(path_.c_str());
    rmdir(folder_.c_str());
  }
  const std::string& path() const { return path_; }

 private:
  std::string folder_;
  std::string path_;
};

std::string Joined(const ReshapeResolution& r) {
  std::string all;
  for (const auto& e : r.errors) all += e + "\n";
  return all;
}

TEST(CliRequestsTest, BuiltinNamesResolveForTheRun) {
  const ReshapeResolution line = ResolveReshape("line", -1, RunOf(6));
  ASSERT_TRUE(line.formation) << Joined(line);
  EXPECT_EQ(line.formation->name, "line");
  EXPECT_EQ(line.formation->slots.size(), 6u);
  const ReshapeResolution polygon = ResolveReshape("polygon", 20000, RunOf(30));
  ASSERT_TRUE(polygon.formation) << Joined(polygon);
  EXPECT_EQ(polygon.formation->slots.size(), 30u);
  EXPECT_TRUE(ResolveReshape("two_ring", -1, RunOf(6, AgentModel::k3D)).formation);
}

TEST(CliRequestsTest, UnknownOrInapplicableNamesAreRefusedWithTheChoices) {
  const ReshapeResolution r = ResolveReshape("pentagram", -1, RunOf(6));
  EXPECT_FALSE(r.formation);
  ASSERT_EQ(r.errors.size(), 1u);
  EXPECT_EQ(r.errors[0].rfind("unknown formation 'pentagram' (built-in: hexagon, ", 0), 0u)
      << r.errors[0];
  // hexagon has 6 slots: the wrong agent count; a 3D shape in a 2D run.
  const ReshapeResolution seven = ResolveReshape("hexagon", -1, RunOf(7));
  EXPECT_FALSE(seven.formation);
  EXPECT_EQ(seven.errors.at(0),
            "hexagon.slots: has 6 slots for 7 agents; the slot count must equal the agent count");
  EXPECT_FALSE(ResolveReshape("octahedron", -1, RunOf(6)).formation);
}

TEST(CliRequestsTest, FormationFilesAreParsedAndValidatedLocally) {
  const FormationFile good("name: wide\nslots:\n" + [] {
    std::string s;
    for (int i = 0; i < 6; ++i) s += "  - {d: 12, alpha: " + std::to_string(i) + "}\n";
    return s;
  }());
  const ReshapeResolution ok = ResolveReshape(good.path(), -1, RunOf(6));
  ASSERT_TRUE(ok.formation) << Joined(ok);
  EXPECT_EQ(ok.formation->name, "wide");
  EXPECT_EQ(ok.formation->slots[5].alpha, 5.0);

  const FormationFile bad("name: broken\nslots:\n  - {d: 10, alpha: 0}\n  - {d: -1, alpha: 1}\n");
  const ReshapeResolution negative = ResolveReshape(bad.path(), -1, RunOf(2));
  EXPECT_FALSE(negative.formation);
  EXPECT_NE(Joined(negative).find("slots[1].d = -1: must be > 0"), std::string::npos)
      << Joined(negative);
  EXPECT_NE(Joined(negative).find(bad.path() + ":"), std::string::npos) << Joined(negative);

  const FormationFile three(
      "name: three\nslots:\n  - {d: 10, alpha: 0}\n  - {d: 10, alpha: 2}\n  - {d: 10, alpha: 4}\n");
  const ReshapeResolution wrong_count = ResolveReshape(three.path(), -1, RunOf(6));
  EXPECT_FALSE(wrong_count.formation);
  EXPECT_NE(Joined(wrong_count).find("3 slots for 6 agents"), std::string::npos)
      << Joined(wrong_count);

  const FormationFile nan("name: nan\nslots:\n  - {d: .nan, alpha: 0}\n");
  EXPECT_FALSE(ResolveReshape(nan.path(), -1, RunOf(1)).formation);

  const FormationFile long_name("name: " + std::string(33, 'n') +
                                "\nslots:\n  - {d: 3, alpha: 0}\n");
  const ReshapeResolution too_long = ResolveReshape(long_name.path(), -1, RunOf(1));
  EXPECT_FALSE(too_long.formation);
  EXPECT_NE(Joined(too_long).find("at most 32 characters"), std::string::npos) << Joined(too_long);
}

TEST(CliRequestsTest, APathToNothingIsNoSuchFile) {
  EXPECT_EQ(CheckReshapeTarget("/nonexistent/formation.yaml").value(),
            "/nonexistent/formation.yaml: no such file");
  EXPECT_TRUE(CheckReshapeTarget("missing.yaml").has_value());
  EXPECT_FALSE(CheckReshapeTarget("line").has_value());  // a name, resolved later
  EXPECT_FALSE(ResolveReshape("/nonexistent/formation.yaml", -1, RunOf(6)).formation);
}

TEST(CliRequestsTest, TheTickMustNotHavePassed) {
  RunFacts run = RunOf(6);
  run.leader_tick = 500;
  EXPECT_TRUE(ResolveReshape("line", 501, run).formation);
  EXPECT_TRUE(ResolveReshape("line", -1, run).formation);
  const ReshapeResolution passed = ResolveReshape("line", 500, run);
  EXPECT_FALSE(passed.formation);
  EXPECT_EQ(passed.errors.at(0), "tick 500 has passed (the leader is at tick 500)");
  EXPECT_FALSE(ResolveReshape("line", -7, run).formation);
  run.leader_tick.reset();  // leader not heard yet: any tick is ahead
  EXPECT_TRUE(ResolveReshape("line", 0, run).formation);
}

TEST(StatusTableTest, JsonTableAndTheRunsFactsAgree) {
  SwarmMonitor monitor(3, 1'000'000'000);
  monitor.Observe(1, 100, 42, 1, 0.5, 0.25, -0.125, ControlMode::kFeedbackLinearization);
  monitor.Observe(2, 100, 41, 1, 1e-4, 2e-4, 3e-4, ControlMode::kPolar);
  StatusFacts facts;
  facts.agent_count = 3;
  facts.leader = StatusFacts::Leader{42, 0.42, 1, "line"};
  facts.bad_samples = 2;
  const nlohmann::json j = StatusJson(facts, monitor, 200, true);
  EXPECT_EQ(j["alive"], 2);
  EXPECT_EQ(j["agents"].size(), 3u);
  EXPECT_FALSE(j["agents"][2].contains("pos_err"));
  const std::string table = FormatStatus(j);
  EXPECT_NE(table.find("leader: tick 42, t = 0.42 s, epoch 1 (line)"), std::string::npos) << table;
  EXPECT_NE(table.find("agents alive: 2 of 3"), std::string::npos) << table;
  EXPECT_NE(table.find("e_l [m^2]"), std::string::npos) << table;
  EXPECT_NE(table.find("    3  no     never seen"), std::string::npos) << table;

  const nlohmann::json brief = StatusJson(facts, monitor, 200, false);
  EXPECT_FALSE(brief.contains("agents"));
  const std::optional<RunFacts> run = RunFactsFromStatus(brief);
  ASSERT_TRUE(run);
  EXPECT_EQ(run->agent_count, 3);
  EXPECT_EQ(run->model, AgentModel::k2D);
  EXPECT_EQ(run->leader_tick, 42u);

  facts.model = AgentModel::k3D;
  facts.leader.reset();
  const nlohmann::json three_d = StatusJson(facts, SwarmMonitor(3, 1), 0, true);
  EXPECT_NE(FormatStatus(three_d).find("|E_xy| [m]"), std::string::npos);
  EXPECT_NE(FormatStatus(three_d).find("leader: not heard yet"), std::string::npos);
  EXPECT_EQ(RunFactsFromStatus(three_d)->model, AgentModel::k3D);
  EXPECT_FALSE(RunFactsFromStatus(three_d)->leader_tick);
  EXPECT_FALSE(RunFactsFromStatus(nlohmann::json::parse("{\"model\": \"2d\"}")));
  EXPECT_FALSE(RunFactsFromStatus(nlohmann::json::parse("[1]")));
}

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

// coordinator/process/cli_requests.h: what the command line checks before it sends a
// reshape (no DDS).
#include "coordinator/process/cli_requests.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <string>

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

TEST(CliRequestsTest, ATickThatHasPassedIsTheRunsToRefuse) {
  RunFacts run = RunOf(6);
  run.leader_tick = 500;
  EXPECT_TRUE(ResolveReshape("line", 501, run).formation);
  EXPECT_TRUE(ResolveReshape("line", -1, run).formation);
  // The status read may be stale either way: the coordinator refuses (exit 1), as it did
  // before the CLI resolved formations itself.
  EXPECT_TRUE(ResolveReshape("line", 500, run).formation);
  const ReshapeResolution bad = ResolveReshape("line", -7, run);
  EXPECT_FALSE(bad.formation);
  EXPECT_EQ(bad.errors.at(0), "--at-tick -7: must be a tick >= 0");
}

}  // namespace
}  // namespace swarm

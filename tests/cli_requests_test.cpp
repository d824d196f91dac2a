// coordinator/process/cli_requests.h: what the command line checks before it sends a
// reshape (no DDS).
#include "coordinator/process/cli_requests.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "config/scenario/did_you_mean.h"
#include "tests/support/test_support.h"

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
  // octahedron has 6 slots: the wrong agent count; a 3D shape in a 2D run.
  const ReshapeResolution seven = ResolveReshape("octahedron", -1, RunOf(7, AgentModel::k3D));
  EXPECT_FALSE(seven.formation);
  EXPECT_EQ(seven.errors.at(0),
            "octahedron.slots: has 6 slots for 7 agents; the slot count must equal the agent "
            "count");
  EXPECT_FALSE(ResolveReshape("octahedron", -1, RunOf(6)).formation);
}

TEST(CliRequestsTest, ShapesResolveForAnyCountWithASpacing) {
  for (int n : {30, 500}) {
    const ReshapeResolution line = ResolveReshape("line", -1, RunOf(n));
    ASSERT_TRUE(line.formation) << Joined(line);
    EXPECT_EQ(line.formation->slots.size(), static_cast<std::size_t>(n));
    const ReshapeResolution spaced = ResolveReshape("hexagon", -1, RunOf(n), 2.0);
    ASSERT_TRUE(spaced.formation) << Joined(spaced);
    EXPECT_EQ(spaced.formation->slots.front().d, 2.0);
  }
  const ReshapeResolution tight = ResolveReshape("grid", -1, RunOf(30), 1e-9);
  EXPECT_FALSE(tight.formation);
  EXPECT_EQ(tight.errors.at(0).rfind("formation 'grid': spacing = ", 0), 0u) << Joined(tight);
}

TEST(CliRequestsTest, ArgumentsAreCheckedBeforeTheRunIsLookedFor) {
  EXPECT_EQ(CheckReshapeArguments("line", std::nullopt), std::nullopt);
  EXPECT_EQ(CheckReshapeArguments("two_ring", std::nullopt), std::nullopt);  // a 3D run's
  EXPECT_EQ(CheckReshapeArguments("wedge", 3.0), std::nullopt);
  EXPECT_EQ(CheckReshapeArguments("pentagon", std::nullopt).value_or(""),
            "unknown formation 'pentagon' (built-in: hexagon, line, triangle, polygon, grid, "
            "wedge, octahedron, two_ring; or a YAML file with slots); did you mean 'hexagon'?");
  EXPECT_EQ(CheckReshapeArguments("line", 1e-7).value_or("").rfind("--spacing = ", 0), 0u);
  EXPECT_EQ(CheckReshapeArguments("octahedron", 2.0).value_or(""),
            "--spacing: octahedron takes no spacing (its size is its radius)");
  EXPECT_EQ(CheckReshapeArguments("no/such.yaml", std::nullopt).value_or(""),
            "no/such.yaml: no such file");
  const FormationFile file("name: one\nslots: [{d: 1, alpha: 0}]\n");
  EXPECT_EQ(CheckReshapeArguments(file.path(), std::nullopt), std::nullopt);
  EXPECT_NE(CheckReshapeArguments(file.path(), 2.0).value_or("").find("has its own slots"),
            std::string::npos);
  // An empty or malformed file: the loader's messages, before anything is sent.
  const FormationFile empty("");
  EXPECT_FALSE(ResolveReshape(empty.path(), -1, RunOf(1)).formation);
  const FormationFile malformed("name: [\n");
  const ReshapeResolution bad = ResolveReshape(malformed.path(), -1, RunOf(1));
  EXPECT_FALSE(bad.formation);
  EXPECT_NE(Joined(bad).find("YAML syntax error"), std::string::npos) << Joined(bad);
}

// ---------------------------------------------------------------- did you mean

TEST(CliRequestsTest, AssignOptionNamesAPolicy) {
  std::string why;
  EXPECT_EQ(ParseAssignOption("fixed", &why), AssignmentPolicy::kFixed);
  EXPECT_EQ(ParseAssignOption("min_travel", &why), AssignmentPolicy::kMinTravel);
  EXPECT_FALSE(ParseAssignOption("min-travel", &why));
  EXPECT_EQ(why,
            "--assign min-travel: must be fixed, min_travel (fixed: agent i takes slot i; "
            "min_travel: least total squared travel); did you mean 'min_travel'?");
  EXPECT_FALSE(ParseAssignOption("hungarian", nullptr));
}

TEST(DidYouMean, EditDistanceAndTheNearestName) {
  EXPECT_EQ(EditDistance("", ""), 0u);
  EXPECT_EQ(EditDistance("reshap", "reshape"), 1u);
  EXPECT_EQ(EditDistance("kitten", "sitting"), 3u);
  EXPECT_EQ(EditDistance("abc", ""), 3u);
  EXPECT_EQ(EditDistance("pentagon", "hexagon"), 3u);
  const std::vector<std::string> names = {"hexagon", "line", "triangle", "polygon"};
  EXPECT_EQ(NearestName("hexagn", names), "hexagon");
  EXPECT_EQ(NearestName("lin", names), "line");
  EXPECT_EQ(NearestName("square", names), std::nullopt);  // too far from all
  EXPECT_EQ(NearestName("line", names), std::nullopt);    // known: nothing to suggest
  EXPECT_EQ(DidYouMean("polygn", names), "; did you mean 'polygon'?");
  EXPECT_EQ(DidYouMean("xyz", names), "");
}

// ---------------------------------------------------------------- the command's words

const std::vector<CommandOptions> kCommands = {
    {"reshape", {"--at-tick", "--spacing", "--domain", "--discovery", "--timeout"}},
    {"guide", {"--speed", "--omega", "--domain"}},
    {"run", {"--scenario", "-n"}},
};

TEST(CommandWords, UnknownCommandsAndOptionsSuggestTheNearest) {
  EXPECT_EQ(CheckCommandWords({"reshap", "line"}, kCommands).value_or(""),
            "unknown command 'reshap'; did you mean 'reshape'?");
  EXPECT_EQ(CheckCommandWords({"fly"}, kCommands).value_or(""),
            "unknown command 'fly' (commands: reshape, guide, run)");
  EXPECT_EQ(CheckCommandWords({}, kCommands).value_or(""),
            "a command is required: reshape, guide, run");
  EXPECT_EQ(CheckCommandWords({"guide", "--sped", "2", "--omega", "0"}, kCommands).value_or(""),
            "guide: unknown option '--sped'; did you mean '--speed'?");
  EXPECT_EQ(CheckCommandWords({"reshape", "line", "--spacing=0.5x"}, kCommands), std::nullopt);
  EXPECT_EQ(CheckCommandWords({"reshape", "line", "--spaceing=2"}, kCommands).value_or(""),
            "reshape: unknown option '--spaceing'; did you mean '--spacing'?");
  EXPECT_EQ(CheckCommandWords({"run", "-x"}, kCommands).value_or(""),
            "run: unknown option '-x' (options: --scenario, -n)");
}

TEST(CommandWords, NumbersAnglesAndHelpAreNoUnknownOptions) {
  EXPECT_EQ(CheckCommandWords({"guide", "--speed", "-2", "--omega", "-0.1"}, kCommands),
            std::nullopt);
  EXPECT_EQ(CheckCommandWords({"guide", "--speed", "1", "--omega", "-pi/4"}, kCommands),
            std::nullopt);
  EXPECT_EQ(CheckCommandWords({"guide", "--help"}, kCommands), std::nullopt);
  EXPECT_EQ(CheckCommandWords({"--help"}, kCommands), std::nullopt);
  EXPECT_EQ(CheckCommandWords({"run", "-n", "3", "--", "--anything"}, kCommands), std::nullopt);
}

// ---------------------------------------------------------------- finding the run

// A stand-in coordinator: /bin/sleep through a link named swarm-coordinator, so its
// command line is a coordinator's; stopped by its PID when the test ends.
class StandInCoordinator {
 public:
  explicit StandInCoordinator(const test_support::TempDir& dir)
      : link_(dir.path() + "/swarm-coordinator") {
    std::filesystem::create_symlink("/bin/sleep", link_);
    child_.emplace(std::vector<std::string>{link_, "60"});
    // Its start time, once it runs the link (the exec may still be under way).
    for (int i = 0; i < 500 && start_ < 0; ++i) {
      const std::string stat = test_support::ReadAll("/proc/" + std::to_string(pid()) + "/stat");
      std::istringstream rest(stat.substr(stat.rfind(')') + 1));
      std::vector<std::string> f;
      for (std::string w; rest >> w;) f.push_back(w);
      const long long start = f.size() > 19 ? std::stoll(f[19]) : -1;
      if (start >= 0 && IsRecordedProcess(pid(), start, "swarm-coordinator")) start_ = start;
      if (start_ < 0) usleep(10000);
    }
  }
  long pid() const { return static_cast<long>(child_->pid()); }
  long long start() const { return start_; }

 private:
  std::string link_;
  std::optional<test_support::BackgroundChild> child_;
  long long start_ = -1;
};

std::string RunJson(long pid, long long start, int domain, const std::string& discovery) {
  return "{\"domain\": " + std::to_string(domain) +
         (discovery.empty() ? "" : ", \"discovery\": \"" + discovery + "\"") +
         ", \"pids\": {\"coordinator\": " + std::to_string(pid) +
         ", \"agents\": {}}, \"start_times\": {\"coordinator\": " + std::to_string(start) +
         ", \"agents\": {}}}\n";
}

TEST(FindLiveRun, ReadsTheLiveRunsDomainAndDiscovery) {
  test_support::TempDir runs;
  const StandInCoordinator coordinator(runs);
  ASSERT_GE(coordinator.start(), 0);
  std::filesystem::create_directory(runs.path() + "/old");
  runs.Write("old/run.json", RunJson(coordinator.pid(), coordinator.start() + 1, 61, "star"));
  std::string why;
  EXPECT_FALSE(FindLiveRun(runs.path(), &why));  // a recycled PID is not the run's
  EXPECT_EQ(why, "no swarm running in " + runs.path() + " (no run there has a live coordinator)");
  std::filesystem::create_directory(runs.path() + "/live");
  runs.Write("live/run.json", RunJson(coordinator.pid(), coordinator.start(), 62, ""));
  const std::optional<RunRecord> run = FindLiveRun(runs.path(), &why);
  ASSERT_TRUE(run);
  EXPECT_EQ(run->domain, 62u);
  EXPECT_EQ(run->discovery, "mesh");  // no key: a run from before star discovery
  EXPECT_EQ(run->dir, std::filesystem::canonical(runs.path() + "/live").string());

  // LocateRun: --domain and $SWARM_DOMAIN come first; then the record, its discovery mode
  // unless --discovery is given.
  const char* saved = std::getenv("SWARM_DOMAIN");
  const std::string saved_text = saved ? saved : "";
  unsetenv("SWARM_DOMAIN");
  const auto located = LocateRun(std::nullopt, std::nullopt, runs.path(), &why);
  ASSERT_TRUE(located);
  EXPECT_EQ(located->domain, 62u);
  EXPECT_EQ(located->discovery, "mesh");
  EXPECT_EQ(LocateRun(std::nullopt, std::string("star"), runs.path(), &why)->discovery, "star");
  EXPECT_EQ(LocateRun(7u, std::nullopt, runs.path(), &why)->domain, 7u);
  setenv("SWARM_DOMAIN", "9", 1);
  EXPECT_EQ(LocateRun(std::nullopt, std::nullopt, runs.path(), &why)->domain, std::nullopt);
  if (saved) {
    setenv("SWARM_DOMAIN", saved_text.c_str(), 1);
  } else {
    unsetenv("SWARM_DOMAIN");
  }
}

TEST(FindLiveRun, NoRunSaysWhereItLooked) {
  std::string why;
  EXPECT_FALSE(FindLiveRun("/nonexistent/runs", &why));
  EXPECT_EQ(why, "no swarm running in /nonexistent/runs (no such folder)");
  test_support::TempDir runs;
  runs.Write("current", "not a run dir");
  EXPECT_FALSE(FindLiveRun(runs.path(), &why));
  EXPECT_EQ(RunsDir("/fallback").empty(), false);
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

// Runs the swarm-sim executable as a user would: exit codes, stderr, and the files it
// writes (or does not write) to --out.

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "tests/support/test_support.h"

namespace {

namespace fs = std::filesystem;

constexpr auto kRunTimeout = std::chrono::seconds(60);

using swarm::test_support::ReadAll;
using swarm::test_support::TempDir;
using swarm::test_support::With;

std::string FirstLine(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  return line;
}

using RunResult = swarm::test_support::ChildResult;

// Runs swarm-sim with `args`, stdout and stderr captured in `log_dir`, killed after
// kRunTimeout.
RunResult RunSim(const std::vector<std::string>& args, const std::string& log_dir) {
  std::vector<std::string> argv = {SWARM_SIM_EXE};
  argv.insert(argv.end(), args.begin(), args.end());
  return swarm::test_support::RunChild(argv, log_dir, kRunTimeout);
}

std::string Table1() { return swarm::test_support::ConfigText("table1_hexagon.yaml"); }

bool IsEmptyDir(const std::string& dir) { return fs::is_directory(dir) && fs::is_empty(dir); }

// ---------------------------------------------------------------- invalid scenarios

TEST(SimCli, InvalidValueExitsTwoAndWritesNothing) {
  TempDir tmp;
  ASSERT_FALSE(tmp.path().empty());
  const std::string scenario = tmp.Write("bad.yaml", With(Table1(), "dt: 0.001", "dt: -1"));
  const std::string out = tmp.path() + "/run";

  const RunResult r = RunSim({scenario, "--out", out, "--no-plots"}, tmp.path());
  ASSERT_TRUE(r.started);
  ASSERT_FALSE(r.timed_out);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find(scenario + ":5:5: dt = -1: must be > 0"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("swarm-sim: invalid scenario, nothing written"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out)) << "the --out folder was created";
}

TEST(SimCli, AllErrorsAreReportedAndAnExistingOutFolderStaysEmpty) {
  TempDir tmp;
  ASSERT_FALSE(tmp.path().empty());
  std::string text = With(Table1(), "{x: 12, y: -56, theta: -0.7, v: 10}",
                          "{x: 12, y: -56, theta: -0.7, v: .nan}");
  text = With(text, "formation: hexagon", "formation: hexagn");
  const std::string scenario = tmp.Write("bad.yaml", text);
  const std::string out = tmp.path() + "/run";
  fs::create_directory(out);

  const RunResult r = RunSim({scenario, "--out", out}, tmp.path());
  ASSERT_TRUE(r.started);
  ASSERT_FALSE(r.timed_out);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find(scenario + ":25:37: agents[3].v = .nan: must be finite"), std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find(scenario + ":28:12: formation = hexagn: unknown formation"),
            std::string::npos)
      << r.err;
  EXPECT_TRUE(IsEmptyDir(out)) << "files were written to --out";
  EXPECT_TRUE(r.out.empty()) << r.out;
}

TEST(SimCli, MissingScenarioFileExitsTwo) {
  TempDir tmp;
  ASSERT_FALSE(tmp.path().empty());
  const std::string scenario = tmp.path() + "/does_not_exist.yaml";
  const std::string out = tmp.path() + "/run";

  const RunResult r = RunSim({scenario, "--out", out, "--no-plots"}, tmp.path());
  ASSERT_TRUE(r.started);
  ASSERT_FALSE(r.timed_out);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find(scenario + ": cannot open file"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
}

// ---------------------------------------------------------------- a valid run

TEST(SimCli, ShortTable1RunWritesTheOutputs) {
  TempDir tmp;
  ASSERT_FALSE(tmp.path().empty());
  const std::string scenario =
      tmp.Write("short.yaml", With(Table1(), "duration: 60", "duration: 2"));
  const std::string out = tmp.path() + "/run";

  const RunResult r = RunSim({scenario, "--out", out, "--no-plots"}, tmp.path());
  ASSERT_TRUE(r.started);
  ASSERT_FALSE(r.timed_out);
  ASSERT_EQ(r.exit_code, 0) << r.err;

  const std::string agents = out + "/agents.csv";
  const std::string leaders = out + "/leaders.csv";
  const std::string summary = out + "/summary.json";
  ASSERT_TRUE(fs::exists(agents));
  ASSERT_TRUE(fs::exists(leaders));
  ASSERT_TRUE(fs::exists(summary));
  EXPECT_EQ(FirstLine(agents), "t,agent,x,y,theta,v,omega,u,e_l,e_theta,pos_err,mode");
  EXPECT_EQ(FirstLine(leaders), "t,vl1_x,vl1_y,vl2_x,vl2_y,frame_angle,path_heading,speed");
  const std::string json = ReadAll(summary);
  EXPECT_NE(json.find("\"scenario\""), std::string::npos) << json;
  EXPECT_NE(json.find("table1_hexagon"), std::string::npos) << json;

  // Every agents.csv row has the header's 12 fields, and all six agents are recorded.
  std::ifstream in(agents);
  std::string line;
  std::getline(in, line);
  std::size_t rows = 0;
  while (std::getline(in, line)) {
    ++rows;
    std::size_t fields = 1;
    for (char c : line) fields += c == ',' ? 1 : 0;
    EXPECT_EQ(fields, 12u) << line;
    if (fields != 12u) break;
  }
  EXPECT_GE(rows, 6u);
  EXPECT_EQ(rows % 6, 0u);
  std::ifstream lin(leaders);
  std::size_t leader_rows = 0;
  std::getline(lin, line);
  while (std::getline(lin, line)) ++leader_rows;
  EXPECT_EQ(leader_rows * 6, rows) << "one leaders.csv row per recorded tick";

  // --no-plots: no PNGs.
  for (const auto& entry : fs::directory_iterator(out)) {
    EXPECT_NE(entry.path().extension(), ".png") << entry.path();
  }
}

// Issue #13: the summary says how each formation segment ended, its settle time counted
// from the segment's own start (the Table III/IV run: hexagon, line at 20 s, triangle at
// 50 s; each reshape is back within 1e-3 m about 20 s later).
TEST(SimCli, SummaryJudgesEachSegmentFromItsOwnStart) {
  TempDir tmp;
  ASSERT_FALSE(tmp.path().empty());
  const std::string out = tmp.path() + "/run";
  const RunResult r = RunSim(
      {swarm::test_support::ConfigPath("table3_transformation.yaml"), "--out", out, "--no-plots"},
      tmp.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json s = nlohmann::json::parse(ReadAll(out + "/summary.json"));
  const nlohmann::json& segments = s["segments"];
  ASSERT_EQ(segments.size(), 3U) << s.dump();
  const std::vector<std::string> names = {"hexagon", "line", "triangle"};
  const std::vector<double> starts = {0.0, 20.0, 50.0};
  const double tolerance = s["tolerance"].get<double>();
  for (std::size_t k = 0; k < 3; ++k) {
    SCOPED_TRACE(k);
    EXPECT_EQ(segments[k]["formation"], names[k]);
    EXPECT_DOUBLE_EQ(segments[k]["start"].get<double>(), starts[k]);
    EXPECT_GT(segments[k]["end"].get<double>(), starts[k]);
  }
  // The hexagon has 20 s from Table III's scattered start: not enough for 1e-3 m.
  EXPECT_FALSE(segments[0]["settled"].get<bool>());
  EXPECT_TRUE(segments[0]["settle_time"].is_null());
  EXPECT_GT(segments[0]["worst_end_pos_err"].get<double>(), tolerance);
  for (std::size_t k = 1; k < 3; ++k) {
    SCOPED_TRACE(k);
    EXPECT_TRUE(segments[k]["settled"].get<bool>());
    const double settle = segments[k]["settle_time"].get<double>();
    EXPECT_GT(settle, 15.0);  // relative to the reshape, not the run's time (35-70 s)
    EXPECT_LT(settle, 25.0);
    EXPECT_LT(segments[k]["worst_end_pos_err"].get<double>(), tolerance);
    double latest = 0.0;
    for (const nlohmann::json& agent : s["agents"]) {
      const nlohmann::json& own = agent["segments"][k];
      EXPECT_DOUBLE_EQ(own["settle_time"].get<double>(),
                       own["settled_at"].get<double>() - starts[k]);
      EXPECT_LE(own["end_pos_err"].get<double>(), segments[k]["worst_end_pos_err"].get<double>());
      latest = std::max(latest, own["settle_time"].get<double>());
    }
    EXPECT_DOUBLE_EQ(latest, settle);
  }
}

}  // namespace

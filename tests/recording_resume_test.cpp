// A recording continued by a restarted coordinator (sim/record/recording_resume.h and
// RunRecorder's resume), without DDS: rows read back equal what was written, a recording
// cut by a kill and continued equals one that never saw the gap (files row for row, the
// summary but for the gap's coverage ticks), a cut last line is removed, bad rows are
// refused with FILE:LINE, and a recording killed before its first flush is continued with
// its headers.

#include "sim/record/recording_resume.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <vector>

#include "sim/record/realtime_recorder.h"
#include "tests/support/scenarios.h"
#include "tests/support/test_support.h"

namespace swarm {
namespace {

using test_support::ReadAll;
using test_support::TempDir;

constexpr double kPeriod = 0.05;
constexpr double kWindow = 0.75;

LeaderSnapshot Leaders(double x) {
  LeaderSnapshot s;
  s.leaders.vl1.p = {x, 0.0};
  s.leaders.vl2.p = {x + 10.0, 0.0};
  return s;
}

/// The error ReadRecording throws for `dir`, or "".
std::string ErrorOf(const std::string& dir, const Scenario& scenario) {
  try {
    ReadRecording(dir, scenario, [](const RecordedAgentRow&) {});
  } catch (const RecordingReadError& e) {
    return e.what();
  }
  return "";
}

TEST(RecordingResume, RowsReadBackAsTheyWereWritten) {
  const Scenario scenario = test_support::LoadConfigScenario("surveillance_fig16.yaml");
  TempDir dir;
  std::vector<AgentSample> written;
  {
    RunRecorder out(dir.path(), scenario, kPeriod, 0.4);
    out.BeginFormation(0.0, scenario.formation);
    out.RecordLeaders(0, 0.0, Leaders(0.0));
    for (int id = 1; id <= 6; ++id) {
      AgentSample a;
      a.id = id;
      a.state = {id / 3.0, -id * M_PI, 0.1 * id, 7.0 + 1.0 / id};
      a.control.input = {std::sqrt(2.0) / id, -1e-300};
      a.control.errors = {1.0 / 7.0, -2.0 / 9.0};
      a.control.pos_err = id == 2 ? std::nan("") : 1e-3 / id;
      a.control.mode = id % 2 ? ControlMode::kLowSpeedFallback : ControlMode::kNoLeaders;
      a.control.saturated = id == 3;
      a.detected = id % 3 == 0;
      out.RecordAgent(0, 0.05 * id, a, 0);
      written.push_back(a);
    }
    out.Flush();
  }
  std::vector<RecordedAgentRow> rows;
  const RecordedRun run =
      ReadRecording(dir.path(), scenario, [&](const RecordedAgentRow& r) { rows.push_back(r); });
  ASSERT_EQ(rows.size(), 6U);
  EXPECT_EQ(run.agent_rows, 6);
  EXPECT_EQ(run.leader_rows, 1);
  EXPECT_EQ(run.last_leader_t, 0.0);
  EXPECT_FALSE(run.agents_file.cut);
  for (std::size_t i = 0; i < 6; ++i) {
    const AgentSample& a = written[i];
    const AgentSample& b = rows[i].sample;
    EXPECT_EQ(rows[i].t, 0.05 * static_cast<double>(i + 1));
    EXPECT_EQ(b.id, a.id);
    EXPECT_EQ(b.state.x, a.state.x);
    EXPECT_EQ(b.state.y, a.state.y);
    EXPECT_EQ(b.state.theta, a.state.theta);
    EXPECT_EQ(b.state.v, a.state.v);
    EXPECT_EQ(b.control.input.omega, a.control.input.omega);
    EXPECT_EQ(b.control.input.u, a.control.input.u);
    EXPECT_EQ(b.control.errors.e_l, a.control.errors.e_l);
    EXPECT_EQ(b.control.errors.e_theta, a.control.errors.e_theta);
    if (std::isnan(a.control.pos_err)) {
      EXPECT_TRUE(std::isnan(b.control.pos_err));
    } else {
      EXPECT_EQ(b.control.pos_err, a.control.pos_err);
    }
    EXPECT_EQ(b.control.mode, a.control.mode);
    EXPECT_EQ(b.control.saturated, a.control.saturated);
    EXPECT_EQ(b.detected, a.detected);
  }
}

TEST(RecordingResume, ThreeDimensionalRowsReadBackToo) {
  const Scenario scenario = test_support::LoadConfigScenario("climbing_two_ring.yaml");
  TempDir dir;
  AgentSample a;
  a.id = 2;
  a.model = AgentModel::k3D;
  a.state_3d = {1.0 / 3.0, 2.0, -5.5, 0.7, -0.2, 3.25};
  a.control_3d.input = {0.1, -0.2, 1.0 / 9.0};
  a.control_3d.E = {1e-5, -2e-5, 3.0 / 7.0};
  a.control_3d.pos_err = 0.4285714;
  a.control_3d.mode = ControlMode3D::kClimbSingular;
  a.control_3d.saturated = true;
  {
    RunRecorder out(dir.path(), scenario);
    out.RecordAgent(0, 1.5, a);
    out.Flush();
  }
  std::vector<RecordedAgentRow> rows;
  const RecordedRun run =
      ReadRecording(dir.path(), scenario, [&](const RecordedAgentRow& r) { rows.push_back(r); });
  ASSERT_EQ(rows.size(), 1U);
  const AgentSample& b = rows[0].sample;
  EXPECT_EQ(b.model, AgentModel::k3D);
  EXPECT_EQ(b.state_3d.x, a.state_3d.x);
  EXPECT_EQ(b.state_3d.z, a.state_3d.z);
  EXPECT_EQ(b.state_3d.phi, a.state_3d.phi);
  EXPECT_EQ(b.control_3d.input.u, a.control_3d.input.u);
  EXPECT_EQ(b.control_3d.E, a.control_3d.E);
  EXPECT_EQ(b.control_3d.mode, a.control_3d.mode);
  EXPECT_TRUE(b.control_3d.saturated);
  EXPECT_FALSE(run.last_leader_t);
}

TEST(RecordingResume, BadRowsAreRefusedWithFileLineAndRule) {
  const Scenario scenario = test_support::LoadConfigScenario("table1_hexagon.yaml");
  TempDir dir;
  const std::string agents = AgentsCsvHeader(scenario);
  const std::string leaders = LeadersCsvHeader(scenario);
  const std::string row = "0.5,1,0,0,0,1,0,0,0,0,0.25,fl\n";
  dir.Write("leaders.csv", leaders + "0,0,0,10,0,0,0,1\n");
  dir.Write("agents.csv", agents + row);
  EXPECT_EQ(ErrorOf(dir.path(), scenario), "");
  dir.Write("agents.csv", agents + row + "0.5,7,0,0,0,1,0,0,0,0,0.25,fl\n");
  EXPECT_EQ(ErrorOf(dir.path(), scenario),
            dir.path() + "/agents.csv:3: agent = 7: must be an agent id 1..6");
  dir.Write("agents.csv", agents + "0.5,1,0,0,0,1,0,0,0,0,x,fl\n");
  EXPECT_EQ(ErrorOf(dir.path(), scenario),
            dir.path() + "/agents.csv:2: pos_err = x: must be a number");
  dir.Write("agents.csv", agents + "0.5,1,0,0,0,1,0,0,0,0,0.25,flying\n");
  EXPECT_EQ(ErrorOf(dir.path(), scenario),
            dir.path() + "/agents.csv:2: mode = flying: not a mode of the 2D law");
  dir.Write("agents.csv", agents + "0.5,1,0\n");
  EXPECT_EQ(
      ErrorOf(dir.path(), scenario).rfind(dir.path() + "/agents.csv:2: 3 columns: must have 12", 0),
      0U);
  dir.Write("agents.csv", "t,agent,x,y,z,theta,phi,v,omega,tau,u,ex,ey,ez,pos_err,mode\n");
  EXPECT_EQ(ErrorOf(dir.path(), scenario).rfind(dir.path() + "/agents.csv:1: header = ", 0), 0U);
  dir.Write("agents.csv", agents + row);
  dir.Write("leaders.csv", leaders + "1,0,0,10,0,0,0,1\n0.5,0,0,10,0,0,0,1\n");
  EXPECT_EQ(ErrorOf(dir.path(), scenario),
            dir.path() +
                "/leaders.csv:3: t = 0.5: before the row above (leaders.csv is in "
                "time order)");
  dir.Write("leaders.csv", leaders);
  dir.Write("events.csv", std::string(kEventsCsvHeader) + "1.5,agent_lost,9,-1,silent\n");
  EXPECT_EQ(ErrorOf(dir.path(), scenario),
            dir.path() + "/events.csv:2: agent = 9: must be 0..N (6)");
  std::filesystem::remove(dir.path() + "/leaders.csv");
  EXPECT_EQ(ErrorOf(dir.path(), scenario).rfind(dir.path() + "/leaders.csv: cannot read", 0), 0U);
}

TEST(RecordingResume, ACutLastLineIsRemovedAndAnUnflushedFileGetsItsHeader) {
  const Scenario scenario = test_support::LoadConfigScenario("table1_hexagon.yaml");
  TempDir dir;
  const std::string agents = AgentsCsvHeader(scenario) + "0.5,1,0,0,0,1,0,0,0,0,0.25,fl\n";
  // agents.csv cut by the kill in its second row; leaders.csv never flushed (empty);
  // events.csv cut in its header.
  dir.Write("agents.csv", agents + "0.55,2,0,0,0,1,0,0");
  dir.Write("leaders.csv", "");
  dir.Write("events.csv", "t,event,ag");
  RecordingResume resume;
  resume.segments.push_back({0, 0.0, scenario.formation, {}});
  resume.mcap_file = "run-2.mcap";
  {
    RunRecorder out(dir.path(), scenario, kPeriod, std::nullopt, &resume);
    ASSERT_TRUE(out.resumed());
    EXPECT_EQ(out.resumed()->agent_rows, 1);
    EXPECT_EQ(out.resumed()->leader_rows, 0);
    EXPECT_EQ(out.resumed()->newest_t, 0.5);
    EXPECT_EQ(out.resumed()->cut_files,  // an empty file has no line to cut
              (std::vector<std::string>{"agents.csv", "events.csv"}));
    out.RecordLeaders(0, 3.0, Leaders(3.0));
    AgentSample a;
    a.id = 3;
    out.RecordAgent(0, 3.0, a);
    out.NoteEvent({3.0, "recording_resumed", 0, -1, "gap"});
    out.Finish(1.0);
  }
  EXPECT_EQ(ReadAll(dir.path() + "/agents.csv"), agents + "3,3,0,0,0,0,0,0,0,0,0,fl\n");
  EXPECT_EQ(ReadAll(dir.path() + "/leaders.csv"),
            LeadersCsvHeader(scenario) + "3,3,0,13,0,0,0,0\n");
  EXPECT_EQ(ReadAll(dir.path() + "/events.csv"),
            std::string(kEventsCsvHeader) + "3,recording_resumed,0,-1,gap\n");
  EXPECT_TRUE(std::filesystem::exists(dir.path() + "/run-2.mcap"));
  EXPECT_FALSE(std::filesystem::exists(dir.path() + "/run.mcap"));
}

// ---- a recording cut by a kill and continued ----

struct Arrival {
  double at;  ///< when the recorder receives it
  bool leader;
  double t;
  std::uint32_t epoch;
  AgentSample agent;
};

// 12 s of Fig. 16's six UAVs at 20 Hz, delivered up to 0.6 s late, each agent missing a
// period now and then; epoch 1 from t = 4 s, epoch 2 from t = 9 s.
std::vector<Arrival> Arrivals(unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Arrival> out;
  for (int k = 0; k <= 240; ++k) {
    const double t = k * kPeriod;
    const std::uint32_t epoch = t < 4.0 ? 0 : t < 9.0 ? 1 : 2;
    out.push_back({t + 0.001, true, t, epoch, {}});
    for (int id = 1; id <= 6; ++id) {
      if (u(rng) < 0.1) continue;
      const double ti = t + 0.04 * u(rng);
      AgentSample a;
      a.id = id;
      a.state.x = ti;
      a.state.v = 7.0 + 6.0 * u(rng);
      a.control.pos_err = std::exp(-ti) * u(rng);
      a.detected = u(rng) < 0.4;
      a.epoch = epoch;
      out.push_back({ti + 0.6 * u(rng), false, ti, epoch, a});
    }
  }
  std::stable_sort(out.begin(), out.end(),
                   [](const Arrival& a, const Arrival& b) { return a.at < b.at; });
  return out;
}

struct Feed {
  const Scenario& scenario;
  RunRecorder& out;
  RealtimeRecorder& r;
  double next_poll;
  Formation Of(std::uint32_t epoch) const {
    return epoch == 0 ? scenario.formation
                      : Formation{"epoch" + std::to_string(epoch), scenario.formation.slots};
  }
  /// Feeds `a`, polling every 100 ms of arrival time as the coordinator's loop does.
  void Take(const Arrival& a) {
    while (a.at >= next_poll) Poll();
    if (a.leader) {
      r.AddLeader(a.t, a.epoch, Leaders(a.t), Of(a.epoch));
    } else {
      r.AddAgent(a.t, a.agent);
    }
  }
  void Poll() {
    r.AdvanceTo(next_poll);
    r.WriteFinal();
    out.Flush();
    next_poll += 0.1;
  }
};

TEST(RecordingResume, AContinuedRecordingEqualsOneThatNeverSawTheGap) {
  const Scenario scenario = test_support::LoadConfigScenario("surveillance_fig16.yaml");
  const double hold = 0.25 + 2.5 * kPeriod;
  constexpr double kKillAt = 6.0;     // arrival time: the coordinator is SIGKILLed
  constexpr double kRestartAt = 8.0;  // and its successor receives from here on
  for (const unsigned seed : {1U, 2U}) {
    const std::vector<Arrival> arrivals = Arrivals(seed);
    TempDir live, killed, reference;
    // The first coordinator, to the kill: what is on disk then is what it left.
    std::vector<RecordingResume::Segment> segments;
    {
      RunRecorder out(live.path(), scenario, kPeriod, hold);
      RealtimeRecorder r(out, kPeriod, kWindow, 6, 10.0);
      Feed feed{scenario, out, r, 0.1};
      r.OnFormation([&](std::uint32_t epoch, double t) {
        segments.push_back({epoch, t, feed.Of(epoch), {}});
      });
      for (const Arrival& a : arrivals) {
        if (a.at >= kKillAt) break;
        feed.Take(a);
      }
      feed.Poll();  // its last flush
      for (const char* f : {"agents.csv", "leaders.csv", "run.mcap"}) {
        std::filesystem::copy_file(live.path() + "/" + f, killed.path() + "/" + f);
      }
    }
    // Its successor continues the files.
    RecordingResume resume{segments, "run-2.mcap"};
    double gap_start = 0.0;
    std::optional<double> gap_end;
    {
      RunRecorder out(killed.path(), scenario, kPeriod, hold, &resume);
      ASSERT_TRUE(out.resumed()->newest_t);
      gap_start = *out.resumed()->newest_t;
      EXPECT_GT(gap_start, kKillAt - 1.5);
      EXPECT_LT(gap_start, kKillAt - kWindow);
      RealtimeRecorder r(out, kPeriod, kWindow, 6, 10.0);
      r.ResumeAfter(segments.back().epoch, gap_start);
      Feed feed{scenario, out, r, kRestartAt};
      for (const Arrival& a : arrivals) {
        if (a.at >= kRestartAt) feed.Take(a);
      }
      r.WriteAll();
      gap_end = r.first_written();
      out.Finish(10.0, r.stats());
      EXPECT_EQ(r.stats().late_agent_samples, 0);
    }
    ASSERT_TRUE(gap_end);
    EXPECT_GT(*gap_end, kKillAt);
    // One recorder fed what the two wrote: before the gap, and after the restart.
    {
      RunRecorder out(reference.path(), scenario, kPeriod, hold);
      RealtimeRecorder r(out, kPeriod, kWindow, 6, 10.0);
      Feed feed{scenario, out, r, 0.1};
      for (const Arrival& a : arrivals) {
        if ((a.at < kKillAt && a.t <= gap_start) || a.at >= kRestartAt) feed.Take(a);
      }
      r.WriteAll();
      out.Finish(10.0, r.stats());
    }
    for (const char* file : {"agents.csv", "leaders.csv"}) {
      EXPECT_EQ(ReadAll(killed.path() + "/" + file), ReadAll(reference.path() + "/" + file))
          << file << ", seed " << seed;
    }
    nlohmann::json a = nlohmann::json::parse(ReadAll(killed.path() + "/summary.json"));
    nlohmann::json b = nlohmann::json::parse(ReadAll(reference.path() + "/summary.json"));
    // The one difference: the reference counts the gap's ticks as ticks nobody saw the
    // target in; the continued recording leaves them out (nobody recorded them).
    const double coverage_a = a["surveillance"]["coverage"].get<double>();
    const double coverage_b = b["surveillance"]["coverage"].get<double>();
    EXPECT_GT(coverage_a, coverage_b) << "seed " << seed;
    for (nlohmann::json* s : {&a, &b}) {
      s->erase("recording");
      s->erase("surveillance");
    }
    EXPECT_EQ(a, b) << "seed " << seed;
    EXPECT_EQ(a["formation_changes"].size(), 3U);  // epochs 0 and 1 before, 2 after
    // The first coordinator's run.mcap is left as it was; the second writes its own.
    const std::string lost_mcap = ReadAll(killed.path() + "/run.mcap");
    EXPECT_GT(lost_mcap.size(), 0U);
    EXPECT_EQ(ReadAll(live.path() + "/run.mcap").substr(0, lost_mcap.size()), lost_mcap);
    EXPECT_TRUE(std::filesystem::exists(killed.path() + "/run-2.mcap"));
  }
}

}  // namespace
}  // namespace swarm

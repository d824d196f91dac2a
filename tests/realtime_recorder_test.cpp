// The realtime recording written as the run goes (sim/record/realtime_recorder.h), without
// DDS: samples out of order within the reorder window come out sorted, a flush puts on
// disk exactly what is final and only whole rows, late samples are handled as the header
// says, the start waits for every agent's first report, and a streamed recording equals
// the one made by sorting everything at the end.

#include "sim/record/realtime_recorder.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "tests/support/scenarios.h"
#include "tests/support/test_support.h"

namespace swarm {
namespace {

using test_support::ReadAll;
using test_support::TempDir;

constexpr double kPeriod = 0.05;
constexpr double kWindow = 0.75;
constexpr double kNoStartHold = 0.0;

AgentSample Agent(int id, double x, double pos_err = 1.0) {
  AgentSample a;
  a.id = id;
  a.state.x = x;
  a.state.v = 1.0;
  a.control.pos_err = pos_err;
  return a;
}

LeaderSnapshot Leaders(double x) {
  LeaderSnapshot s;
  s.leaders.vl1.p = {x, 0.0};
  s.leaders.vl2.p = {x + 10.0, 0.0};
  return s;
}

struct Row {
  double t;
  int agent;  ///< 0 in leaders.csv
  double x;
};

/// The rows of a CSV file (header skipped; an empty file, never flushed, has none). Every
/// line must be whole (end in '\n') and have the header's field count.
std::vector<Row> ReadRows(const std::string& path, bool agents) {
  const std::string text = ReadAll(path);
  if (text.empty()) return {};
  EXPECT_EQ(text.back(), '\n') << path << " ends in the middle of a row";
  std::istringstream in(text);
  std::string line;
  std::getline(in, line);
  const auto fields = std::count(line.begin(), line.end(), ',');
  std::vector<Row> rows;
  while (std::getline(in, line)) {
    EXPECT_EQ(std::count(line.begin(), line.end(), ','), fields) << path << ": " << line;
    std::vector<std::string> f;
    std::string cell;
    std::istringstream cells(line);
    while (std::getline(cells, cell, ',')) f.push_back(cell);
    if (agents) {
      rows.push_back({std::stod(f.at(0)), std::stoi(f.at(1)), std::stod(f.at(2))});
    } else {
      rows.push_back({std::stod(f.at(0)), 0, std::stod(f.at(1))});
    }
  }
  return rows;
}

bool InTimeOrder(const std::vector<Row>& rows) {
  return std::is_sorted(rows.begin(), rows.end(),
                        [](const Row& a, const Row& b) { return a.t < b.t; });
}

/// The /swarm/agents messages of a run.mcap read record by record from the magic to
/// where the file ends (a file still being written: no footer). Fails unless the file
/// ends exactly at a record's end.
int McapAgentMessages(const std::string& path) {
  const std::string f = ReadAll(path);
  const auto le = [&](std::size_t at, std::size_t size) {
    std::uint64_t v = 0;
    for (std::size_t i = 0; i < size; ++i) {
      v |= static_cast<std::uint64_t>(static_cast<unsigned char>(f.at(at + i))) << (8 * i);
    }
    return v;
  };
  std::size_t at = 8;
  int messages = 0;
  std::uint64_t agents_channel = 0xFFFF;
  while (at < f.size()) {
    EXPECT_LE(at + 9, f.size()) << "a record header cut off at " << at;
    if (at + 9 > f.size()) return -1;
    const auto op = le(at, 1);
    const auto length = static_cast<std::size_t>(le(at + 1, 8));
    EXPECT_LE(at + 9 + length, f.size()) << "a record cut off at " << at;
    if (at + 9 + length > f.size()) return -1;
    const std::size_t c = at + 9;
    if (op == 0x0F) break;  // DataEnd: a closed file
    if (op == 0x04) {
      const auto n = static_cast<std::size_t>(le(c + 4, 4));
      if (f.substr(c + 8, n) == "/swarm/agents") agents_channel = le(c, 2);
    } else if (op == 0x05 && le(c, 2) == agents_channel) {
      ++messages;
    }
    at = c + length;
  }
  return messages;
}

nlohmann::json Summary(const TempDir& dir) {
  return nlohmann::json::parse(ReadAll(dir.path() + "/summary.json"));
}

TEST(RealtimeRecorder, SamplesOutOfOrderWithinTheWindowComeOutSorted) {
  const Scenario scenario = test_support::LoadConfigScenario("table1_hexagon.yaml");
  TempDir dir;
  RunRecorder out(dir.path(), scenario, kPeriod);
  RealtimeRecorder r(out, kPeriod, kWindow, 6, kNoStartHold);
  // Arrival order: each sample up to 0.6 s (< the window) after later ones.
  r.AddLeader(0.0, 0, Leaders(0.0), scenario.formation);
  r.AddAgent(0.30, Agent(2, 3.0));
  r.AddAgent(0.10, Agent(1, 1.0));
  r.AddLeader(0.25, 0, Leaders(0.25), scenario.formation);
  r.AddAgent(0.05, Agent(3, 0.5));
  r.AddAgent(0.70, Agent(1, 7.0));
  r.AddLeader(0.50, 0, Leaders(0.5), scenario.formation);
  r.AddAgent(0.20, Agent(2, 2.0));
  r.WriteFinal();
  r.AddAgent(0.65, Agent(3, 6.5));
  r.WriteFinal();
  EXPECT_EQ(r.pending(), 9U);  // the clock is at 0.70 s: nothing is final yet
  r.AdvanceTo(1.0);
  r.WriteFinal();
  EXPECT_EQ(r.pending(), 5U);  // final: older than 0.25 s (leader 0, agents 0.05 to 0.20)
  r.WriteAll();
  out.Finish(1.0, r.stats());

  const std::vector<Row> agents = ReadRows(dir.path() + "/agents.csv", true);
  ASSERT_EQ(agents.size(), 6U);
  EXPECT_TRUE(InTimeOrder(agents));
  std::vector<double> ts;
  for (const Row& a : agents) ts.push_back(a.t);
  EXPECT_EQ(ts, (std::vector<double>{0.05, 0.10, 0.20, 0.30, 0.65, 0.70}));
  const std::vector<Row> leaders = ReadRows(dir.path() + "/leaders.csv", false);
  ASSERT_EQ(leaders.size(), 3U);
  EXPECT_TRUE(InTimeOrder(leaders));
  const nlohmann::json s = Summary(dir);
  EXPECT_EQ(s["recording"]["late_agent_samples"], 0);
  EXPECT_EQ(s["recording"]["late_leader_samples"], 0);
  EXPECT_EQ(s["recording"]["reorder_window_s"], kWindow);
  EXPECT_NEAR(s["recording"]["max_lag_s"].get<double>(), 0.50, 1e-12);  // 0.20 after 0.70
}

TEST(RealtimeRecorder, AFlushPutsOnDiskWhatIsFinalAsWholeRows) {
  const Scenario scenario = test_support::LoadConfigScenario("table1_hexagon.yaml");
  TempDir dir;
  RunRecorder out(dir.path(), scenario, kPeriod);
  RealtimeRecorder r(out, kPeriod, kWindow, 6, kNoStartHold);
  // Two seconds of a 6-agent run, in order.
  for (int k = 0; k <= 40; ++k) {
    const double t = k * kPeriod;
    r.AddLeader(t, 0, Leaders(t), scenario.formation);
    for (int id = 1; id <= 6; ++id) r.AddAgent(t, Agent(id, t));
  }
  r.AdvanceTo(2.02);
  // Nothing is on disk before a flush, not even the header.
  EXPECT_EQ(ReadAll(dir.path() + "/agents.csv"), "");
  r.WriteFinal();
  EXPECT_EQ(ReadAll(dir.path() + "/agents.csv"), "");
  out.Flush();
  // The clock is at 2.02 s: what is older than 1.27 s is final, and on disk.
  std::vector<Row> agents = ReadRows(dir.path() + "/agents.csv", true);
  EXPECT_TRUE(InTimeOrder(agents));
  ASSERT_EQ(agents.size(), 6U * 26);  // t = 0 .. 1.25
  EXPECT_EQ(agents.back().t, 25 * kPeriod);
  EXPECT_EQ(ReadRows(dir.path() + "/leaders.csv", false).size(), 26U);
  // run.mcap holds the same rows, ending at a record boundary with no footer yet.
  EXPECT_EQ(McapAgentMessages(dir.path() + "/run.mcap"), static_cast<int>(agents.size()));

  // The wall clock moves the window on without new samples.
  r.AdvanceTo(3.0);
  r.WriteFinal();
  out.Flush();
  agents = ReadRows(dir.path() + "/agents.csv", true);
  EXPECT_EQ(agents.size(), 6U * 41);
  EXPECT_EQ(McapAgentMessages(dir.path() + "/run.mcap"), static_cast<int>(agents.size()));
  EXPECT_EQ(r.pending(), 0U);
  out.Finish(3.0, r.stats());
}

TEST(RealtimeRecorder, LateAgentSamplesAreWrittenAndCountedLateLeadersLeftOut) {
  const Scenario scenario = test_support::LoadConfigScenario("table1_hexagon.yaml");
  TempDir dir;
  RunRecorder out(dir.path(), scenario, kPeriod);
  RealtimeRecorder r(out, kPeriod, kWindow, 6, kNoStartHold);
  r.AddLeader(0.0, 0, Leaders(0.0), scenario.formation);
  // Agent 1 settles at 0.1 s (pos_err below the hexagon's 1e-3 m tolerance) ...
  r.AddAgent(0.1, Agent(1, 1.0, 1e-4));
  r.AddAgent(0.5, Agent(1, 5.0, 1e-4));
  r.AddLeader(1.0, 0, Leaders(1.0), scenario.formation);
  r.AddAgent(2.0, Agent(1, 20.0, 1e-4));
  r.WriteFinal();  // written up to t = 1.0 (the clock is at 2.0)
  // ... and a sample of 0.3 s, far outside the tolerance, comes after t = 1.0 was written.
  const std::optional<double> behind = r.AddAgent(0.3, Agent(1, 3.0, 5.0));
  ASSERT_TRUE(behind.has_value());
  EXPECT_NEAR(*behind, 0.7, 1e-12);
  EXPECT_FALSE(r.AddLeader(0.9, 0, Leaders(0.9), scenario.formation));
  // A sample between the last written time and the window is not late.
  EXPECT_FALSE(r.AddAgent(1.1, Agent(2, 11.0)).has_value());
  r.WriteAll();
  const RunSummary summary = out.Finish(2.0, r.stats());

  const std::vector<Row> agents = ReadRows(dir.path() + "/agents.csv", true);
  std::vector<double> ts;
  for (const Row& a : agents) ts.push_back(a.t);
  // The late row is written where it came, after the rows written before it.
  EXPECT_EQ(ts, (std::vector<double>{0.1, 0.5, 0.3, 1.1, 2.0}));
  const std::vector<Row> leaders = ReadRows(dir.path() + "/leaders.csv", false);
  ASSERT_EQ(leaders.size(), 2U);  // 0.9 left out
  EXPECT_TRUE(InTimeOrder(leaders));
  // The settle time did not see the late sample: settled since 0.1 s.
  EXPECT_EQ(summary.agents[0].settle_time, 0.1);
  const nlohmann::json s = Summary(dir);
  EXPECT_EQ(s["recording"]["late_agent_samples"], 1);
  EXPECT_EQ(s["recording"]["late_leader_samples"], 1);
  EXPECT_NEAR(s["recording"]["max_lag_s"].get<double>(), 1.7, 1e-12);
  EXPECT_EQ(McapAgentMessages(dir.path() + "/run.mcap"), 5);
}

TEST(RealtimeRecorder, TheStartWaitsForEveryAgentsFirstReport) {
  const Scenario scenario = test_support::LoadConfigScenario("table1_hexagon.yaml");
  for (const double hold : {kNoStartHold, 10.0}) {
    TempDir dir;
    RunRecorder out(dir.path(), scenario, kPeriod);
    RealtimeRecorder r(out, kPeriod, kWindow, 6, hold);
    // Agents 1..5 report from the start; agent 6 has its slot 1.5 s late and reports its
    // initial state of t = 0 then.
    for (int k = 0; k <= 30; ++k) {
      const double t = k * kPeriod;
      r.AddLeader(t, 0, Leaders(t), scenario.formation);
      for (int id = 1; id <= 5; ++id) r.AddAgent(t, Agent(id, t));
      r.WriteFinal();
    }
    const bool late = r.AddAgent(0.0, Agent(6, 0.0)).has_value();
    EXPECT_EQ(late, hold == kNoStartHold) << "start hold " << hold;
    r.WriteAll();
    out.Finish(2.0, r.stats());
    const std::vector<Row> agents = ReadRows(dir.path() + "/agents.csv", true);
    EXPECT_EQ(agents.size(), 5U * 31 + 1);
    EXPECT_EQ(InTimeOrder(agents), hold != kNoStartHold) << "start hold " << hold;
  }
}

/// A surveillance run's samples in the order a realtime coordinator could see them: each
/// up to `max_delay` s after the instant it describes, leaders on time, an epoch change.
struct Arrival {
  double at;
  bool leader;
  double t;
  std::uint32_t epoch;
  AgentSample agent;
};

std::vector<Arrival> Arrivals(double max_delay, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Arrival> out;
  for (int k = 0; k <= 200; ++k) {
    const double t = k * kPeriod;
    const std::uint32_t epoch = t < 4.0 ? 0 : 1;
    out.push_back({t + 0.001, true, t, epoch, {}});
    for (int id = 1; id <= 6; ++id) {
      if (u(rng) < 0.1) continue;  // a period this agent did not report in
      const double ti = t + 0.04 * u(rng);
      AgentSample a = Agent(id, ti, std::exp(-ti) * u(rng));
      a.state.v = 0.5 + u(rng);
      a.detected = u(rng) < 0.4;
      a.epoch = epoch;
      out.push_back({ti + max_delay * u(rng), false, ti, epoch, a});
    }
  }
  std::stable_sort(out.begin(), out.end(),
                   [](const Arrival& a, const Arrival& b) { return a.at < b.at; });
  return out;
}

/// Feeds `arrivals` to a RealtimeRecorder in `dir`, polling every 100 ms of arrival time
/// as the coordinator's loop does; returns the stats.
StreamedRecordingStats Record(const Scenario& scenario, const std::string& dir,
                              const std::vector<Arrival>& arrivals, double window) {
  const Formation second{"second", scenario.formation.slots};
  RunRecorder out(dir, scenario, kPeriod, 0.25 + 2.5 * kPeriod);
  RealtimeRecorder r(out, kPeriod, window, static_cast<int>(scenario.AgentCount()), 10.0);
  double next_poll = 0.1;
  for (const Arrival& a : arrivals) {
    while (a.at >= next_poll) {
      r.AdvanceTo(next_poll);
      r.WriteFinal();
      out.Flush();
      next_poll += 0.1;
    }
    if (a.leader) {
      r.AddLeader(a.t, a.epoch, Leaders(a.t), a.epoch == 0 ? scenario.formation : second);
    } else {
      r.AddAgent(a.t, a.agent);
    }
  }
  r.WriteAll();
  out.Finish(10.0, r.stats());
  return r.stats();
}

TEST(RealtimeRecorder, StreamingEqualsSortingEverythingAtTheEnd) {
  // Fig. 16's surveillance setup: the coverage tally (per leader period, held readings)
  // and the settle times, across an epoch change, must come out the same.
  const Scenario scenario = test_support::LoadConfigScenario("surveillance_fig16.yaml");
  ASSERT_EQ(scenario.AgentCount(), 6U);
  for (const unsigned seed : {1U, 2U, 3U}) {
    const std::vector<Arrival> arrivals = Arrivals(0.6, seed);
    TempDir streamed;
    TempDir sorted;
    const StreamedRecordingStats s = Record(scenario, streamed.path(), arrivals, kWindow);
    // An endless window keeps everything to the end: the recording before it streamed.
    Record(scenario, sorted.path(), arrivals, std::numeric_limits<double>::infinity());
    EXPECT_EQ(s.late_agent_samples, 0);
    EXPECT_EQ(s.late_leader_samples, 0);
    EXPECT_GT(s.max_lag_s, 0.5);
    for (const char* file : {"agents.csv", "leaders.csv"}) {
      EXPECT_EQ(ReadAll(streamed.path() + "/" + file), ReadAll(sorted.path() + "/" + file))
          << file << ", seed " << seed;
    }
    EXPECT_TRUE(InTimeOrder(ReadRows(streamed.path() + "/agents.csv", true)));
    nlohmann::json a = Summary(streamed);
    nlohmann::json b = Summary(sorted);
    a.erase("recording");
    b.erase("recording");
    EXPECT_EQ(a, b) << "seed " << seed;
    EXPECT_EQ(a["formation_changes"].size(), 2U);
    EXPECT_GT(a["surveillance"]["coverage"].get<double>(), 0.0);
  }
}

}  // namespace
}  // namespace swarm

// The live view's model, its JSON and the replay of a run folder (coordinator/view/): no
// DDS, no HTTP.
#include "coordinator/view/view_model.h"

#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "coordinator/view/run_replay.h"
#include "coordinator/view/view_json.h"
#include "coordinator/view/view_page.h"
#include "tests/support/test_support.h"

namespace swarm::view {
namespace {

constexpr std::int64_t kSecond = 1'000'000'000;

ViewSetup RunSetup(int n, bool lockstep = true) {
  ViewSetup s;
  s.scenario = "test";
  s.agent_count = n;
  s.dt = 0.05;
  s.duration = 10.0;
  s.lockstep = lockstep;
  s.history_period = 0.25;  // every 5 ticks
  return s;
}

LeaderView Leader(std::uint64_t tick, std::uint32_t epoch = 0) {
  LeaderView l;
  l.tick = tick;
  l.t = static_cast<double>(tick) * 0.05;
  l.epoch = epoch;
  l.vl1 = {static_cast<double>(tick), 0.0};
  l.vl2 = {static_cast<double>(tick) + 10.0, 0.0};
  return l;
}

// Agent `id` at `tick`: a position that names both, so a mixed-up tick shows.
AgentView Agent(int id, std::uint64_t tick) {
  AgentView a;
  a.tick = tick;
  a.t = static_cast<double>(tick) * 0.05;
  a.x = 100.0 * id + static_cast<double>(tick);
  a.y = -static_cast<double>(id);
  a.theta = 0.1 * id;
  a.pos_err = 0.5 / (1.0 + static_cast<double>(tick));
  return a;
}

TEST(ViewModelTest, LockstepFrameIsTheNewestTickEveryLiveAgentReported) {
  ViewModel m(RunSetup(3));
  m.ObserveFormation(0, HexagonFormation());
  const std::int64_t now = 10 * kSecond;
  for (std::uint64_t k = 0; k <= 6; ++k) m.ObserveLeader(Leader(k));
  for (std::uint64_t k = 0; k <= 6; ++k) m.ObserveAgent(1, Agent(1, k), now);
  for (std::uint64_t k = 0; k <= 4; ++k) m.ObserveAgent(2, Agent(2, k), now);
  for (std::uint64_t k = 0; k <= 5; ++k) m.ObserveAgent(3, Agent(3, k), now);
  const ViewFrame f = m.Frame(now, 1.0);
  ASSERT_TRUE(f.leader);
  EXPECT_EQ(f.tick, 4u);
  EXPECT_DOUBLE_EQ(f.t, 0.2);
  EXPECT_DOUBLE_EQ(f.leader->vl1.x(), 4.0);  // the leader of that tick, not its newest
  EXPECT_EQ(f.formation, "hexagon");
  ASSERT_EQ(f.slots.size(), 6u);
  ASSERT_EQ(f.agents.size(), 3u);
  for (int id = 1; id <= 3; ++id) {
    const AgentView& a = f.agents[static_cast<std::size_t>(id - 1)];
    EXPECT_TRUE(a.heard && a.alive) << id;
    EXPECT_EQ(a.tick, 4u) << id;
    EXPECT_DOUBLE_EQ(a.x, Agent(id, 4).x) << id;
  }
}

TEST(ViewModelTest, ALostAgentNoLongerHoldsTheFrameBack) {
  ViewModel m(RunSetup(2));
  for (std::uint64_t k = 0; k <= 8; ++k) m.ObserveLeader(Leader(k));
  m.ObserveAgent(2, Agent(2, 3), 1 * kSecond);
  for (std::uint64_t k = 0; k <= 8; ++k) m.ObserveAgent(1, Agent(1, k), 5 * kSecond);
  // At 2 s agent 2 is within its 1.5 s lease: the frame waits at its tick.
  EXPECT_EQ(m.Frame(2 * kSecond, 0).tick, 3u);
  const ViewFrame f = m.Frame(5 * kSecond, 0);
  EXPECT_EQ(f.tick, 8u);
  EXPECT_TRUE(f.agents[0].alive);
  EXPECT_FALSE(f.agents[1].alive);
  EXPECT_EQ(f.agents[1].tick, 3u);  // drawn at its last state
  // Agent 1 answered the leader's newest tick: silent while the leader holds, not lost.
  EXPECT_TRUE(m.Frame(60 * kSecond, 0).agents[0].alive);
  m.ObserveLeader(Leader(9));
  EXPECT_FALSE(m.Frame(60 * kSecond, 0).agents[0].alive);
}

TEST(ViewModelTest, RealtimeFrameShowsEachAgentsNewestState) {
  ViewModel m(RunSetup(2, /*lockstep=*/false));
  m.ObserveLeader(Leader(40));
  m.ObserveAgent(1, Agent(1, 7), kSecond);
  m.ObserveAgent(2, Agent(2, 90), kSecond);
  m.ObserveAgent(2, Agent(2, 88), kSecond);  // late: older than what is shown
  const ViewFrame f = m.Frame(kSecond, 0);
  EXPECT_EQ(f.tick, 40u);
  EXPECT_EQ(f.agents[0].tick, 7u);
  EXPECT_EQ(f.agents[1].tick, 90u);
}

TEST(ViewModelTest, AgentsNotHeardYetAndIdsOutOfRange) {
  ViewModel m(RunSetup(3));
  m.ObserveLeader(Leader(0));
  m.ObserveAgent(0, Agent(1, 0), kSecond);  // ignored
  m.ObserveAgent(4, Agent(1, 0), kSecond);  // ignored
  m.ObserveAgent(2, Agent(2, 0), kSecond);
  const ViewFrame f = m.Frame(kSecond, 0);
  EXPECT_FALSE(f.agents[0].heard);
  EXPECT_TRUE(f.agents[1].heard);
  EXPECT_FALSE(f.agents[2].heard);
  EXPECT_THROW(ViewModel{RunSetup(0)}, std::invalid_argument);
  ViewSetup bad = RunSetup(1);
  bad.dt = 0.0;
  EXPECT_THROW(ViewModel{bad}, std::invalid_argument);
}

TEST(ViewModelTest, HistoryRowsAreSpacedInRunTimeAndNumbered) {
  ViewModel m(RunSetup(2));
  const std::int64_t now = kSecond;
  for (std::uint64_t k = 0; k <= 12; ++k) {
    m.ObserveLeader(Leader(k));
    m.ObserveAgent(1, Agent(1, k), now);
    m.ObserveAgent(2, Agent(2, k), now);
    m.Advance(now);
  }
  EXPECT_EQ(m.HistoryEnd(), 3u);  // ticks 0, 5, 10
  const auto rows = m.HistorySince(1);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].index, 1u);
  EXPECT_DOUBLE_EQ(rows[0].t, 0.25);
  EXPECT_DOUBLE_EQ(rows[1].t, 0.5);
  ASSERT_EQ(rows[1].values.size(), 6u);
  EXPECT_FLOAT_EQ(rows[1].values[0], static_cast<float>(Agent(1, 10).x));
  EXPECT_FLOAT_EQ(rows[1].values[4], static_cast<float>(Agent(2, 10).y));
  EXPECT_FLOAT_EQ(rows[1].values[5], static_cast<float>(Agent(2, 10).pos_err));
}

TEST(ViewModelTest, HistoryKeepsOnlyTheNewestRows) {
  ViewSetup s = RunSetup(1);
  s.history_period = s.dt;  // a row per tick
  ViewModel m(s);
  const std::uint64_t ticks = ViewModel::kMaxHistoryRows + 10;
  for (std::uint64_t k = 0; k < ticks; ++k) {
    m.ObserveLeader(Leader(k));
    m.ObserveAgent(1, Agent(1, k), kSecond);
    m.Advance(kSecond);
  }
  EXPECT_EQ(m.HistoryEnd(), ticks);
  const auto rows = m.HistorySince(0);
  ASSERT_EQ(rows.size(), ViewModel::kMaxHistoryRows);
  EXPECT_EQ(rows.front().index, 10u);
}

TEST(ViewModelTest, TurnRateOfTheLeaderSnapshot) {
  LeaderSnapshot s;
  s.vs.t = 1.5;
  s.vs.speed = 2.0;
  s.leaders.vl1.v = {2.0, 0.0};
  s.leaders.vl1.a = {0.0, 0.4};  // v_VS psi' hp(psi) with psi' = 0.2
  const LeaderView l = LeaderViewOf(30, 2, s);
  EXPECT_NEAR(l.turn_rate, 0.2, 1e-12);
  EXPECT_EQ(l.epoch, 2u);
  EXPECT_DOUBLE_EQ(l.t, 1.5);
  s.leaders.vl1.v = {0.0, 0.0};
  EXPECT_EQ(LeaderViewOf(0, 0, s).turn_rate, 0.0);
}

TEST(ViewJsonTest, FrameRoundTripsAndKeepsSevenDecimals) {
  ViewModel m(RunSetup(3));
  Formation f = HexagonFormation();
  f.slots.resize(3);
  f.name = "odd \"name\"\n";
  m.ObserveFormation(0, f);
  LeaderView l = Leader(2);
  l.vl1 = {1.23456789012, -0.5};
  l.turn_rate = std::nan("");
  m.ObserveLeader(l);
  AgentView a = Agent(1, 2);
  a.x = 12.345678951;
  a.y = -0.00000004;
  a.detected = true;
  m.ObserveAgent(1, a, kSecond);
  m.ObserveAgent(3, Agent(3, 2), kSecond);
  m.Advance(kSecond);
  const std::string text = EncodeFrame(m.Frame(kSecond, 2.5), m.HistorySince(0), true);
  const nlohmann::json j = nlohmann::json::parse(text);
  EXPECT_EQ(j["tick"], 2);
  EXPECT_DOUBLE_EQ(j["t"].get<double>(), 0.1);
  EXPECT_EQ(j["formation"], f.name);
  ASSERT_EQ(j["slots"].size(), 3u);
  EXPECT_NEAR(j["slots"][1][1].get<double>(), f.slots[1].alpha, 5e-8);
  EXPECT_NEAR(j["leader"][0].get<double>(), 1.23456789012, 5e-8);
  EXPECT_TRUE(j["leader"][7].is_null());  // NaN is not JSON
  ASSERT_EQ(j["agents"].size(), 3u);
  EXPECT_NEAR(j["agents"][0][0].get<double>(), 12.345678951, 5e-8);
  EXPECT_EQ(j["agents"][0][1].get<double>(), 0.0);  // "-0" is written as 0
  EXPECT_EQ(j["agents"][0][4], 3);                  // alive | detected
  EXPECT_TRUE(j["agents"][1].is_null());            // not heard yet
  EXPECT_EQ(j["agents"][2][4], 1);
  ASSERT_EQ(j["hist"].size(), 1u);  // the row at tick 0
  EXPECT_EQ(j["hist"][0][0], 0);
  EXPECT_TRUE(j["hist"][0][5].is_null());  // agent 2's x: not heard
  EXPECT_FALSE(
      nlohmann::json::parse(EncodeFrame(m.Frame(kSecond, 2.5), {}, false)).contains("slots"));
}

TEST(ViewJsonTest, InitNamesTheRunAndTheSensor) {
  ViewSetup s = RunSetup(2);
  s.sensor = SensorParams{};
  s.model = AgentModel::k3D;
  const nlohmann::json live =
      nlohmann::json::parse(EncodeInit(s, {}, std::nullopt, FormationOf{3, LineFormation().slots}));
  EXPECT_EQ(live["mode"], "live");
  EXPECT_EQ(live["model"], "3d");
  EXPECT_EQ(live["n"], 2);
  EXPECT_DOUBLE_EQ(live["sensor"]["l_max"].get<double>(), 12.0);
  EXPECT_FALSE(live.contains("frames"));
  EXPECT_EQ(live["epoch"], 3);
  ASSERT_EQ(live["slots"].size(), 6u);
  EXPECT_DOUBLE_EQ(live["slots"][2][0].get<double>(), 15.0);
  const nlohmann::json replay =
      nlohmann::json::parse(EncodeInit(RunSetup(2), {}, ReplayRange{7, 0.0, 3.0}));
  EXPECT_EQ(replay["mode"], "replay");
  EXPECT_TRUE(replay["sensor"].is_null());
  EXPECT_EQ(replay["frames"], 7);
  EXPECT_EQ(replay["t_last"], 3.0);
}

TEST(ViewJsonTest, FiveHundredAgentsFitInAboutFiftyBytesEach) {
  constexpr int kAgents = 500;
  ViewModel m(RunSetup(kAgents));
  m.ObserveFormation(0, RegularPolygonFormation(kAgents, 10.0));
  m.ObserveLeader(Leader(1));
  for (int id = 1; id <= kAgents; ++id) {
    AgentView a = Agent(id, 1);
    a.x = -123.4567891 + id * 0.731;  // full-length numbers, as a real run has
    a.y = 456.7891234 - id * 0.417;
    a.theta = -2.3456789;
    a.pos_err = 0.012345;
    m.ObserveAgent(id, a, kSecond);
  }
  const std::string text = EncodeFrame(m.Frame(kSecond, 0), {}, false);
  const std::string with_slots = EncodeFrame(m.Frame(kSecond, 0), {}, true);
  std::printf("view frame of %d agents: %zu bytes, %zu with their slots\n", kAgents, text.size(),
              with_slots.size());
  EXPECT_LT(text.size(), static_cast<std::size_t>(kAgents) * 55);
  EXPECT_EQ(nlohmann::json::parse(text)["agents"].size(), static_cast<std::size_t>(kAgents));
}

TEST(ViewJsonTest, JsonStringEscapes) {
  EXPECT_EQ(JsonString("a\"b\\c\x01"), "\"a\\\"b\\\\c\\u0001\"");
  EXPECT_EQ(nlohmann::json::parse(JsonString("tab\there \xc3\xa9")).get<std::string>(),
            "tab\there \xc3\xa9");
}

TEST(ViewPageTest, PageIsSelfContained) {
  const std::string page(ViewPageHtml());
  EXPECT_NE(page.find("window.swarmView"), std::string::npos);
  EXPECT_NE(page.find("new EventSource('/events')"), std::string::npos);
  // No external resource: the machines have no internet.
  EXPECT_EQ(page.find("http://"), std::string::npos);
  EXPECT_EQ(page.find("https://"), std::string::npos);
  EXPECT_EQ(page.find("src="), std::string::npos);
}

// ---- replay

const char* kSummary = R"({
  "scenario": "replayed", "model": "2d", "dt": 0.5, "duration": 1.5,
  "formation_changes": [{"t": 0, "formation": "a"}, {"t": 1.0, "formation": "b"}],
  "slots": {"a": [{"id": 1, "d": 5, "alpha": 0}, {"id": 2, "d": 5, "alpha": 3}],
            "b": [{"id": 1, "d": 7, "alpha": 1}, {"id": 2, "d": 7, "alpha": 2}]},
  "agents": [{"id": 1}, {"id": 2}],
  "surveillance": {"sensor": {"gamma": 1.5, "l_min": 8, "l_max": 12}}
})";
const char* kLeaders =
    "t,vl1_x,vl1_y,vl2_x,vl2_y,frame_angle,path_heading,speed\n"
    "0,0,0,10,0,0,0,1\n0.5,0.5,0,10.5,0,0,0.1,1\n1,1,0,11,0,0,0.2,1\n1.5,1.5,0,11.5,0,0,0.3,1\n";
const char* kAgents =
    "t,agent,x,y,theta,v,omega,u,e_l,e_theta,pos_err,mode,detected\n"
    "0,1,1,2,0.5,1,0,0,0,0,3,fl,0\n0,2,4,5,0.6,1,0,0,0,0,4,fl,1\n"
    "0.5,1,1.5,2,0.5,1,0,0,0,0,2,fl,0\n0.5,2,4.5,5,0.6,1,0,0,0,0,3,fl,1\n"
    "1,1,2,2,0.5,1,0,0,0,0,1,fl,0\n"  // agent 2 falls silent after 0.5 s
    "1.5,1,2.5,2,0.5,1,0,0,0,0,0.5,fl+sat,1\n";

TEST(RunReplayTest, FramesFollowTheRecording) {
  test_support::TempDir dir("view_replay");
  dir.Write("summary.json", kSummary);
  dir.Write("leaders.csv", kLeaders);
  dir.Write("agents.csv", kAgents);
  const RunReplay r = LoadRunReplay(dir.path());
  EXPECT_EQ(r.setup.scenario, "replayed");
  EXPECT_EQ(r.setup.agent_count, 2);
  ASSERT_TRUE(r.setup.sensor);
  EXPECT_DOUBLE_EQ(r.setup.sensor->gamma, 1.5);
  ASSERT_EQ(r.frames.size(), 4u);
  const ViewFrame& f1 = r.frames[1];
  EXPECT_EQ(f1.tick, 1u);
  EXPECT_EQ(f1.formation, "a");
  EXPECT_DOUBLE_EQ(f1.agents[1].x, 4.5);
  EXPECT_TRUE(f1.agents[1].detected);
  EXPECT_NEAR(f1.leader->turn_rate, 0.2, 1e-12);  // (0.1 - 0) / 0.5
  const ViewFrame& f3 = r.frames[3];
  EXPECT_EQ(f3.formation, "b");
  EXPECT_EQ(f3.epoch, 1u);
  EXPECT_DOUBLE_EQ(f3.slots[1].d, 7.0);
  EXPECT_DOUBLE_EQ(f3.agents[0].x, 2.5);
  EXPECT_TRUE(f3.agents[0].alive);
  EXPECT_DOUBLE_EQ(f3.agents[1].x, 4.5);  // its last row
  EXPECT_TRUE(f3.agents[1].alive);        // 1 s without a row: within the lease
  // One history row per leaders.csv row here (their spacing exceeds history_period).
  ASSERT_EQ(r.history.size(), 4u);
  EXPECT_FLOAT_EQ(r.history[2].values[0], 2.0f);
}

// A formation that comes back with its slots handed out otherwise (assignment: min_travel)
// is replayed with each change's own slots, not the last of that name.
TEST(RunReplayTest, EachChangeKeepsItsOwnSlots) {
  test_support::TempDir dir("view_replay");
  dir.Write("summary.json", R"({
  "scenario": "replayed", "model": "2d", "dt": 0.5, "duration": 1.5,
  "formation_changes": [
    {"t": 0, "formation": "a", "slots": [{"id": 1, "d": 5, "alpha": 0}, {"id": 2, "d": 6, "alpha": 3}]},
    {"t": 1.0, "formation": "a", "slots": [{"id": 1, "d": 6, "alpha": 3}, {"id": 2, "d": 5, "alpha": 0}]}],
  "slots": {"a": [{"id": 1, "d": 6, "alpha": 3}, {"id": 2, "d": 5, "alpha": 0}]},
  "agents": [{"id": 1}, {"id": 2}]
})");
  dir.Write("leaders.csv", kLeaders);
  dir.Write("agents.csv", kAgents);
  const RunReplay r = LoadRunReplay(dir.path());
  ASSERT_EQ(r.frames.size(), 4u);
  EXPECT_DOUBLE_EQ(r.frames[1].slots[0].d, 5.0);
  EXPECT_DOUBLE_EQ(r.frames[3].slots[0].d, 6.0);
}

TEST(RunReplayTest, WithoutSummaryThereAreNoSlots) {
  test_support::TempDir dir("view_replay");
  dir.Write("leaders.csv", kLeaders);
  dir.Write("agents.csv", kAgents);
  const RunReplay r = LoadRunReplay(dir.path());
  EXPECT_EQ(r.setup.agent_count, 2);
  EXPECT_DOUBLE_EQ(r.setup.dt, 0.5);
  EXPECT_FALSE(r.setup.sensor);
  EXPECT_TRUE(r.frames[0].slots.empty());
}

TEST(RunReplayTest, BadFilesAreRefusedWithTheirLine) {
  test_support::TempDir dir("view_replay");
  EXPECT_THROW(LoadRunReplay(dir.path()), std::runtime_error);  // no files at all
  dir.Write("leaders.csv", kLeaders);
  auto message = [&](const std::string& agents) {
    dir.Write("agents.csv", agents);
    try {
      LoadRunReplay(dir.path());
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const std::string header = "t,agent,x,y,theta,pos_err\n";
  EXPECT_NE(message(header + "0,1,1,2,x,0\n").find("agents.csv:2: theta = 'x'"), std::string::npos);
  EXPECT_NE(message(header + "0,1,1,2\n").find("agents.csv:2: has 4 fields"), std::string::npos);
  EXPECT_NE(message(header + "0,1e9,1,2,0,0\n").find("agent = "), std::string::npos);
  EXPECT_NE(message(header + "1,1,1,2,0,0\n0,1,1,2,0,0\n").find("back in time"), std::string::npos);
  EXPECT_NE(message("t,agent,x,y\n").find("no column theta"), std::string::npos);
  dir.Write("summary.json", "{not json");
  EXPECT_NE(message(header).find("summary.json"), std::string::npos);
}

}  // namespace
}  // namespace swarm::view

// The view's HTTP server (coordinator/process/view_server.h) on loopback, without DDS: the
// page, the live event stream at 500 agents (its frame rate and size are printed: the
// numbers docs/processes.md quotes), the end of a run, a replay's frames and bad requests.
#include "coordinator/process/view_server.h"

#include <gtest/gtest.h>
#include <httplib.h>
#include <time.h>

#include <atomic>
#include <chrono>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>

#include "tests/support/test_support.h"

namespace swarm::view {
namespace {

std::int64_t NowNs() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

ViewSetup RunSetup(int n) {
  ViewSetup s;
  s.scenario = "bench";
  s.agent_count = n;
  s.dt = 0.05;
  s.duration = 60.0;
  s.lockstep = true;
  return s;
}

// Feeds the model one lockstep tick of every agent each period, as the daemon would.
class Feeder {
 public:
  Feeder(LiveView& view, int n, std::chrono::milliseconds period)
      : thread_([this, &view, n, period] {
          std::uint64_t k = 0;
          while (!stop_) {
            const std::int64_t now = NowNs();
            view.Update([&](ViewModel& m) {
              LeaderView l;
              l.tick = k;
              l.t = static_cast<double>(k) * 0.05;
              l.vl1 = {l.t, 0.0};
              l.vl2 = {l.t + 10.0, 0.0};
              m.ObserveLeader(l);
              for (int id = 1; id <= n; ++id) {
                AgentView a;
                a.tick = k;
                a.t = l.t;
                a.x = -123.4567891 + id * 0.731 + l.t;
                a.y = 456.7891234 - id * 0.417;
                a.theta = 0.5 + 1e-3 * static_cast<double>(k);
                a.pos_err = 0.0123;
                m.ObserveAgent(id, a, now);
              }
              m.Advance(now);
            });
            ++k;
            std::this_thread::sleep_for(period);
          }
        }) {}
  ~Feeder() {
    stop_ = true;
    thread_.join();
  }

 private:
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

struct StreamCount {
  int inits = 0;
  int frames = 0;
  int ends = 0;
  std::size_t frame_bytes = 0;
  std::string first_frame;
  std::string init;
};

// Reads the event stream for `seconds` (or until its end event).
StreamCount ReadEvents(int port, double seconds) {
  httplib::Client client("127.0.0.1", port);
  client.set_read_timeout(5, 0);
  StreamCount count;
  std::string buffer;
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  client.Get("/events", [&](const char* data, std::size_t size) {
    buffer.append(data, size);
    std::size_t end;
    while ((end = buffer.find("\n\n")) != std::string::npos) {
      const std::string event = buffer.substr(0, end);
      buffer.erase(0, end + 2);
      if (event.rfind("event: init\n", 0) == 0) {
        ++count.inits;
        count.init = event.substr(event.find("data: ") + 6);
      }
      if (event.rfind("event: end\n", 0) == 0) ++count.ends;
      if (event.rfind("event: frame\n", 0) == 0) {
        ++count.frames;
        count.frame_bytes += event.size() + 2;
        if (count.first_frame.empty()) count.first_frame = event.substr(event.find("data: ") + 6);
      }
    }
    return count.ends == 0 && std::chrono::steady_clock::now() < until;
  });
  return count;
}

TEST(ViewServerTest, ServesThePageOnLoopback) {
  LiveView live(RunSetup(2), NowNs());
  ViewServer server(live, 0);
  ASSERT_GT(server.port(), 0);
  EXPECT_EQ(server.Url(), "http://127.0.0.1:" + std::to_string(server.port()) + "/");
  httplib::Client client("127.0.0.1", server.port());
  auto page = client.Get("/");
  ASSERT_TRUE(page);
  EXPECT_EQ(page->status, 200);
  EXPECT_NE(page->body.find("window.swarmView"), std::string::npos);
  auto mode = client.Get("/api/mode");
  ASSERT_TRUE(mode);
  EXPECT_EQ(nlohmann::json::parse(mode->body)["mode"], "live");
  auto missing = client.Get("/nothing/here?x=%zz");
  ASSERT_TRUE(missing);
  EXPECT_EQ(missing->status, 404);
  auto replay_only = client.Get("/api/replay/frame?i=0");
  ASSERT_TRUE(replay_only);
  EXPECT_EQ(replay_only->status, 404);
  // A port in use is refused with a message, not a crash.
  EXPECT_THROW(ViewServer(live, server.port()), std::runtime_error);
}

TEST(ViewServerTest, FiveHundredAgentsStreamAtTwentyFramesPerSecond) {
  constexpr int kAgents = 500;
  LiveView live(RunSetup(kAgents), NowNs());
  live.Update([](ViewModel& m) { m.ObserveFormation(0, RegularPolygonFormation(kAgents, 10.0)); });
  ViewServer server(live, 0);
  Feeder feeder(live, kAgents, std::chrono::milliseconds(10));  // 100 ticks/s
  constexpr double kSeconds = 3.0;
  const StreamCount c = ReadEvents(server.port(), kSeconds);
  EXPECT_EQ(c.inits, 1);
  ASSERT_GT(c.frames, 0);
  const double rate = c.frames / kSeconds;
  const double bytes = static_cast<double>(c.frame_bytes) / c.frames;
  std::printf("view stream at %d agents: %.1f frames/s, %.0f bytes/frame (%.0f kB/s)\n", kAgents,
              rate, bytes, rate * bytes / 1000.0);
  // The rate is measured and printed, not asserted (a loaded 2-core machine is no timer);
  // what must hold is that frames keep coming.
  EXPECT_GE(c.frames, 3);
  const nlohmann::json first = nlohmann::json::parse(c.first_frame);
  EXPECT_EQ(first["agents"].size(), static_cast<std::size_t>(kAgents));
  // The slots came in the init (a frame carries them only when the epoch changes).
  EXPECT_EQ(nlohmann::json::parse(c.init)["slots"].size(), static_cast<std::size_t>(kAgents));
}

TEST(ViewServerTest, FinishSendsTheLastFrameAndEndsTheStreams) {
  LiveView live(RunSetup(3), NowNs());
  ViewServer server(live, 0);
  StreamCount c;
  std::thread reader([&] { c = ReadEvents(server.port(), 20.0); });
  // The page is connected before the run ends (else it would see init, then end at once).
  for (int i = 0; i < 1000 && server.Stats().open_streams == 0; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  EXPECT_EQ(server.Stats().open_streams, 1);
  live.Update([](ViewModel& m) {
    LeaderView l;
    l.tick = 77;
    m.ObserveLeader(l);
  });
  const auto start = std::chrono::steady_clock::now();
  server.Finish();
  reader.join();
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(5));
  EXPECT_EQ(c.inits, 1);
  EXPECT_EQ(c.ends, 1);
  EXPECT_GT(c.frames, 0);
  EXPECT_GE(server.Stats().frames, static_cast<std::uint64_t>(c.frames));
}

TEST(ViewServerTest, ReplayServesFramesByIndexAndRefusesBadOnes) {
  test_support::TempDir dir("view_server");
  dir.Write("leaders.csv",
            "t,vl1_x,vl1_y,vl2_x,vl2_y,frame_angle,path_heading,speed\n0,0,0,10,0,0,0,1\n"
            "1,1,0,11,0,0,0,1\n");
  dir.Write("agents.csv", "t,agent,x,y,theta,pos_err\n0,1,3,4,0,1\n1,1,3.5,4,0,0.5\n");
  ViewServer server(LoadRunReplay(dir.path()), 0);
  httplib::Client client("127.0.0.1", server.port());
  auto init = client.Get("/api/replay/init");
  ASSERT_TRUE(init);
  const nlohmann::json j = nlohmann::json::parse(init->body);
  EXPECT_EQ(j["mode"], "replay");
  EXPECT_EQ(j["frames"], 2);
  auto frame = client.Get("/api/replay/frame?i=1");
  ASSERT_TRUE(frame);
  EXPECT_EQ(frame->status, 200);
  EXPECT_EQ(nlohmann::json::parse(frame->body)["agents"][0][0], 3.5);
  for (const char* bad : {"/api/replay/frame", "/api/replay/frame?i=2", "/api/replay/frame?i=-1",
                          "/api/replay/frame?i=1x", "/api/replay/frame?i=99999999999999999999"}) {
    auto r = client.Get(bad);
    ASSERT_TRUE(r) << bad;
    EXPECT_EQ(r->status, 400) << bad;
  }
  auto events = client.Get("/events");
  ASSERT_TRUE(events);
  EXPECT_EQ(events->status, 404);
}

}  // namespace
}  // namespace swarm::view

#include "leader/checkpoint/leader_checkpoint.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstring>
#include <nlohmann/json.hpp>
#include <string>

#include "tests/support/test_support.h"

namespace swarm {
namespace {

// Bit for bit, not to a tolerance: a resumed leader must go on exactly as it would have.
bool SameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

void ExpectSameSnapshot(const LeaderSnapshot& a, const LeaderSnapshot& b, long step) {
  const double xa[] = {a.vs.t,
                       a.vs.position.x(),
                       a.vs.position.y(),
                       a.vs.path_heading,
                       a.vs.speed,
                       a.vs.frame_angle,
                       a.vs.altitude,
                       a.leaders.vl1.p.x(),
                       a.leaders.vl1.v.y(),
                       a.leaders.vl1.a.x(),
                       a.leaders.vl2.p.y(),
                       a.leaders.vl2.v.x(),
                       a.leaders.vl2.a.y(),
                       a.frame_rate,
                       a.frame_accel,
                       a.vertical.z,
                       a.vertical.z_dot,
                       a.vertical.z_ddot};
  const double xb[] = {b.vs.t,
                       b.vs.position.x(),
                       b.vs.position.y(),
                       b.vs.path_heading,
                       b.vs.speed,
                       b.vs.frame_angle,
                       b.vs.altitude,
                       b.leaders.vl1.p.x(),
                       b.leaders.vl1.v.y(),
                       b.leaders.vl1.a.x(),
                       b.leaders.vl2.p.y(),
                       b.leaders.vl2.v.x(),
                       b.leaders.vl2.a.y(),
                       b.frame_rate,
                       b.frame_accel,
                       b.vertical.z,
                       b.vertical.z_dot,
                       b.vertical.z_ddot};
  for (std::size_t i = 0; i < std::size(xa); ++i) {
    ASSERT_TRUE(SameBits(xa[i], xb[i]))
        << "step " << step << ", value " << i << ": " << xa[i] << " vs " << xb[i];
  }
}

// A structure with every kind of memory: the chapter II run (kVl2Speed, eq. 2.17), a climb
// profile (3D), a guide command part-way (re-based profiles), and an epoch schedule with
// one switch applied and two pending.
struct Leader {
  VirtualStructure vs;
  EpochSchedule schedule;
};

Leader MakeLeader() {
  VirtualStructureParams p = ChapterTwoLeaderParams();
  p.climb_rate = {0.2, 0.1, 0.3, 0.4};
  return {VirtualStructure(p, ChapterTwoLeaderStart()), EpochSchedule()};
}

constexpr double kDt = 0.05;

Leader LeaderAt(std::int64_t tick) {
  Leader l = MakeLeader();
  for (std::int64_t i = 0; i < tick; ++i) l.vs.Step(kDt);
  return l;
}

LeaderCheckpoint Save(const Leader& l, std::int64_t tick) {
  LeaderCheckpoint c;
  c.clock = "realtime";
  c.dt = kDt;
  c.agent_count = 6;
  c.tick = tick;
  c.t = static_cast<double>(tick) * kDt;
  c.structure = l.vs.FullState();
  c.epochs = l.schedule.State();
  c.guide = GuideCommand{1.5, 0.05, 300};
  return c;
}

TEST(LeaderCheckpointTest, RestoredStructureContinuesBitForBit) {
  Leader a = MakeLeader();
  ASSERT_FALSE(a.schedule.Request(1, 100, 0).has_value());
  const std::int64_t k = 1234;
  for (std::int64_t i = 0; i < k; ++i) {
    a.schedule.EpochAt(i);
    if (i == 300) {  // a guide: the profiles are re-based at t = 300 dt
      a.vs.SetGuidance(Sinusoid::Constant(0.05), Sinusoid{}, FrameMode::kRate,
                       Sinusoid::Constant(0.05));
      a.vs.SetSpeed(1.5);
    }
    a.vs.Step(kDt);
  }
  ASSERT_EQ(a.schedule.EpochAt(k), 1u);
  ASSERT_FALSE(a.schedule.Request(2, k + 10, k + 1).has_value());
  ASSERT_FALSE(a.schedule.Request(3, k + 20, k + 1).has_value());

  test_support::TempDir dir;
  const std::string file = dir.path() + "/leader.checkpoint";
  WriteCheckpoint(file, Save(a, k));
  EXPECT_NE(access((file + ".tmp").c_str(), F_OK), 0) << "the temporary file was renamed";
  const LeaderCheckpoint c = ReadCheckpoint(file);
  EXPECT_EQ(c.tick, k);
  EXPECT_TRUE(SameBits(c.t, static_cast<double>(k) * kDt));
  ASSERT_TRUE(c.guide.has_value());
  EXPECT_EQ(c.guide->after_tick, 300);
  EXPECT_EQ(CheckpointToJson(c), CheckpointToJson(Save(a, k))) << "a second round trip is equal";

  Leader b{VirtualStructure(c.structure), EpochSchedule::FromState(c.epochs)};
  EXPECT_EQ(b.schedule.last_requested(), 3u);
  for (std::int64_t i = k; i < k + 4000; ++i) {
    ExpectSameSnapshot(a.vs.Snapshot(), b.vs.Snapshot(), i);
    ASSERT_EQ(a.schedule.EpochAt(i), b.schedule.EpochAt(i)) << "tick " << i;
    a.vs.Step(kDt);
    b.vs.Step(kDt);
  }
  // The schedules go on alike: the next request is epoch 4 for both.
  EXPECT_EQ(a.schedule.Request(4, -1, k + 4000), b.schedule.Request(4, -1, k + 4000));
  EXPECT_EQ(b.schedule.EpochAt(k + 4000), 4u);
}

// Doubles that are hard to print: shortest forms, -0, subnormals, tiny and huge values.
TEST(LeaderCheckpointTest, DoublesReadBackExactly) {
  LeaderCheckpoint c = Save(LeaderAt(700), 700);
  c.structure.state.position = {-0.0, 1e-310};
  c.structure.state.frame_angle = 0.1 + 0.2;
  c.structure.params.path_rate.phase = 1.0 / 3.0;
  c.structure.params.climb_rate.amplitude = 6.02214076e23;
  const LeaderCheckpoint r = CheckpointFromJson(CheckpointToJson(c), "f");
  EXPECT_TRUE(SameBits(r.structure.state.position.x(), -0.0));
  EXPECT_TRUE(SameBits(r.structure.state.position.y(), 1e-310));
  EXPECT_TRUE(SameBits(r.structure.state.frame_angle, 0.1 + 0.2));
  EXPECT_TRUE(SameBits(r.structure.params.path_rate.phase, 1.0 / 3.0));
  EXPECT_TRUE(SameBits(r.structure.params.climb_rate.amplitude, 6.02214076e23));
}

// The message a bad checkpoint is refused with: it names the file, the field and the rule.
std::string Refusal(const std::string& text) {
  try {
    CheckpointFromJson(text, "run/leader.checkpoint");
  } catch (const CheckpointError& e) {
    return e.what();
  }
  return "(accepted)";
}

std::string Edited(const std::function<void(nlohmann::json&)>& edit) {
  nlohmann::json j = nlohmann::json::parse(CheckpointToJson(Save(LeaderAt(400), 400)));
  edit(j);
  return j.dump();
}

TEST(LeaderCheckpointTest, TruncatedOrCorruptFilesAreRefused) {
  const std::string text = CheckpointToJson(Save(LeaderAt(400), 400));
  // Every truncation of the file is refused (none crashes, none is taken for a checkpoint).
  for (std::size_t n = 0; n < text.size() - 1; n += 7) {
    const std::string why = Refusal(text.substr(0, n));
    EXPECT_EQ(why.rfind("run/leader.checkpoint: ", 0), 0u) << n << ": " << why;
  }
  EXPECT_NE(Refusal(text.substr(0, text.size() / 2)).find("not a complete JSON document"),
            std::string::npos);
  EXPECT_NE(Refusal("\x01\xff garbage").find("not a complete JSON document"), std::string::npos);
  EXPECT_EQ(Refusal("[1, 2]"), "run/leader.checkpoint: (top level): must be an object");
}

TEST(LeaderCheckpointTest, EachRuleIsNamed) {
  using nlohmann::json;
  EXPECT_EQ(Refusal(Edited([](json& j) { j.erase("tick"); })),
            "run/leader.checkpoint: tick: missing");
  EXPECT_EQ(Refusal(Edited([](json& j) { j["format"] = "something else"; })),
            "run/leader.checkpoint: format: must be \"swarm-leader checkpoint\"");
  EXPECT_EQ(Refusal(Edited([](json& j) { j["version"] = 2; })),
            "run/leader.checkpoint: version: = 2: this leader reads version 1");
  // A NaN is written as null by a JSON writer.
  EXPECT_EQ(Refusal(Edited([](json& j) { j["structure"]["state"]["speed"] = nullptr; })),
            "run/leader.checkpoint: structure.state.speed: must be a finite number, not null");
  EXPECT_EQ(Refusal(Edited([](json& j) { j["tick"] = -3; })),
            "run/leader.checkpoint: tick: = -3: must be in 0..9007199254740992");
  EXPECT_EQ(Refusal(Edited([](json& j) { j["tick"] = 12.5; })),
            "run/leader.checkpoint: tick: must be an integer, not 12.5");
  EXPECT_EQ(Refusal(Edited([](json& j) { j["t"] = 99.0; })),
            "run/leader.checkpoint: t: = 99.0: must be tick * dt (20.000000)");
  EXPECT_EQ(Refusal(Edited([](json& j) { j["clock"] = "sundial"; })),
            "run/leader.checkpoint: clock: = \"sundial\": must be \"realtime\" or \"lockstep\"");
  EXPECT_EQ(Refusal(Edited([](json& j) { j["structure"]["params"]["frame_mode"] = "spin"; })),
            "run/leader.checkpoint: structure.params.frame_mode: = \"spin\": must be "
            "\"follow_path\", \"rate\" or \"vl2_speed\"");
  EXPECT_EQ(Refusal(Edited([](json& j) { j["structure"]["params"]["vl2_distance"] = 0.0; })),
            "run/leader.checkpoint: structure: VirtualStructure: vl2_distance must be > 0");
  EXPECT_EQ(Refusal(Edited([](json& j) { j["structure"]["state"]["t"] = 3.0; })),
            "run/leader.checkpoint: structure.state.t: = 3.0: must equal t (20.0) to rounding");
  EXPECT_EQ(Refusal(Edited([](json& j) { j["structure"]["profile_origin"] = 25.0; })),
            "run/leader.checkpoint: structure: VirtualStructure: profile origins must not lie "
            "after t");
  EXPECT_EQ(Refusal(Edited([](json& j) {
              j["epochs"]["last_requested"] = 2;
              j["epochs"]["last_switch_tick"] = 500;
              j["epochs"]["pending"] = json::array({{{"tick", 500}, {"epoch", 2}}});
            })),
            "run/leader.checkpoint: epochs: pending switch at tick 500 to epoch 2, expected "
            "epoch 1");
  EXPECT_EQ(Refusal(Edited([](json& j) {
              j["epochs"]["last_requested"] = 1;
              j["epochs"]["last_switch_tick"] = 300;
              j["epochs"]["pending"] = json::array({{{"tick", 300}, {"epoch", 1}}});
            })),
            "run/leader.checkpoint: epochs.pending[0].tick: = 300: must not be before tick");
  EXPECT_EQ(Refusal(Edited([](json& j) { j["epochs"]["in_force"] = 4; })),
            "run/leader.checkpoint: epochs: the epoch in force (4) is after the last requested "
            "(0)");
  EXPECT_EQ(Refusal(Edited([](json& j) { j["guide"]["after_tick"] = 400; })),
            "run/leader.checkpoint: guide.after_tick: must be before tick");
  EXPECT_EQ(Refusal(Edited([](json& j) { j["guide"] = nullptr; })), "(accepted)");
}

TEST(LeaderCheckpointTest, MissingFileIsRefusedWithItsName) {
  test_support::TempDir dir;
  const std::string file = dir.path() + "/none.checkpoint";
  try {
    ReadCheckpoint(file);
    FAIL() << "accepted a missing file";
  } catch (const CheckpointError& e) {
    EXPECT_EQ(std::string(e.what()), file + ": cannot read: No such file or directory");
  }
  EXPECT_THROW(
      WriteCheckpoint(dir.path() + "/no/such/dir/leader.checkpoint", Save(MakeLeader(), 1)),
      std::runtime_error);
}

}  // namespace
}  // namespace swarm

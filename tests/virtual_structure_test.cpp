#include "leader/structure/virtual_structure.h"

#include <gtest/gtest.h>

#include <cmath>

#include "agent/control/geometry.h"

namespace swarm {
namespace {

VirtualStructureState Start() { return ChapterTwoLeaderStart(); }
VirtualStructureParams ChapterTwo() { return ChapterTwoLeaderParams(); }

// Velocities and accelerations are consistent with the positions along the motion.
void ExpectKinematicsConsistent(const VirtualStructureParams& params) {
  VirtualStructure vs(params, Start());
  const double dt = 1e-3;
  for (int k = 0; k < 20000; ++k) vs.Step(dt);  // somewhere into the run
  const LeaderSnapshot s0 = vs.Snapshot();
  VirtualStructure plus = vs, minus = vs;
  plus.Step(1e-3);
  minus.Step(-1e-3);
  const LeaderSnapshot sp = plus.Snapshot(), sm = minus.Snapshot();
  const double h = 1e-3;
  for (auto member : {&VirtualLeaders::vl1, &VirtualLeaders::vl2}) {
    const PointKinematics& c = s0.leaders.*member;
    const PointKinematics& p = sp.leaders.*member;
    const PointKinematics& m = sm.leaders.*member;
    EXPECT_LT(((p.p - m.p) / (2 * h) - c.v).norm(), 1e-6);
    EXPECT_LT(((p.v - m.v) / (2 * h) - c.a).norm(), 1e-6);
  }
  EXPECT_NEAR((sp.vs.frame_angle - sm.vs.frame_angle) / (2 * h), s0.frame_rate, 1e-8);
  EXPECT_NEAR((sp.frame_rate - sm.frame_rate) / (2 * h), s0.frame_accel, 1e-7);
  // The rates one order further (what realtime agents predict the leaders with).
  EXPECT_NEAR((sp.frame_accel - sm.frame_accel) / (2 * h), s0.frame_jerk, 1e-7);
  EXPECT_NEAR((sp.vs.path_heading - sm.vs.path_heading) / (2 * h), s0.path_rate, 1e-8);
  EXPECT_NEAR((sp.path_rate - sm.path_rate) / (2 * h), s0.path_accel, 1e-7);
  EXPECT_NEAR((sp.vs.speed - sm.vs.speed) / (2 * h), s0.speed_rate, 1e-8);
  EXPECT_NEAR((sp.speed_rate - sm.speed_rate) / (2 * h), s0.speed_accel, 1e-7);
  EXPECT_NEAR((sp.vertical.z_ddot - sm.vertical.z_ddot) / (2 * h), s0.vertical.z_dddot, 1e-7);
  EXPECT_NEAR((s0.leaders.vl2.p - s0.leaders.vl1.p).norm(), params.vl2_distance, 1e-12);
}

TEST(VirtualStructureTest, ChapterTwoRunKeepsVl2SpeedAndDistance) {
  VirtualStructure vs(ChapterTwo(), Start());
  for (int k = 0; k < 60000; ++k) {
    const LeaderSnapshot s = vs.Snapshot();
    ASSERT_NEAR(s.leaders.vl2.v.norm(), 2.0, 1e-12);
    ASSERT_NEAR(s.leaders.vl1.v.norm(), 1.0, 1e-12);
    ASSERT_NEAR((s.leaders.vl2.p - s.leaders.vl1.p).norm(), 10.0, 1e-12);
    vs.Step(1e-3);
  }
  // VL1's heading follows psi' = -0.2 sin(t/10): psi(t) = pi/2 + 2 (cos(t/10) - 1).
  EXPECT_NEAR(vs.state().path_heading, kPi / 2 + 2 * (std::cos(6.0) - 1), 1e-9);
}

TEST(VirtualStructureTest, InitialRatesMatchThePaper) {
  const LeaderSnapshot s = VirtualStructure(ChapterTwo(), Start()).Snapshot();
  // Both leaders head north at t = 0 (Table I): VL2 at speed 2 needs Omega = 0.1.
  EXPECT_NEAR(s.frame_rate, 0.1, 1e-15);
  EXPECT_NEAR(s.leaders.vl2.v.x(), 0.0, 1e-15);
  EXPECT_NEAR(s.leaders.vl2.v.y(), 2.0, 1e-15);
}

TEST(VirtualStructureTest, KinematicsConsistentInEveryFrameMode) {
  VirtualStructureParams p = ChapterTwo();
  ExpectKinematicsConsistent(p);
  p.speed_rate = {0.0, 0.05, 0.2, 0.0};  // VL1 speeding up and down: Omega'' has v1', v1''
  p.climb_rate = {0.5, 0.2, 0.3, 0.1};
  ExpectKinematicsConsistent(p);
  p.frame_mode = FrameMode::kRate;
  p.frame_rate = {0.1, 0.05, 0.3, 0.0};
  p.speed_rate = {0.0, 0.1, 0.2, 0.0};
  ExpectKinematicsConsistent(p);
  p.frame_mode = FrameMode::kFollowPath;
  ExpectKinematicsConsistent(p);
}

TEST(VirtualStructureTest, FrameAngleIsIndependentOfPathHeadingInRateMode) {
  VirtualStructureParams p;
  p.path_rate = Sinusoid::Constant(0.2);  // curved path
  p.frame_mode = FrameMode::kRate;        // Omega = 0: pure translation (Fig. 8)
  VirtualStructure vs(p, Start());
  for (int k = 0; k < 10000; ++k) vs.Step(1e-3);
  EXPECT_NEAR(vs.state().frame_angle, 0.0, 1e-15);
  EXPECT_NEAR(vs.state().path_heading, kPi / 2 + 2.0, 1e-9);
}

TEST(VirtualStructureTest, RiddenPathTurnsAtTheSourcesRate) {
  // A realtime surveillance leader: the path profile says psi' = 0.2, the target reports
  // 0.5 rad/s, growing by 0.1 rad/s^2. VL1's acceleration and the published rates are the
  // target's, and the structure turns as it does until the next sample.
  VirtualStructureParams p;
  p.path_rate = Sinusoid::Constant(0.2);
  p.frame_mode = FrameMode::kRate;
  VirtualStructure vs(p, Start());
  vs.RidePath({3.0, 4.0}, 0.3, 10.0, 0.5, 0.1);
  const LeaderSnapshot s = vs.Snapshot();
  EXPECT_EQ(s.path_rate, 0.5);
  EXPECT_EQ(s.path_accel, 0.1);
  EXPECT_NEAR((s.leaders.vl1.a - 10.0 * 0.5 * HeadingPerp(0.3)).norm(), 0.0, 1e-15);
  for (int k = 0; k < 100; ++k) vs.Step(0.01);
  EXPECT_NEAR(vs.state().path_heading, 0.3 + 0.5 * 1.0 + 0.5 * 0.1 * 1.0, 1e-12);
  EXPECT_NEAR(vs.Snapshot().path_rate, 0.6, 1e-12);
  EXPECT_THROW(vs.RidePath({0, 0}, 0, 1, std::nan(""), 0), std::invalid_argument);
}

TEST(VirtualStructureTest, RejectsInfeasibleParameters) {
  VirtualStructureParams p = ChapterTwo();
  p.vl2_speed = 0.5;  // slower than VL1
  EXPECT_THROW(VirtualStructure(p, Start()), std::invalid_argument);
  p = ChapterTwo();
  p.vl2_distance = 0;
  EXPECT_THROW(VirtualStructure(p, Start()), std::invalid_argument);
  p = ChapterTwo();
  p.path_rate.amplitude = std::nan("");
  EXPECT_THROW(VirtualStructure(p, Start()), std::invalid_argument);
}

}  // namespace
}  // namespace swarm

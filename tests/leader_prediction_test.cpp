#include "agent/control/leader_prediction.h"

#include <gtest/gtest.h>

#include <algorithm>

#include "leader/structure/virtual_structure.h"

namespace swarm {
namespace {

LeaderMotion MotionOf(const LeaderSnapshot& s) {
  LeaderMotion m;
  m.leaders = Leaders3DFromSnapshot(s);
  m.path_heading = s.vs.path_heading;
  m.path_rate = s.path_rate;
  m.path_accel = s.path_accel;
  m.speed = s.vs.speed;
  m.speed_rate = s.speed_rate;
  m.speed_accel = s.speed_accel;
  m.frame_angle = s.vs.frame_angle;
  m.frame_rate = s.frame_rate;
  m.frame_accel = s.frame_accel;
  m.frame_jerk = s.frame_jerk;
  m.climb_jerk = s.vertical.z_dddot;
  return m;
}

// The same leaders, p + v tau + a tau^2 / 2 at constant acceleration (what realtime agents
// did before): the reference the prediction has to beat.
VirtualLeaders3D TaylorLeaders(const VirtualLeaders3D& l, double tau) {
  const auto move = [tau](const PointKinematics3D& k) {
    return PointKinematics3D{k.p + tau * k.v + 0.5 * tau * tau * k.a, k.v + tau * k.a, k.a};
  };
  return {move(l.vl1), move(l.vl2)};
}

struct Deviation {
  double p = 0.0, v = 0.0, a = 0.0;
};

Deviation Between(const VirtualLeaders3D& x, const VirtualLeaders3D& y) {
  Deviation d;
  for (auto member : {&VirtualLeaders3D::vl1, &VirtualLeaders3D::vl2}) {
    d.p = std::max(d.p, ((x.*member).p - (y.*member).p).norm());
    d.v = std::max(d.v, ((x.*member).v - (y.*member).v).norm());
    d.a = std::max(d.a, ((x.*member).a - (y.*member).a).norm());
  }
  return d;
}

// Predicts the leaders tau after a point 20 s into the motion and compares them with the
// structure itself stepped there (RK4 at 0.1 ms, far below the prediction's error).
void ExpectPredictionFollowsTheStructure(const VirtualStructureParams& params) {
  VirtualStructure vs(params, ChapterTwoLeaderStart());
  for (int k = 0; k < 2000; ++k) vs.Step(0.01);
  const LeaderSnapshot at_sample = vs.Snapshot();
  const LeaderMotion motion = MotionOf(at_sample);
  EXPECT_EQ(Between(PredictLeaders(motion, 0.0), Leaders3DFromSnapshot(at_sample)).p, 0.0);
  for (double tau : {0.01, 0.05, 0.1, -0.05}) {
    VirtualStructure ahead = vs;
    const int steps = static_cast<int>(std::lround(std::abs(tau) / 1e-4));
    for (int k = 0; k < steps; ++k) ahead.Step(tau > 0 ? 1e-4 : -1e-4);
    const VirtualLeaders3D truth = Leaders3DFromSnapshot(ahead.Snapshot());
    const Deviation predicted = Between(PredictLeaders(motion, tau), truth);
    const Deviation taylor = Between(TaylorLeaders(motion.leaders, tau), truth);
    SCOPED_TRACE(tau);
    // What is left are the profiles' third derivatives (Omega''' up to 1.4e-3 rad/s^4
    // here: d_v Omega''' tau^2 / 2 = 1.7e-5 m/s^2 in VL2's acceleration at 50 ms).
    const double scale = std::max(1.0, std::abs(tau) / 0.05);
    EXPECT_LT(predicted.p, 5e-9 * std::pow(scale, 4));
    EXPECT_LT(predicted.v, 5e-7 * std::pow(scale, 3));
    EXPECT_LT(predicted.a, 3e-5 * std::pow(scale, 2));
    // The constant-acceleration series is off by the jerk times tau in its acceleration
    // (2e-3 m/s^2 at 50 ms for the rotating frame): 70 to 1000 times worse.
    EXPECT_LT(predicted.a * 50.0, taylor.a);
    EXPECT_LT(predicted.p * 50.0, taylor.p);
  }
}

TEST(LeaderPredictionTest, FollowsTheStructureInEveryFrameMode) {
  VirtualStructureParams p = ChapterTwoLeaderParams();  // VL2 at constant speed
  ExpectPredictionFollowsTheStructure(p);
  p.speed_rate = {0.0, 0.05, 0.2, 0.0};
  p.climb_rate = {0.5, 0.2, 0.3, 0.1};  // both leaders climbing (3D runs)
  ExpectPredictionFollowsTheStructure(p);
  p.frame_mode = FrameMode::kRate;
  p.frame_rate = {0.1, 0.05, 0.3, 0.0};
  ExpectPredictionFollowsTheStructure(p);
  p.frame_mode = FrameMode::kFollowPath;
  ExpectPredictionFollowsTheStructure(p);
}

TEST(LeaderPredictionTest, ExactOnACircleAtConstantRates) {
  // The 30-gon's leaders: a path turning at 0.02 rad/s, the frame at 0.02 rad/s.
  VirtualStructureParams p;
  p.path_rate = Sinusoid::Constant(0.02);
  p.frame_mode = FrameMode::kRate;
  p.frame_rate = Sinusoid::Constant(0.02);
  VirtualStructureState start;
  start.speed = 1.5;
  VirtualStructure vs(p, start);
  const LeaderMotion motion = MotionOf(vs.Snapshot());
  // psi(t) = 0.02 t, r_VS(t) = (v / psi') (sin psi, 1 - cos psi).
  const double tau = 0.3;
  const double psi = 0.02 * tau;
  const VirtualLeaders3D l = PredictLeaders(motion, tau);
  EXPECT_NEAR(l.vl1.p.x(), 75.0 * std::sin(psi), 1e-13);
  EXPECT_NEAR(l.vl1.p.y(), 75.0 * (1.0 - std::cos(psi)), 1e-13);
  EXPECT_NEAR(l.vl2.p.x(), 75.0 * std::sin(psi) + 10.0 * std::cos(psi), 1e-13);
  EXPECT_NEAR(l.vl2.a.y(), 1.5 * 0.02 * std::cos(psi) - 10.0 * 0.02 * 0.02 * std::sin(psi), 1e-15);
}

}  // namespace
}  // namespace swarm

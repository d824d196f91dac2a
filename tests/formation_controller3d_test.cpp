#include "agent/control/formation_controller3d.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>

#include "agent/control/geometry.h"
#include "agent/control/robust_redesign3d.h"
#include "agent/control/unicycle3d.h"

namespace swarm {
namespace {

// ---------------------------------------------------------------------------------------
// Helpers

// A[omega, tau, u]^T = r'' written out row by row as math.md section 3 prints it, so the
// tests check the library against the document rather than against itself.
Eigen::Matrix3d MathMdInputMatrix(const Unicycle3DState& s) {
  const double st = std::sin(s.theta), ct = std::cos(s.theta);
  const double sp = std::sin(s.phi), cp = std::cos(s.phi);
  const double v = s.v;
  Eigen::Matrix3d a;
  a << -v * st * cp, -v * ct * sp, ct * cp,  //
      v * ct * cp, -v * st * sp, st * cp,    //
      0.0, v * cp, sp;
  return a;
}

Eigen::Vector3d InputVector(const Unicycle3DInput& in) { return {in.omega, in.tau, in.u}; }

Unicycle3DState Add(const Unicycle3DState& a, const Unicycle3DState& k, double h) {
  return {a.x + h * k.x,         a.y + h * k.y,     a.z + h * k.z,
          a.theta + h * k.theta, a.phi + h * k.phi, a.v + h * k.v};
}

// One scalar signal c0 + c1 t + c2 t^2 + amp sin(freq t + phase) with exact derivatives.
struct Wave {
  double c0 = 0, c1 = 0, c2 = 0, amp = 0, freq = 0, phase = 0;
  double At(double t) const { return c0 + c1 * t + c2 * t * t + amp * std::sin(freq * t + phase); }
  double D1(double t) const { return c1 + 2 * c2 * t + amp * freq * std::cos(freq * t + phase); }
  double D2(double t) const { return 2 * c2 - amp * freq * freq * std::sin(freq * t + phase); }
};

struct Wave3 {
  Wave x, y, z;
  PointKinematics3D At(double t) const {
    return {{x.At(t), y.At(t), z.At(t)}, {x.D1(t), y.D1(t), z.D1(t)}, {x.D2(t), y.D2(t), z.D2(t)}};
  }
};

// A leader pair that translates, climbs, accelerates, turns at a varying rate, and whose
// VL2 moves vertically relative to VL1 (which must not tilt frame B).
struct WavyLeaders {
  Wave3 vl1{{5, 1.5, 0.05, 3, 0.4, 0.2}, {-3, 0.7, -0.02, 4, 0.3, 1.0}, {10, 0.5, 0.01, 2, 0.5, 0}};
  Wave3 q{{8, 0, 0, 3, 0.7, 0.5}, {1, 0.4, 0, 5, 0.35, -0.3}, {0, 0, 0, 2, 0.9, 0.1}};
  VirtualLeaders3D At(double t) const {
    const PointKinematics3D p1 = vl1.At(t);
    const PointKinematics3D dq = q.At(t);
    return {p1, {p1.p + dq.p, p1.v + dq.v, p1.a + dq.a}};
  }
};

// The scenario of the closed-loop tests: VL1 flies a climbing circle of radius 40 m at
// 2 m/s horizontally and 0.5 m/s vertically; VL2 = VL1 + 10 h(heading), so frame B turns
// at 0.05 rad/s.
VirtualLeaders3D HelixLeaders(double t) {
  const double radius = 40.0, speed = 2.0, climb = 0.5, d_v = 10.0;
  const double w = speed / radius;
  const double a = w * t;
  const double heading = a + kPi / 2;
  VirtualLeaders3D l;
  l.vl1.p = {radius * std::cos(a), radius * std::sin(a), 5.0 + climb * t};
  l.vl1.v = {-speed * std::sin(a), speed * std::cos(a), climb};
  l.vl1.a = {-speed * w * std::cos(a), -speed * w * std::sin(a), 0.0};
  const Eigen::Vector3d h(std::cos(heading), std::sin(heading), 0.0);
  const Eigen::Vector3d hp(-std::sin(heading), std::cos(heading), 0.0);
  l.vl2.p = l.vl1.p + d_v * h;
  l.vl2.v = l.vl1.v + d_v * w * hp;
  l.vl2.a = l.vl1.a - d_v * w * w * h;
  return l;
}

LeaderGeometry3D HelixGeometry(double t) { return ComputeLeaderGeometry3D(HelixLeaders(t)); }

// A state at r*(0) + e0 whose velocity is r*'(0) + e0_dot (so the initial error is known).
Unicycle3DState StateWithError(const PointKinematics3D& ref, const Eigen::Vector3d& e0,
                               const Eigen::Vector3d& e0_dot) {
  const Eigen::Vector3d p = ref.p + e0;
  const Eigen::Vector3d vel = ref.v + e0_dot;
  Unicycle3DState s;
  s.x = p.x();
  s.y = p.y();
  s.z = p.z();
  s.v = vel.norm();
  s.theta = std::atan2(vel.y(), vel.x());
  s.phi = std::asin(vel.z() / s.v);
  return s;
}

struct ClosedLoopTrace {
  Eigen::Vector3d e0 = Eigen::Vector3d::Zero(), e0_dot = Eigen::Vector3d::Zero();
  Eigen::Vector3d max_dev = Eigen::Vector3d::Zero();  ///< per axis |E - E_analytic|
  double final_pos_err = 0.0;
  bool regular = true;  ///< mode was fl throughout
};

// One agent against the helix leaders, compared per axis with ClosedLoopError3D. With
// `continuous_feedback` the law is evaluated at every RK4 stage (leaders at the stage
// time), which integrates the continuous-time closed loop to O(dt^4) and so checks the law
// itself; otherwise the input is held over each step, as in the simulator.
ClosedLoopTrace TraceHelix(const ControllerOptions3D& options, const Eigen::Vector3d& slot_b,
                           const Eigen::Vector3d& e0, const Eigen::Vector3d& e0_dot, double dt,
                           double duration, bool continuous_feedback) {
  const FormationController3D controller(options);
  const ControllerState3D state = FormationController3D::Start(slot_b);
  Unicycle3DState s = StateWithError(SlotReference3D(HelixGeometry(0.0), slot_b), e0, e0_dot);
  ClosedLoopTrace tr;
  auto law = [&](const Unicycle3DState& at, double t) {
    const ControlOutput3D out = controller.Compute(state, at, HelixGeometry(t));
    if (out.mode != ControlMode3D::kFeedbackLinearization) tr.regular = false;
    return out;
  };
  const long steps = std::lround(duration / dt);
  for (long n = 0; n <= steps; ++n) {
    const double t = static_cast<double>(n) * dt;
    const ControlOutput3D out = law(s, t);
    if (n == 0) {
      tr.e0 = out.E;
      tr.e0_dot = out.E_dot;
    }
    const Eigen::Vector3d expected = ClosedLoopError3D(options.gains, tr.e0, tr.e0_dot, t);
    tr.max_dev = tr.max_dev.cwiseMax((out.E - expected).cwiseAbs());
    tr.final_pos_err = out.pos_err;
    if (n == steps) break;
    if (continuous_feedback) {
      const Unicycle3DState k1 = Unicycle3DDerivative(s, out.input);
      const Unicycle3DState s2 = Add(s, k1, dt / 2);
      const Unicycle3DState k2 = Unicycle3DDerivative(s2, law(s2, t + dt / 2).input);
      const Unicycle3DState s3 = Add(s, k2, dt / 2);
      const Unicycle3DState k3 = Unicycle3DDerivative(s3, law(s3, t + dt / 2).input);
      const Unicycle3DState s4 = Add(s, k3, dt);
      const Unicycle3DState k4 = Unicycle3DDerivative(s4, law(s4, t + dt).input);
      s = Add(Add(Add(Add(s, k1, dt / 6), k2, dt / 3), k3, dt / 3), k4, dt / 6);
    } else {
      s = StepUnicycle3DRk4(s, out.input, dt);
    }
  }
  return tr;
}

// ---------------------------------------------------------------------------------------
// The model

TEST(Unicycle3DTest, StraightClimbGainsAltitudeAtVSinPhi) {
  const Unicycle3DState s0{1.0, -2.0, 3.0, 0.3, 0.4, 2.5};
  Unicycle3DState s = s0;
  const double dt = 0.01;
  for (int n = 0; n < 1000; ++n) s = StepUnicycle3DRk4(s, {}, dt);
  const double t = 10.0;
  EXPECT_NEAR(s.z, 3.0 + 2.5 * std::sin(0.4) * t, 1e-9);
  EXPECT_NEAR(s.x, 1.0 + 2.5 * std::cos(0.3) * std::cos(0.4) * t, 1e-9);
  EXPECT_NEAR(s.y, -2.0 + 2.5 * std::sin(0.3) * std::cos(0.4) * t, 1e-9);
  EXPECT_EQ(s.theta, s0.theta);
  EXPECT_EQ(s.phi, s0.phi);
  EXPECT_EQ(s.v, s0.v);
}

TEST(Unicycle3DTest, DerivativeIsEquationTwoTen) {
  const Unicycle3DState s{0, 0, 0, 2.0, -0.7, 3.0};
  const Unicycle3DState d = Unicycle3DDerivative(s, {0.1, -0.2, 0.3});
  EXPECT_DOUBLE_EQ(d.x, 3.0 * std::cos(2.0) * std::cos(-0.7));
  EXPECT_DOUBLE_EQ(d.y, 3.0 * std::sin(2.0) * std::cos(-0.7));
  EXPECT_DOUBLE_EQ(d.z, 3.0 * std::sin(-0.7));
  EXPECT_EQ(d.theta, 0.1);
  EXPECT_EQ(d.phi, -0.2);
  EXPECT_EQ(d.v, 0.3);
}

TEST(Unicycle3DTest, Rk4AgreesWithFineEulerAndWithTextbookRk4) {
  const Unicycle3DState s0{0.5, 1.0, -1.0, 0.2, 0.1, 1.5};
  const Unicycle3DInput in{0.4, -0.3, 0.6};
  const double duration = 2.0;
  // Fine forward Euler: first order, error ~ 1e-6 at h = 1e-6.
  Unicycle3DState euler = s0;
  const int fine_steps = 2000000;
  const double h = duration / fine_steps;
  for (int n = 0; n < fine_steps; ++n) euler = Add(euler, Unicycle3DDerivative(euler, in), h);
  Unicycle3DState rk4 = s0;
  Unicycle3DState textbook = s0;
  const double dt = 0.05;
  for (int n = 0; n < 40; ++n) {
    rk4 = StepUnicycle3DRk4(rk4, in, dt);
    const Unicycle3DState k1 = Unicycle3DDerivative(textbook, in);
    const Unicycle3DState k2 = Unicycle3DDerivative(Add(textbook, k1, dt / 2), in);
    const Unicycle3DState k3 = Unicycle3DDerivative(Add(textbook, k2, dt / 2), in);
    const Unicycle3DState k4 = Unicycle3DDerivative(Add(textbook, k3, dt), in);
    textbook = Add(Add(Add(Add(textbook, k1, dt / 6), k2, dt / 3), k3, dt / 3), k4, dt / 6);
  }
  EXPECT_NEAR(rk4.x, euler.x, 1e-5);
  EXPECT_NEAR(rk4.y, euler.y, 1e-5);
  EXPECT_NEAR(rk4.z, euler.z, 1e-5);
  EXPECT_NEAR(rk4.theta, s0.theta + in.omega * duration, 1e-12);
  EXPECT_NEAR(rk4.phi, s0.phi + in.tau * duration, 1e-12);
  EXPECT_NEAR(rk4.v, s0.v + in.u * duration, 1e-12);
  EXPECT_NEAR(rk4.x, textbook.x, 1e-12);
  EXPECT_NEAR(rk4.y, textbook.y, 1e-12);
  EXPECT_NEAR(rk4.z, textbook.z, 1e-12);
}

TEST(Unicycle3DTest, Rk4IsFourthOrder) {
  const Unicycle3DState s0{0, 0, 0, -1.0, 0.3, 4.0};
  const Unicycle3DInput in{1.2, 0.8, -0.5};
  auto run = [&](double dt) {
    Unicycle3DState s = s0;
    const long steps = std::lround(1.0 / dt);
    for (long n = 0; n < steps; ++n) s = StepUnicycle3DRk4(s, in, dt);
    return s.Position();
  };
  const Eigen::Vector3d reference = run(1e-4);
  const double coarse = (run(0.1) - reference).norm();
  const double fine = (run(0.05) - reference).norm();
  EXPECT_GT(coarse / fine, 14.0);
  EXPECT_LT(coarse / fine, 18.0);
}

TEST(Unicycle3DTest, InputMatrixIsMathMdAndMatchesDifferentiatedDynamics) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> angle(-kPi, kPi), speed(-5.0, 5.0), rate(-2.0, 2.0);
  for (int i = 0; i < 200; ++i) {
    const Unicycle3DState s{0, 0, 0, angle(rng), 0.5 * angle(rng), speed(rng)};
    const Unicycle3DInput in{rate(rng), rate(rng), rate(rng)};
    const Eigen::Matrix3d a = Unicycle3DInputMatrix(s);
    EXPECT_LT((a - MathMdInputMatrix(s)).norm(), 1e-14);
    EXPECT_NEAR(a.determinant(), s.v * s.v * std::cos(s.phi), 1e-12 * (1 + s.v * s.v));
    // r'' from the dynamics: the velocity at theta +- omega h, phi +- tau h, v +- u h.
    const double h = 1e-5;
    const Eigen::Vector3d r_ddot = (Unicycle3DVelocity(Add(s, Unicycle3DDerivative(s, in), h)) -
                                    Unicycle3DVelocity(Add(s, Unicycle3DDerivative(s, in), -h))) /
                                   (2 * h);
    EXPECT_LT((a * InputVector(in) - r_ddot).norm(), 1e-7) << "sample " << i;
    // The frame is orthonormal and right-handed in the order (e_th, e_ph, e_v).
    const Unicycle3DFrame f = ComputeUnicycle3DFrame(s);
    EXPECT_LT((f.e_th.cross(f.e_ph) - f.e_v).norm(), 1e-14);
    EXPECT_NEAR(f.e_v.norm(), 1.0, 1e-14);
    EXPECT_NEAR(f.e_ph.norm(), 1.0, 1e-14);
    EXPECT_NEAR(f.e_th.norm(), 1.0, 1e-14);
  }
}

// ---------------------------------------------------------------------------------------
// The reference

TEST(LeaderGeometry3DTest, YawRatesMatchFiniteDifferences) {
  const WavyLeaders leaders;
  const double h = 1e-4;
  for (double t = 0.0; t < 20.0; t += 1.3) {
    const LeaderGeometry3D g = ComputeLeaderGeometry3D(leaders.At(t));
    const LeaderGeometry3D gm = ComputeLeaderGeometry3D(leaders.At(t - h));
    const LeaderGeometry3D gp = ComputeLeaderGeometry3D(leaders.At(t + h));
    ASSERT_TRUE(g.valid && gm.valid && gp.valid);
    EXPECT_NEAR(g.phi_v_dot, WrapAngle(gp.phi_v - gm.phi_v) / (2 * h), 1e-6) << "t " << t;
    EXPECT_NEAR(g.phi_v_ddot, (gp.phi_v_dot - gm.phi_v_dot) / (2 * h), 1e-6) << "t " << t;
  }
}

TEST(LeaderGeometry3DTest, SlotReferenceDerivativesMatchFiniteDifferences) {
  const WavyLeaders leaders;
  const Eigen::Vector3d slot_b(-6.0, 9.0, 4.0);
  const double h = 1e-4;
  double max_turn_rate = 0.0;
  for (double t = 0.0; t < 20.0; t += 0.7) {
    const PointKinematics3D r = SlotReference3D(ComputeLeaderGeometry3D(leaders.At(t)), slot_b);
    const PointKinematics3D rm =
        SlotReference3D(ComputeLeaderGeometry3D(leaders.At(t - h)), slot_b);
    const PointKinematics3D rp =
        SlotReference3D(ComputeLeaderGeometry3D(leaders.At(t + h)), slot_b);
    EXPECT_LT((r.v - (rp.p - rm.p) / (2 * h)).norm(), 1e-6) << "t " << t;
    EXPECT_LT((r.a - (rp.v - rm.v) / (2 * h)).norm(), 1e-6) << "t " << t;
    EXPECT_LT((r.a - (rp.p - 2 * r.p + rm.p) / (h * h)).norm(), 1e-3) << "t " << t;
    max_turn_rate =
        std::max(max_turn_rate, std::abs(ComputeLeaderGeometry3D(leaders.At(t)).phi_v_dot));
  }
  EXPECT_GT(max_turn_rate, 0.1) << "premise: the leader pair must turn";
}

TEST(LeaderGeometry3DTest, SlotIsRotatedByYawOnlyAndKeepsItsAltitudeOffset) {
  VirtualLeaders3D l;
  l.vl1.p = {1, 2, 3};
  l.vl2.p = {1, 12, 50};  // VL2 due north of VL1 and far above it: phi_v = pi/2, no tilt
  const LeaderGeometry3D g = ComputeLeaderGeometry3D(l);
  ASSERT_TRUE(g.valid);
  EXPECT_NEAR(g.phi_v, kPi / 2, 1e-15);
  const PointKinematics3D r = SlotReference3D(g, {4, 1, -2});
  EXPECT_LT((r.p - Eigen::Vector3d(1 - 1, 2 + 4, 3 - 2)).norm(), 1e-14);
}

TEST(LeaderGeometry3DTest, LeadersStackedVerticallyAreInvalid) {
  VirtualLeaders3D l;
  l.vl1.p = {1, 2, 3};
  l.vl2.p = {1, 2, 13};
  const LeaderGeometry3D g = ComputeLeaderGeometry3D(l);
  EXPECT_FALSE(g.valid);
  EXPECT_THROW(SlotReference3D(g, {1, 0, 0}), std::invalid_argument);
}

// ---------------------------------------------------------------------------------------
// The law

TEST(FormationController3DTest, InverseIsExactForRandomStates) {
  std::mt19937 rng(2024);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  const WavyLeaders leaders;
  ControllerOptions3D options;
  options.gains.j = {0.5, 0.9, 0.3};
  options.gains.k = {0.4, 0.2, 1.1};
  int checked = 0;
  for (int i = 0; i < 500; ++i) {
    const Eigen::Vector3d slot_b = 10.0 * Eigen::Vector3d(unit(rng), unit(rng), unit(rng));
    const FormationController3D controller(options);
    const ControllerState3D state = FormationController3D::Start(slot_b);
    const LeaderGeometry3D g = ComputeLeaderGeometry3D(leaders.At(10.0 + 10.0 * unit(rng)));
    Unicycle3DState s{30 * unit(rng),  30 * unit(rng),  30 * unit(rng),
                      kPi * unit(rng), 1.5 * unit(rng), 5.0 * unit(rng)};
    if (std::abs(s.v) < 0.05) s.v = 0.05;
    const ControlOutput3D out = controller.Compute(state, s, g);
    ASSERT_EQ(out.mode, ControlMode3D::kFeedbackLinearization) << "sample " << i;
    // Slow samples (down to 0.05 m/s) 30 m off may ask for rates beyond the soft bound
    // near the singularity (RatesAreBoundedAndContinuousAcrossTheThresholds): reported.
    if (out.saturated) continue;
    // Errors and nu recomputed here from the definitions.
    const PointKinematics3D ref = SlotReference3D(g, slot_b);
    const Eigen::Vector3d e = s.Position() - ref.p;
    const Eigen::Vector3d r_dot(s.v * std::cos(s.theta) * std::cos(s.phi),
                                s.v * std::sin(s.theta) * std::cos(s.phi), s.v * std::sin(s.phi));
    const Eigen::Vector3d e_dot = r_dot - ref.v;
    EXPECT_LT((out.E - e).norm(), 1e-12);
    EXPECT_LT((out.E_dot - e_dot).norm(), 1e-12);
    EXPECT_DOUBLE_EQ(out.pos_err, e.norm());
    Eigen::Vector3d nu;
    for (int axis = 0; axis < 3; ++axis) {
      const double j = options.gains.j[axis], k = options.gains.k[axis];
      nu[axis] = -(j + k) * e_dot[axis] - j * k * e[axis];
    }
    const Eigen::Matrix3d a = MathMdInputMatrix(s);
    EXPECT_NEAR(a.determinant(), s.v * s.v * std::cos(s.phi), 1e-12 * (1 + s.v * s.v));
    const Eigen::Vector3d wanted = ref.a + nu;
    EXPECT_LT((a * InputVector(out.input) - wanted).norm(), 1e-9 * (1.0 + wanted.norm()))
        << "sample " << i;
    ++checked;
  }
  EXPECT_GE(checked, 450);  // 484 of the 500: the others slower than ~0.2 m/s and far off
}

TEST(FormationController3DTest, ErrorFollowsDesignedDynamicsOnAClimbingTurn) {
  const ControllerOptions3D options;
  const Eigen::Vector3d slot_b(-5.0, 8.0, 3.0);
  const Eigen::Vector3d e0(2.0, -1.5, 1.0), e0_dot(0.5, 0.4, -0.3);
  const ClosedLoopTrace tr = TraceHelix(options, slot_b, e0, e0_dot, 1e-3, 30.0, true);
  ASSERT_TRUE(tr.regular);
  ASSERT_LT((tr.e0 - e0).norm(), 1e-9);
  ASSERT_LT((tr.e0_dot - e0_dot).norm(), 1e-9);
  const double scale = e0.cwiseAbs().maxCoeff();
  for (int axis = 0; axis < 3; ++axis) {
    EXPECT_LT(tr.max_dev[axis], 1e-9 * scale) << "axis " << axis;
  }
}

TEST(FormationController3DTest, DistinctGainsPerAxisAreHonoured) {
  ControllerOptions3D options;
  options.gains.j = {0.9, 0.6, 0.5};
  options.gains.k = {0.3, 1.1, 0.5};  // the z axis has a repeated pole
  const Eigen::Vector3d e0(-3.0, 2.0, -1.0), e0_dot(-0.2, 0.1, 0.6);
  const ClosedLoopTrace tr =
      TraceHelix(options, Eigen::Vector3d(6.0, -4.0, -2.0), e0, e0_dot, 1e-3, 20.0, true);
  ASSERT_TRUE(tr.regular);
  const double scale = e0.cwiseAbs().maxCoeff();
  for (int axis = 0; axis < 3; ++axis) {
    EXPECT_LT(tr.max_dev[axis], 1e-9 * scale) << "axis " << axis;
  }
}

// The simulator holds the input over each step: the deviation from the designed dynamics
// is then a first-order discretisation effect, small at dt = 1e-3, and the agent still
// converges onto its slot.
TEST(FormationController3DTest, HeldInputClosedLoopTracksAndConverges) {
  const ControllerOptions3D options;
  const Eigen::Vector3d slot_b(-5.0, 8.0, 3.0);
  const Eigen::Vector3d e0(2.0, -1.5, 1.0), e0_dot(0.5, 0.4, -0.3);
  const ClosedLoopTrace fine = TraceHelix(options, slot_b, e0, e0_dot, 1e-3, 80.0, false);
  ASSERT_TRUE(fine.regular);
  const double scale = e0.cwiseAbs().maxCoeff();
  for (int axis = 0; axis < 3; ++axis) {
    EXPECT_LT(fine.max_dev[axis], 1e-3 * scale) << "axis " << axis;
  }
  EXPECT_LT(fine.final_pos_err, 1e-4);
  const ClosedLoopTrace coarse = TraceHelix(options, slot_b, e0, e0_dot, 2e-3, 30.0, false);
  ASSERT_TRUE(coarse.regular);
  const double ratio = coarse.max_dev.maxCoeff() / fine.max_dev.maxCoeff();
  EXPECT_GT(ratio, 1.8);
  EXPECT_LT(ratio, 2.2);
}

// The law designed for the hold (math.md 8.7), sampled at dt and held as the simulator
// does: the error at the ticks against ClosedLoopError3D, from the first tick on (the law
// starts at an entry, so the designed solution starts from the measured errors).
struct HeldTrace {
  Eigen::Vector3d max_dev = Eigen::Vector3d::Zero();
  double final_pos_err = 0.0;
  bool regular = true;
};

HeldTrace TraceHelixHeldLaw(const ControllerOptions3D& options, const Eigen::Vector3d& slot_b,
                            const Eigen::Vector3d& e0, const Eigen::Vector3d& e0_dot, double dt,
                            double duration) {
  const FormationController3D controller(options);
  ControllerState3D state = FormationController3D::Start(slot_b);
  Unicycle3DState s = StateWithError(SlotReference3D(HelixGeometry(0.0), slot_b), e0, e0_dot);
  HeldTrace tr;
  Eigen::Vector3d first = Eigen::Vector3d::Zero(), first_dot = Eigen::Vector3d::Zero();
  const long steps = std::lround(duration / dt);
  for (long n = 0; n <= steps; ++n) {
    const double t = static_cast<double>(n) * dt;
    const ControlOutput3D out = controller.Compute(state, s, HelixGeometry(t), {t, dt}, &state);
    if (out.mode != ControlMode3D::kFeedbackLinearization || out.saturated) tr.regular = false;
    if (n == 0) {
      first = out.E;
      first_dot = out.E_dot;
    }
    const Eigen::Vector3d expected = ClosedLoopError3D(options.gains, first, first_dot, t);
    tr.max_dev = tr.max_dev.cwiseMax((out.E - expected).cwiseAbs());
    tr.final_pos_err = out.pos_err;
    s = StepUnicycle3DRk4(s, out.input, dt);
  }
  return tr;
}

TEST(FormationController3DHoldTest, SampledErrorFollowsTheDesignedDynamicsAtTheTicks) {
  ControllerOptions3D options;
  options.gains.j = {0.9, 0.6, 0.5};
  options.gains.k = {0.3, 1.1, 0.5};          // the z axis has a repeated pole
  ASSERT_EQ(options.law, ControlLaw::kHold);  // the default
  const Eigen::Vector3d slot_b(-5.0, 8.0, 3.0);
  const Eigen::Vector3d e0(2.0, -1.5, 1.0), e0_dot(0.5, 0.4, -0.3);
  const double scale = e0.cwiseAbs().maxCoeff();
  const HeldTrace hold = TraceHelixHeldLaw(options, slot_b, e0, e0_dot, 0.01, 40.0);
  ASSERT_TRUE(hold.regular);
  ControllerOptions3D continuous = options;
  continuous.law = ControlLaw::kContinuous;
  const HeldTrace held = TraceHelixHeldLaw(continuous, slot_b, e0, e0_dot, 0.01, 40.0);
  ASSERT_TRUE(held.regular);
  std::printf(
      "3D hold law at dt = 0.01 s: max |E - analytic| per axis %.3g %.3g %.3g m "
      "(eq. 2.16 held: %.3g %.3g %.3g m)\n",
      hold.max_dev.x(), hold.max_dev.y(), hold.max_dev.z(), held.max_dev.x(), held.max_dev.y(),
      held.max_dev.z());
  for (int axis = 0; axis < 3; ++axis) {
    EXPECT_LT(hold.max_dev[axis], 1e-6 * scale) << "axis " << axis;
    EXPECT_LT(hold.max_dev[axis], held.max_dev[axis] / 100.0) << "axis " << axis;
  }
}

// Held over dt = 0.05 s (20 Hz, no sub-steps) the designed law still tracks the analytic
// solution closely, orders of magnitude closer than eq. 2.16 held. (At the end both are on
// the slot: on the helix's steady turn a held input is the exact motion.)
TEST(FormationController3DHoldTest, AtTwentyHertzTheDesignedLawStaysOnTheDesign) {
  const ControllerOptions3D options;
  ControllerOptions3D continuous = options;
  continuous.law = ControlLaw::kContinuous;
  const Eigen::Vector3d slot_b(-5.0, 8.0, 3.0);
  const Eigen::Vector3d e0(2.0, -1.5, 1.0), e0_dot(0.5, 0.4, -0.3);
  const HeldTrace hold = TraceHelixHeldLaw(options, slot_b, e0, e0_dot, 0.05, 60.0);
  const HeldTrace held = TraceHelixHeldLaw(continuous, slot_b, e0, e0_dot, 0.05, 60.0);
  ASSERT_TRUE(hold.regular);
  std::printf("3D at dt = 0.05 s: max |E - analytic| %.3g m (hold law), %.3g m (eq. 2.16 held)\n",
              hold.max_dev.maxCoeff(), held.max_dev.maxCoeff());
  // 6.1e-6 m measured; 1.9e-5 m without the correction on the prediction (math.md 8.5).
  EXPECT_LT(hold.max_dev.maxCoeff(), 5e-6 * e0.cwiseAbs().maxCoeff());
  EXPECT_LT(hold.max_dev.maxCoeff(), held.max_dev.maxCoeff() / 100.0);
  EXPECT_LT(hold.final_pos_err, 1e-6);
}

// Without a hold (dt = 0) or with law continuous the law is eq. 2.16 bit for bit, and the
// continuous law keeps no memory of the hold.
TEST(FormationController3DHoldTest, ContinuousLawAndNoHoldAreEquationTwoSixteen) {
  ControllerOptions3D continuous;
  continuous.law = ControlLaw::kContinuous;
  const FormationController3D with_hold_law{ControllerOptions3D{}};
  const FormationController3D without(continuous);
  const Eigen::Vector3d slot_b(4, -6, 3);
  const ControllerState3D start = FormationController3D::Start(slot_b);
  const Unicycle3DState z =
      StateWithError(SlotReference3D(HelixGeometry(1.0), slot_b), {1, 2, -1}, {0.2, 0.1, 0.3});
  const ControlOutput3D a = with_hold_law.Compute(start, z, HelixGeometry(1.0));
  ControllerState3D next;
  const ControlOutput3D b = without.Compute(start, z, HelixGeometry(1.0), {1.0, 0.01}, &next);
  const ControlOutput3D c = with_hold_law.Compute(start, z, HelixGeometry(1.0), {1.0, 0.01}, &next);
  EXPECT_EQ(InputVector(a.input), InputVector(b.input));
  EXPECT_NE(InputVector(a.input), InputVector(c.input));  // premise: the designed law differs
  EXPECT_LT((InputVector(a.input) - InputVector(c.input)).norm(), 0.05);  // by O(dt)
  EXPECT_EQ(next.hold.vl1.count, 1);  // the hold law remembers the leader sample
  ControllerState3D after_continuous;
  static_cast<void>(without.Compute(start, z, HelixGeometry(1.0), {1.0, 0.01}, &after_continuous));
  EXPECT_EQ(after_continuous.hold.vl1.count, 0);
  // A reshape keeps the leader history and makes the next step an entry.
  const ControllerState3D reslotted = FormationController3D::Reslot(next, {1, 1, 1});
  EXPECT_EQ(reslotted.hold.vl1.count, 1);
  EXPECT_TRUE(std::isnan(reslotted.hold.designed_until));
  EXPECT_EQ(reslotted.slot_b, Eigen::Vector3d(1, 1, 1));
  EXPECT_THROW(FormationController3D::Reslot(next, {std::nan(""), 0, 0}), std::invalid_argument);
}

TEST(ClosedLoopError3DTest, SolvesTheErrorEquation) {
  FormationGains3D gains;
  gains.j = {0.5, 0.9, 0.7};
  gains.k = {0.4, 0.2, 0.7};
  const Eigen::Vector3d e0(1.0, -2.0, 3.0), e0_dot(-0.5, 0.25, 1.0);
  EXPECT_LT((ClosedLoopError3D(gains, e0, e0_dot, 0.0) - e0).norm(), 1e-14);
  const double h = 1e-4;
  const Eigen::Vector3d d0 =
      (ClosedLoopError3D(gains, e0, e0_dot, h) - ClosedLoopError3D(gains, e0, e0_dot, -h)) /
      (2 * h);
  EXPECT_LT((d0 - e0_dot).norm(), 1e-7);
  for (double t = 0.5; t < 10.0; t += 1.5) {
    const Eigen::Vector3d e = ClosedLoopError3D(gains, e0, e0_dot, t);
    const Eigen::Vector3d ep = ClosedLoopError3D(gains, e0, e0_dot, t + h);
    const Eigen::Vector3d em = ClosedLoopError3D(gains, e0, e0_dot, t - h);
    const Eigen::Vector3d e_dot = (ep - em) / (2 * h);
    const Eigen::Vector3d e_ddot = (ep - 2 * e + em) / (h * h);
    const Eigen::Vector3d residual = e_ddot + (gains.j + gains.k).cwiseProduct(e_dot) +
                                     gains.j.cwiseProduct(gains.k).cwiseProduct(e);
    EXPECT_LT(residual.norm(), 1e-5) << "t " << t;
  }
}

// ---------------------------------------------------------------------------------------
// The robust term (robust_redesign3d.h, math.md 5.3)

// In the regular mode the law with the term is the nominal law plus du of the tick's errors
// and input matrix, so E'' = nu + A du: the realised acceleration differs from the nominal
// one by exactly A du. In every fallback the term is not added (the derivation needs the
// linearization), and with it disabled the law is the nominal one bit for bit.
LeaderGeometry3D StaticLeaders();  // below, with the singularities

TEST(FormationController3DTest, RobustTermIsAddedInTheRegularModeOnly) {
  ControllerOptions3D nominal_options;
  nominal_options.gains.j = {0.8, 1.2, 0.5};
  nominal_options.gains.k = {0.6, 0.3, 2.0};
  ControllerOptions3D robust_options = nominal_options;
  robust_options.robust = {true, 0.3, 0.2, 0.1};
  ControllerOptions3D disabled_options = robust_options;
  disabled_options.robust.enabled = false;
  const FormationController3D nominal(nominal_options);
  const FormationController3D robust(robust_options);
  const FormationController3D disabled(disabled_options);
  const Eigen::Vector3d slot_b(4, -6, 3);
  const ControllerState3D state = FormationController3D::Start(slot_b);
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int regular = 0, acted = 0;
  for (int n = 0; n < 300; ++n) {
    const double t = 10.0 * (u(rng) + 1.0);
    const LeaderGeometry3D leaders = HelixGeometry(t);
    const double scale = std::pow(10.0, 2.0 * u(rng) - 1.5);
    const Unicycle3DState z = StateWithError(SlotReference3D(leaders, slot_b),
                                             scale * Eigen::Vector3d(u(rng), u(rng), u(rng)),
                                             scale * Eigen::Vector3d(u(rng), u(rng), u(rng)));
    const ControlOutput3D a = nominal.Compute(state, z, leaders);
    const ControlOutput3D b = robust.Compute(state, z, leaders);
    const ControlOutput3D c = disabled.Compute(state, z, leaders);
    ASSERT_EQ(c.input.omega, a.input.omega);
    ASSERT_EQ(c.input.tau, a.input.tau);
    ASSERT_EQ(c.input.u, a.input.u);
    ASSERT_EQ(InputVector(c.robust), Eigen::Vector3d::Zero());
    ASSERT_EQ(a.mode, ControlMode3D::kFeedbackLinearization) << "premise: a regular state";
    ASSERT_FALSE(b.saturated) << "premise: the soft bound does not act";
    ++regular;
    const RobustTerm3D term = ComputeRobustTerm3D(robust_options.gains, robust_options.robust, a.E,
                                                  a.E_dot, Unicycle3DInputMatrix(z));
    ASSERT_LT((InputVector(b.robust) - InputVector(term.du)).norm(), 1e-12);
    ASSERT_LT((InputVector(b.input) - InputVector(a.input) - InputVector(term.du)).norm(), 1e-9);
    const Eigen::Matrix3d m = MathMdInputMatrix(z);
    ASSERT_LT(
        (m * InputVector(b.input) - m * InputVector(a.input) - m * InputVector(term.du)).norm(),
        1e-9);
    if (InputVector(term.du).norm() > 1e-3) ++acted;
  }
  EXPECT_EQ(regular, 300);
  EXPECT_GT(acted, 100) << "premise: the term is not negligible";

  // The fallbacks: low speed, climb singular, no leaders.
  const LeaderGeometry3D leaders = StaticLeaders();
  for (const Unicycle3DState& z : {Unicycle3DState{30, -40, 0, 0.5, 0.2, 1e-3},
                                   Unicycle3DState{3, 4, 5, 1.0, kPi / 2 - 1e-3, 2.0}}) {
    const ControlOutput3D a = nominal.Compute(state, z, leaders);
    const ControlOutput3D b = robust.Compute(state, z, leaders);
    EXPECT_NE(b.mode, ControlMode3D::kFeedbackLinearization);
    EXPECT_EQ(InputVector(b.robust), Eigen::Vector3d::Zero());
    EXPECT_EQ(InputVector(b.input), InputVector(a.input));
  }
  const Unicycle3DState z{3, 4, 5, 1.0, 0.1, 2.0};
  const ControlOutput3D b = robust.Compute(state, z, LeaderGeometry3D{});
  EXPECT_EQ(b.mode, ControlMode3D::kNoLeaders);
  EXPECT_EQ(InputVector(b.robust), Eigen::Vector3d::Zero());
  EXPECT_EQ(InputVector(b.input), InputVector(nominal.Compute(state, z, LeaderGeometry3D{}).input));
}

// ---------------------------------------------------------------------------------------
// Singularities

LeaderGeometry3D StaticLeaders() {
  VirtualLeaders3D l;
  l.vl1.p = {0, 0, 10};
  l.vl2.p = {10, 0, 10};
  l.vl1.v = l.vl2.v = {1.0, 0.0, 0.2};
  return ComputeLeaderGeometry3D(l);
}

TEST(FormationController3DTest, ZeroSpeedIsReportedAndBounded) {
  const ControllerOptions3D options;
  const FormationController3D controller(options);
  const ControllerState3D state = FormationController3D::Start({-5, 5, 2});
  for (const double v : {0.0, -0.0, 1e-3, -1e-3, 9e-3}) {
    const ControlOutput3D out =
        controller.Compute(state, {30, -40, 0, 0.5, 0.2, v}, StaticLeaders());
    EXPECT_EQ(out.mode, ControlMode3D::kLowSpeed) << "v " << v;
    EXPECT_TRUE(std::isfinite(out.input.omega) && std::isfinite(out.input.tau) &&
                std::isfinite(out.input.u));
    EXPECT_LE(std::abs(out.input.omega), options.fallback_rate_max);
    EXPECT_LE(std::abs(out.input.tau), options.fallback_rate_max);
    EXPECT_LE(std::abs(out.input.u), options.fallback_accel_max);
    // The agent is 50 m from its slot: the rates saturate at the fallback bound.
    EXPECT_EQ(std::max(std::abs(out.input.omega), std::abs(out.input.tau)),
              options.fallback_rate_max);
  }
}

TEST(FormationController3DTest, VerticalClimbIsReportedAndLevelsOff) {
  const ControllerOptions3D options;
  const FormationController3D controller(options);
  const ControllerState3D state = FormationController3D::Start({-5, 5, 2});
  for (const double v : {0.0, 3.0, -2.0}) {
    for (const double phi : {kPi / 2, -kPi / 2, kPi / 2 - 1e-3, 2.0, -kPi}) {
      const ControlOutput3D out =
          controller.Compute(state, {3, 4, 5, 1.0, phi, v}, StaticLeaders());
      EXPECT_EQ(out.mode, ControlMode3D::kClimbSingular) << "v " << v << " phi " << phi;
      EXPECT_EQ(out.input.omega, 0.0);
      ASSERT_TRUE(std::isfinite(out.input.tau) && std::isfinite(out.input.u));
      EXPECT_LE(std::abs(out.input.tau), options.fallback_rate_max);
      EXPECT_LE(std::abs(out.input.u), options.fallback_accel_max);
      // tau turns phi back towards level flight.
      EXPECT_LT(out.input.tau * WrapAngle(phi), 0.0) << "v " << v << " phi " << phi;
    }
  }
}

TEST(FormationController3DTest, NearSingularStatesNeverGiveNaN) {
  const ControllerOptions3D options;
  const FormationController3D controller(options);
  const ControllerState3D state = FormationController3D::Start({4, -3, 1});
  const LeaderGeometry3D g = StaticLeaders();
  for (const double v : {0.0, -0.0, 1e-300, 1e-12, 0.00999, 0.01, 0.0101, -0.01, 1.0}) {
    for (const double phi : {0.0, kPi / 2, -kPi / 2, std::acos(0.01), std::acos(0.0099),
                             std::acos(0.0101), kPi / 2 + 1e-12, kPi}) {
      const ControlOutput3D out = controller.Compute(state, {1, 2, 3, -0.4, phi, v}, g);
      ASSERT_TRUE(std::isfinite(out.input.omega) && std::isfinite(out.input.tau) &&
                  std::isfinite(out.input.u) && out.E.allFinite() && out.E_dot.allFinite())
          << "v " << v << " phi " << phi;
      if (out.mode != ControlMode3D::kFeedbackLinearization) {
        EXPECT_LE(std::abs(out.input.omega), options.fallback_rate_max);
        EXPECT_LE(std::abs(out.input.tau), options.fallback_rate_max);
        EXPECT_LE(std::abs(out.input.u), options.fallback_accel_max);
      }
      const bool climb_singular = std::cos(phi) < options.singular_cos;
      const bool slow = std::abs(v) < options.singular_speed;
      const ControlMode3D expected = climb_singular ? ControlMode3D::kClimbSingular
                                     : slow         ? ControlMode3D::kLowSpeed
                                                    : ControlMode3D::kFeedbackLinearization;
      EXPECT_EQ(out.mode, expected) << "v " << v << " phi " << phi;
    }
  }
}

// Issue #13: the rates just outside the thresholds used to jump from the fallback's bound
// (2 rad/s) to yaw / (v cos(phi)), about 1e4 rad/s. Now they are bounded by rate_max times
// the squared margin to the nearer threshold and change continuously across both.
TEST(FormationController3DTest, RatesAreBoundedAndContinuousAcrossTheThresholds) {
  const ControllerOptions3D options;
  const FormationController3D controller(options);
  const ControllerState3D state = FormationController3D::Start({-5, 5, 2});
  const LeaderGeometry3D g = StaticLeaders();
  const double rate_max = options.fallback_rate_max;
  const auto check_sweep = [&](auto state_at, int steps, const char* what) {
    Unicycle3DInput previous{};
    for (int k = 0; k <= steps; ++k) {
      const Unicycle3DState z = state_at(k);
      const ControlOutput3D out = controller.Compute(state, z, g);
      const double speed_margin = std::abs(z.v) / options.singular_speed;
      const double climb_margin = std::cos(z.phi) / options.singular_cos;
      const double near = std::max(1.0, std::min(speed_margin, climb_margin));
      ASSERT_LE(std::abs(out.input.omega), rate_max * near * near) << what << " k " << k;
      ASSERT_LE(std::abs(out.input.tau), rate_max * std::max(1.0, speed_margin * speed_margin))
          << what << " k " << k;
      if (k > 0) {
        // 1e-6 of a threshold per step: no jump (the old law jumped by 1e4 rad/s).
        ASSERT_LT(std::abs(out.input.omega - previous.omega), 0.05) << what << " k " << k;
        ASSERT_LT(std::abs(out.input.tau - previous.tau), 0.05) << what << " k " << k;
        ASSERT_LT(std::abs(out.input.u - previous.u), 0.05) << what << " k " << k;
      }
      previous = out.input;
    }
  };
  // Speed through the low-speed threshold (0.01 m/s), level, 50 m from the slot.
  check_sweep([](int k) { return Unicycle3DState{30, -40, 0, 0.5, 0.2, 0.005 + 1e-8 * k}; },
              1'000'000, "speed");
  // Pitch through the climb threshold (cos(phi) = 0.01) at 3 m/s.
  check_sweep([](int k) { return Unicycle3DState{3, 4, 5, 1.0, std::acos(0.025 - 2e-8 * k), 3.0}; },
              1'000'000, "climb");
  // Away from both the law is eq. (2.16) untouched: the same input as without the bounds.
  const Unicycle3DState regular{30, -40, 0, 0.5, 0.2, 2.0};
  const ControlOutput3D out = controller.Compute(state, regular, g);
  EXPECT_EQ(out.mode, ControlMode3D::kFeedbackLinearization);
  const Unicycle3DFrame f = ComputeUnicycle3DFrame(regular);
  const Eigen::Vector3d a = f.e_v * out.input.u + f.e_ph * (out.input.tau * regular.v) +
                            f.e_th * (out.input.omega * regular.v * std::cos(regular.phi));
  const PointKinematics3D ref = SlotReference3D(g, {-5, 5, 2});
  const FormationGains3D& gains = options.gains;
  const Eigen::Vector3d nu = -(gains.j + gains.k).cwiseProduct(out.E_dot) -
                             gains.j.cwiseProduct(gains.k).cwiseProduct(out.E);
  EXPECT_LT((a - (ref.a + nu)).norm(), 1e-12);
}

TEST(FormationController3DTest, SoftBoundIsTheIdentityBelowHalfAndBoundedAbove) {
  EXPECT_EQ(SoftBound(0.9, 2.0), 0.9);
  EXPECT_EQ(SoftBound(-1.0, 2.0), -1.0);
  EXPECT_GT(SoftBound(1.5, 2.0), 1.0);
  EXPECT_LT(SoftBound(1.5, 2.0), 1.5);
  EXPECT_LE(SoftBound(1e9, 2.0), 2.0);
  EXPECT_GE(SoftBound(-1e9, 2.0), -2.0);
  // Continuously differentiable at the knee: slope 1 on both sides.
  const double h = 1e-7;
  EXPECT_NEAR((SoftBound(1.0 + h, 2.0) - SoftBound(1.0, 2.0)) / h, 1.0, 1e-6);
}

TEST(FormationController3DTest, MissingLeadersAreReportedAndBrake) {
  const ControllerOptions3D options;
  const FormationController3D controller(options);
  const ControllerState3D state = FormationController3D::Start({4, -3, 1});
  const ControlOutput3D out = controller.Compute(state, {5, 5, 5, 0.0, 0.3, 2.0},
                                                 ComputeLeaderGeometry3D(VirtualLeaders3D{}));
  EXPECT_EQ(out.mode, ControlMode3D::kNoLeaders);
  EXPECT_EQ(out.input.omega, 0.0);
  EXPECT_EQ(out.input.tau, 0.0);
  EXPECT_DOUBLE_EQ(out.input.u, -options.fallback_brake_gain * 2.0);
}

// From rest and pointing straight up the agent levels off, speeds up, hands over to the
// feedback linearization and reaches its slot.
TEST(FormationController3DTest, AgentFromRestPointingUpRecoversAndReachesItsSlot) {
  const ControllerOptions3D options;
  const Eigen::Vector3d slot_b(-5.0, 8.0, 3.0);
  const FormationController3D controller(options);
  const ControllerState3D state = FormationController3D::Start(slot_b);
  const PointKinematics3D ref0 = SlotReference3D(HelixGeometry(0.0), slot_b);
  Unicycle3DState s{ref0.p.x() + 3, ref0.p.y() - 2, ref0.p.z(), 0.0, kPi / 2, 0.0};
  const double dt = 1e-3;
  bool saw_climb = false, saw_low_speed = false;
  ControlOutput3D out;
  for (int n = 0; n <= 120000; ++n) {
    out = controller.Compute(state, s, HelixGeometry(n * dt));
    saw_climb = saw_climb || out.mode == ControlMode3D::kClimbSingular;
    saw_low_speed = saw_low_speed || out.mode == ControlMode3D::kLowSpeed;
    ASSERT_TRUE(std::isfinite(out.input.omega) && std::isfinite(out.input.tau) &&
                std::isfinite(out.input.u))
        << "n " << n;
    s = StepUnicycle3DRk4(s, out.input, dt);
  }
  EXPECT_TRUE(saw_climb);
  EXPECT_TRUE(saw_low_speed);
  EXPECT_EQ(out.mode, ControlMode3D::kFeedbackLinearization);
  EXPECT_LT(out.pos_err, 1e-6);
}

// ---------------------------------------------------------------------------------------
// Limits

TEST(InputLimits3DTest, OutputsAreClampedAndSaturationIsReported) {
  ControllerOptions3D options;
  options.limits.omega_max = 0.1;
  options.limits.tau_max = 0.1;
  options.limits.u_max = 0.5;
  const FormationController3D controller(options);
  const ControllerState3D state = FormationController3D::Start({0, 20, 10});
  // Far from the slot, flying the wrong way: every channel wants more than allowed.
  const ControlOutput3D out =
      controller.Compute(state, {80, -60, -30, 2.5, 0.3, 4.0}, StaticLeaders());
  EXPECT_EQ(out.mode, ControlMode3D::kFeedbackLinearization);
  EXPECT_TRUE(out.saturated);
  EXPECT_EQ(std::abs(out.input.omega), 0.1);
  EXPECT_EQ(std::abs(out.input.tau), 0.1);
  EXPECT_EQ(std::abs(out.input.u), 0.5);
  // With no limits the same call is not saturated.
  const FormationController3D free_controller(ControllerOptions3D{});
  EXPECT_FALSE(
      free_controller.Compute(state, {80, -60, -30, 2.5, 0.3, 4.0}, StaticLeaders()).saturated);
}

TEST(InputLimits3DTest, AgentStartingAtRestNeverCommandsBeyondTheLimits) {
  ControllerOptions3D options;
  options.limits.omega_max = 0.5;
  options.limits.tau_max = 0.3;
  options.limits.u_max = 1.0;
  options.limits.v_min = 0.0;
  options.limits.v_max = 4.0;
  const Eigen::Vector3d slot_b(-5.0, 8.0, 3.0);
  const FormationController3D controller(options);
  const ControllerState3D state = FormationController3D::Start(slot_b);
  const PointKinematics3D ref0 = SlotReference3D(HelixGeometry(0.0), slot_b);
  Unicycle3DState s{ref0.p.x() - 15, ref0.p.y() + 10, ref0.p.z() - 5, 1.0, 0.0, 0.0};
  const double dt = 1e-3;
  bool saw_saturation = false;
  ControlOutput3D out;
  for (int n = 0; n <= 150000; ++n) {
    out = controller.Compute(state, s, HelixGeometry(n * dt));
    ASSERT_TRUE(std::isfinite(out.input.omega) && std::isfinite(out.input.tau) &&
                std::isfinite(out.input.u));
    ASSERT_LE(std::abs(out.input.omega), 0.5) << "n " << n;
    ASSERT_LE(std::abs(out.input.tau), 0.3) << "n " << n;
    ASSERT_LE(std::abs(out.input.u), 1.0) << "n " << n;
    saw_saturation = saw_saturation || out.saturated;
    s = StepUnicycle3DRk4(s, out.input, dt);
    ASSERT_GE(s.v, -1e-12) << "n " << n;
    ASSERT_LE(s.v, 4.0 + 1e-9) << "n " << n;
  }
  EXPECT_TRUE(saw_saturation);
  EXPECT_LT(out.pos_err, 1e-6) << "the limits leave room to reach the slot";
}

TEST(InputLimits3DTest, UnlimitedByDefault) { EXPECT_TRUE(InputLimits3D{}.Unlimited()); }

// ---------------------------------------------------------------------------------------
// Validation and names

// Expects the constructor or Start to throw std::invalid_argument whose message contains `needle`.
void ExpectRejected(const ControllerOptions3D& options, const Eigen::Vector3d& slot_b,
                    const std::string& needle) {
  try {
    const FormationController3D controller(options);
    static_cast<void>(FormationController3D::Start(slot_b));
    ADD_FAILURE() << "accepted; expected a message containing '" << needle << "'";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

TEST(FormationController3DTest, DefaultOptionsAreValid) {
  EXPECT_NO_THROW(FormationController3D{ControllerOptions3D{}});
  EXPECT_NO_THROW(FormationController3D::Start({1, 2, 3}));
}

TEST(FormationController3DTest, RejectsInvalidOptionsWithAMessageNamingTheKey) {
  const Eigen::Vector3d b(1, 0, 0);
  ControllerOptions3D o;
  o.gains.j[1] = -1;
  ExpectRejected(o, b, "ControllerOptions3D.gains.j[1] = -1");
  o = {};
  o.gains.k[2] = std::nan("");
  ExpectRejected(o, b, "ControllerOptions3D.gains.k[2] = nan: must be finite and > 0");
  o = {};
  o.gains.k[0] = 0.0;
  ExpectRejected(o, b, "gains.k[0]");
  o = {};
  o.singular_speed = 0.0;
  ExpectRejected(o, b, "singular_speed");
  o = {};
  o.singular_cos = 1.0;
  ExpectRejected(o, b, "singular_cos = 1.000000: must be < 1");
  o = {};
  o.fallback_rate_max = std::numeric_limits<double>::infinity();
  ExpectRejected(o, b, "fallback_rate_max");
  o = {};
  o.fallback_accel_max = -1;
  ExpectRejected(o, b, "fallback_accel_max");
  o = {};
  o.climb_recovery_gain = 0;
  ExpectRejected(o, b, "climb_recovery_gain");
  o = {};
  o.fallback_brake_gain = 0;
  ExpectRejected(o, b, "fallback_brake_gain");
  o = {};
  o.limits.omega_max = 0;
  ExpectRejected(o, b, "limits.omega_max = 0.000000: must be > 0 (or unlimited)");
  o = {};
  o.limits.tau_max = std::nan("");
  ExpectRejected(o, b, "limits.tau_max");
  o = {};
  o.limits.u_max = -2;
  ExpectRejected(o, b, "limits.u_max");
  o = {};
  o.limits.speed_limit_gain = 0;
  ExpectRejected(o, b, "limits.speed_limit_gain");
  o = {};
  o.limits.v_min = 3;
  o.limits.v_max = 2;
  ExpectRejected(o, b, "v_min (3.000000) must be below v_max (2.000000)");
  o = {};
  o.robust = {true, -0.1, 0.0, 0.1};
  ExpectRejected(o, b, "ControllerOptions3D.robust.rho = -0.100000: must be finite and >= 0");
  o.robust = {true, 0.3, 1.0, 0.1};
  ExpectRejected(o, b, "ControllerOptions3D.robust.k = 1.000000: must be in [0, 1)");
  o.robust = {true, 0.3, 0.0, 0.0};
  ExpectRejected(o, b, "ControllerOptions3D.robust.epsilon = 0.000000: must be finite and > 0");
  o.robust = {false, -0.1, 1.0, 0.0};  // not checked while the term is off
  EXPECT_NO_THROW(FormationController3D{o});
  ExpectRejected(ControllerOptions3D{}, {1, std::nan(""), 0}, "slot_b");
  EXPECT_THROW(FormationController3D::Start({std::numeric_limits<double>::infinity(), 0, 0}),
               std::invalid_argument);
  EXPECT_EQ(FormationController3D::Start(b).slot_b, b);
}

TEST(FormationController3DTest, ModeNamesAndValuesRoundTrip) {
  EXPECT_EQ(ControlMode3DName(ControlMode3D::kFeedbackLinearization), "fl");
  EXPECT_EQ(ControlMode3DName(ControlMode3D::kLowSpeed), "low_speed");
  EXPECT_EQ(ControlMode3DName(ControlMode3D::kClimbSingular), "climb_singular");
  EXPECT_EQ(ControlMode3DName(ControlMode3D::kNoLeaders), "no_leaders");
  for (std::uint8_t v = 0; v <= 3; ++v) {
    const auto mode = ControlMode3DFromValue(v);
    ASSERT_TRUE(mode.has_value());
    EXPECT_EQ(static_cast<std::uint8_t>(*mode), v);
    EXPECT_EQ(ControlMode3DFromName(ControlMode3DName(*mode)), mode);
  }
  EXPECT_FALSE(ControlMode3DFromValue(4).has_value());
  EXPECT_FALSE(ControlMode3DFromName("polar").has_value());
}

}  // namespace
}  // namespace swarm

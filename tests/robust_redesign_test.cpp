// The Lyapunov redesign (agent/control/robust_redesign.h) and the input disturbances it faces
// (agent/control/input_disturbance.h): the algebra of the term and its derived bound. The
// disturbed Table I runs with and without it are tests/robust_run_test.cpp.

#include "agent/control/robust_redesign.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "agent/control/formation_controller.h"
#include "agent/control/input_disturbance.h"

namespace swarm {
namespace {

TEST(ChannelLyapunovMatrixTest, SolvesTheLyapunovEquation) {
  for (const ChannelGains g : {ChannelGains{0.5, 0.4}, ChannelGains{3.0, 0.2}}) {
    Eigen::Matrix2d h;
    h << 0.0, 1.0, -g.gamma * g.lambda, -(g.gamma + g.lambda);
    const Eigen::Matrix2d p = ChannelLyapunovMatrix(g);
    const Eigen::Matrix2d residual = h.transpose() * p + p * h + Eigen::Matrix2d::Identity();
    EXPECT_LT(residual.norm(), 1e-12);
    EXPECT_GT(p.determinant(), 0.0);
    EXPECT_GT(p(0, 0), 0.0);
  }
}

// Errors with the M entries of a plausible agent (rho ~ 10 m, v ~ 2 m/s).
FormationErrors SampleErrors(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  FormationErrors e;
  e.e_l = 5.0 * u(rng);
  e.e_l_dot = 5.0 * u(rng);
  e.e_theta = 0.3 * u(rng);
  e.e_theta_dot = 0.3 * u(rng);
  e.C = 40.0 * u(rng);
  e.B = 20.0 * u(rng);
  e.CC = 0.2 * u(rng);
  e.BB = 0.1 * u(rng);
  return e;
}

TEST(RobustTermTest, SaturatesOutsideTheLayerAndIsContinuousAtItsEdge) {
  FormationGains gains;
  RobustOptions o{true, 0.3, 0.25, 0.5, 1.0, 100.0};
  std::mt19937 rng(3);
  for (int i = 0; i < 1000; ++i) {
    const FormationErrors e = SampleErrors(rng);
    const RobustTerm t = ComputeRobustTerm(gains, o, e);
    const double du = std::hypot(t.du.omega, t.du.u);
    const double mu = t.mu.norm();
    EXPECT_EQ(t.in_boundary_layer, mu <= o.epsilon);
    if (mu > o.epsilon) {
      EXPECT_NEAR(du, o.rho / (1.0 - o.k), 1e-12);
    } else {
      EXPECT_NEAR(du, o.rho / (1.0 - o.k) * mu / o.epsilon, 1e-12);
    }
    // du opposes mu: it can only lower V.
    EXPECT_LE(t.mu.x() * t.du.omega + t.mu.y() * t.du.u, 0.0);
  }
  // Scaling the errors through the layer's edge gives no jump in du.
  FormationErrors e = SampleErrors(rng);
  const double mu1 = ComputeRobustTerm(gains, o, e).mu.norm();
  const double s = o.epsilon / mu1;
  FormationErrors below = e, above = e;
  for (FormationErrors* x : {&below, &above}) {
    const double f = x == &below ? s * (1.0 - 1e-9) : s * (1.0 + 1e-9);
    x->e_l *= f, x->e_l_dot *= f, x->e_theta *= f, x->e_theta_dot *= f;
  }
  const RobustTerm tb = ComputeRobustTerm(gains, o, below);
  const RobustTerm ta = ComputeRobustTerm(gains, o, above);
  EXPECT_TRUE(tb.in_boundary_layer);
  EXPECT_FALSE(ta.in_boundary_layer);
  EXPECT_NEAR(tb.du.omega, ta.du.omega, 1e-8);
  EXPECT_NEAR(tb.du.u, ta.du.u, 1e-8);
}

// The step of the derivation the bound rests on: for any admissible delta,
// |delta| <= rho + k |du|, mu^T (du + delta) <= rho epsilon / 4, and <= 0 outside the layer.
TEST(RobustTermTest, WorstCaseDisturbanceCannotRaiseVBeyondTheLayerTerm) {
  FormationGains gains;
  const RobustOptions o{true, 0.3, 0.4, 0.5, 1.0, 1000.0};
  std::mt19937 rng(11);
  double worst = -1e300;
  for (int i = 0; i < 20000; ++i) {
    FormationErrors e = SampleErrors(rng);
    const double scale = std::pow(10.0, std::uniform_real_distribution<double>(-4.0, 0.0)(rng));
    e.e_l *= scale, e.e_l_dot *= scale, e.e_theta *= scale, e.e_theta_dot *= scale;
    const RobustTerm t = ComputeRobustTerm(gains, o, e);
    const Eigen::Vector2d du(t.du.omega, t.du.u);
    // The worst delta is aligned with mu at the largest admissible norm.
    const double mu = t.mu.norm();
    if (mu == 0.0) continue;
    const Eigen::Vector2d delta = (o.rho + o.k * du.norm()) * t.mu / mu;
    const double rate = t.mu.dot(du + delta);
    worst = std::max(worst, rate);
    if (!t.in_boundary_layer) {
      EXPECT_LE(rate, 1e-12);
    }
    EXPECT_LE(rate, o.rho * o.epsilon / 4.0 + 1e-12);
  }
  // The bound is attained (|mu| = epsilon / 2 is sampled closely): the estimate is tight.
  EXPECT_GT(worst, 0.9 * o.rho * o.epsilon / 4.0);
}

TEST(RobustBoundTest, ShrinksWithEpsilonAndRhoAndWithTheChannelWeight) {
  FormationGains gains;
  const RobustOptions base{true, 0.3, 0.0, 10.0, 1.0, 1.0};
  const RobustBound b = RobustUltimateBound(gains, base);
  RobustOptions o = base;
  o.epsilon = 2.5;
  EXPECT_NEAR(RobustUltimateBound(gains, o).chi, b.chi / 2.0, 1e-12);  // sqrt(epsilon)
  o = base;
  o.weight_angle = 100.0;
  EXPECT_NEAR(RobustUltimateBound(gains, o).angle, b.angle / 10.0, 1e-12);  // 1/sqrt(q_t)
  EXPECT_NEAR(RobustUltimateBound(gains, o).distance, b.distance, 1e-12);
  // k does not enter the bound (it cancels in the layer), only the size of du.
  o = base;
  o.k = 0.5;
  EXPECT_DOUBLE_EQ(RobustUltimateBound(gains, o).chi, b.chi);
}

TEST(InputDisturbanceTest, BoundedDeterministicAndIndependentPerAgent) {
  InputDisturbance d;
  d.seed = 42;
  d.omega = {0.03, 0.02, 0.7, 0.0, 0.02, 0.5};
  d.u = {-0.1, 0.1, 0.3, 1.0, 0.05, 0.5};
  EXPECT_DOUBLE_EQ(d.omega.Bound(), 0.07);
  EXPECT_DOUBLE_EQ(d.NormBound(), std::hypot(0.07, 0.25));
  double mean_noise = 0.0;
  int differ = 0;
  const int n = 20000;
  for (int k = 0; k < n; ++k) {
    const double t = 0.05 * k;
    const UnicycleInput a = DisturbanceAt(d, 1, t);
    EXPECT_LE(std::abs(a.omega), d.omega.Bound());
    EXPECT_LE(std::abs(a.u), d.u.Bound());
    const UnicycleInput again = DisturbanceAt(d, 1, t);
    EXPECT_EQ(a.omega, again.omega);
    EXPECT_EQ(a.u, again.u);
    if (DisturbanceAt(d, 2, t).omega != a.omega) ++differ;
    mean_noise += a.omega - 0.03 - 0.02 * std::sin(0.7 * t);
  }
  mean_noise /= n;
  EXPECT_LT(std::abs(mean_noise), 0.02 * 0.05);  // zero mean (uniform in [-0.02, 0.02])
  EXPECT_GT(differ, n * 9 / 10);                 // agents draw independent noise
  // Held over random_period: the same value within one slot, a new one in the next.
  d.omega.amplitude = 0.0;
  EXPECT_EQ(DisturbanceAt(d, 3, 1.01).omega, DisturbanceAt(d, 3, 1.49).omega);
  EXPECT_NE(DisturbanceAt(d, 3, 1.49).omega, DisturbanceAt(d, 3, 1.51).omega);
}

// The 2D draws are the numbers they were before the 3D tau channel existed (printed from the
// library as it was then): 2D runs compared with earlier recordings stay byte-identical.
TEST(InputDisturbanceTest, TwoDDrawsAreTheNumbersTheyWereBeforeTheTauChannel) {
  InputDisturbance d;
  d.seed = 42;
  d.omega = {0.03, 0.02, 0.7, 0.0, 0.02, 0.5};
  d.u = {-0.1, 0.1, 0.3, 1.0, 0.05, 0.5};
  struct Pinned {
    int id;
    double t, omega, u;
  };
  for (const Pinned& p : {Pinned{1, 0.0, 0x1.434cfd07ca596p-6, 0x1.61dffb59653b6p-6},
                          Pinned{1, 13.3, 0x1.1554c79b4e6bfp-5, -0x1.4d595f14add58p-3},
                          Pinned{5, 0.75, 0x1.6e7a391bc53c3p-5, -0x1.8a8d8971162f4p-5}}) {
    const UnicycleInput a = DisturbanceAt(d, p.id, p.t);
    EXPECT_EQ(a.omega, p.omega) << p.id << " at " << p.t;
    EXPECT_EQ(a.u, p.u) << p.id << " at " << p.t;
  }
  EXPECT_EQ(d.NormBound(), 0x1.09d88a6b4b395p-2);
  d.tau = {0.01, 0.0, 0.0, 0.0, 0.3, 0.5};  // a 3D channel: no 2D draw moves
  EXPECT_EQ(DisturbanceAt(d, 1, 13.3).omega, 0x1.1554c79b4e6bfp-5);
  EXPECT_EQ(DisturbanceAt(d, 1, 13.3).u, -0x1.4d595f14add58p-3);
}

// The 3D plant's disturbance: the omega and u parts are the 2D draws bit for bit, tau is a
// channel of its own (bounded, seeded, independent of the others), and the norm bound
// counts all three.
TEST(InputDisturbanceTest, ThreeDAddsAnIndependentTauChannel) {
  InputDisturbance d;
  d.seed = 42;
  d.omega = {0.03, 0.02, 0.7, 0.0, 0.02, 0.5};
  d.u = {-0.1, 0.1, 0.3, 1.0, 0.05, 0.5};
  d.tau = {-0.02, 0.03, 0.5, 1.0, 0.04, 0.5};
  EXPECT_FALSE(d.Zero());
  EXPECT_DOUBLE_EQ(d.tau.Bound(), 0.09);
  EXPECT_NEAR(d.NormBound(), std::sqrt(0.07 * 0.07 + 0.09 * 0.09 + 0.25 * 0.25), 1e-15);
  int tau_differs_from_omega_noise = 0;
  const int n = 5000;
  for (int k = 0; k < n; ++k) {
    const double t = 0.05 * k;
    const Unicycle3DInput a = DisturbanceAt3D(d, 2, t);
    const UnicycleInput planar = DisturbanceAt(d, 2, t);
    ASSERT_EQ(a.omega, planar.omega);
    ASSERT_EQ(a.u, planar.u);
    ASSERT_LE(std::abs(a.tau), d.tau.Bound());
    const double tau_noise = a.tau + 0.02 - 0.03 * std::sin(0.5 * t + 1.0);
    const double omega_noise = a.omega - 0.03 - 0.02 * std::sin(0.7 * t);
    if (std::abs(tau_noise / 0.04 - omega_noise / 0.02) > 1e-6) ++tau_differs_from_omega_noise;
  }
  EXPECT_GT(tau_differs_from_omega_noise, n * 9 / 10);  // not the omega draw rescaled
  InputDisturbance only_tau;
  only_tau.tau.bias = 0.1;
  EXPECT_FALSE(only_tau.Zero());
  EXPECT_DOUBLE_EQ(only_tau.NormBound(), 0.1);
  EXPECT_EQ(DisturbanceAt3D(only_tau, 1, 3.0).tau, 0.1);
  EXPECT_EQ(DisturbanceAt3D(only_tau, 1, 3.0).omega, 0.0);
}

}  // namespace
}  // namespace swarm

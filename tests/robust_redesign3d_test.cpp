// The Lyapunov redesign for the 3D errors (agent/control/robust_redesign3d.h, docs/math.md
// section 5.3): the term's algebra against the error system assembled independently here
// (chi in R^6, H, P and Bm as full matrices), V' <= -|chi|^2 outside the boundary layer for
// admissible disturbances, continuity across the layer, and the derived ultimate bound.
// The disturbed 3D runs with and without the term are tests/robust_run_test.cpp.

#include "agent/control/robust_redesign3d.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <random>

#include "agent/control/formation_controller3d.h"
#include "agent/control/unicycle3d.h"

namespace swarm {
namespace {

using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;
using Matrix63 = Eigen::Matrix<double, 6, 3>;

// Distinct gains per axis, so an axis mixed up with another shows.
FormationGains3D Gains() {
  FormationGains3D g;
  g.j = {0.8, 1.2, 0.5};
  g.k = {0.6, 0.3, 2.0};
  return g;
}

// chi ordered by axis: (E_x, E_x', E_y, E_y', E_z, E_z').
Vector6d Chi(const Eigen::Vector3d& e, const Eigen::Vector3d& e_dot) {
  Vector6d chi;
  for (int i = 0; i < 3; ++i) chi.segment<2>(2 * i) << e[i], e_dot[i];
  return chi;
}

// The error system of math.md 5.3 written out: E_i'' = -(j_i + k_i) E_i' - j_i k_i E_i +
// A_i (du + delta).
Matrix6d H(const FormationGains3D& g) {
  Matrix6d h = Matrix6d::Zero();
  for (int i = 0; i < 3; ++i) {
    h.block<2, 2>(2 * i, 2 * i) << 0.0, 1.0, -g.j[i] * g.k[i], -(g.j[i] + g.k[i]);
  }
  return h;
}

Matrix63 Bm(const Eigen::Matrix3d& a) {
  Matrix63 b = Matrix63::Zero();
  for (int i = 0; i < 3; ++i) b.row(2 * i + 1) = a.row(i);
  return b;
}

// P of H^T P + P H = -I, solved as a linear system (not by the closed form under test).
Matrix6d SolveLyapunov(const Matrix6d& h) {
  const Matrix6d id = Matrix6d::Identity();
  Eigen::MatrixXd big(36, 36);
  // The linear map P -> H^T P + P H, column by column on the unit matrices (column-major).
  for (int c = 0; c < 36; ++c) {
    Matrix6d unit = Matrix6d::Zero();
    unit(c % 6, c / 6) = 1.0;
    const Matrix6d image = h.transpose() * unit + unit * h;
    big.col(c) = Eigen::Map<const Eigen::VectorXd>(image.data(), 36);
  }
  const Eigen::VectorXd rhs = Eigen::Map<const Eigen::VectorXd>((-id).eval().data(), 36);
  const Eigen::VectorXd p = big.fullPivLu().solve(rhs);
  return Eigen::Map<const Matrix6d>(p.data());
}

// A state of a plausible 3D agent: any heading, climb within +-1.2 rad, speed 0.5..4 m/s.
Unicycle3DState SampleState(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Unicycle3DState z;
  z.theta = 6.283 * u(rng) - 3.1416;
  z.phi = 2.4 * u(rng) - 1.2;
  z.v = 0.5 + 3.5 * u(rng);
  return z;
}

Eigen::Vector3d SampleVector(std::mt19937& rng, double scale) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  return scale * Eigen::Vector3d(u(rng), u(rng), u(rng));
}

Eigen::Vector3d InputVector(const Unicycle3DInput& in) { return {in.omega, in.tau, in.u}; }

TEST(RobustRedesign3DTest, AxisMatricesSolveTheLyapunovEquationOfTheStackedErrors) {
  const FormationGains3D g = Gains();
  const Matrix6d p = SolveLyapunov(H(g));
  for (int i = 0; i < 3; ++i) {
    const Eigen::Matrix2d pi = AxisLyapunovMatrix(g, i);
    EXPECT_LT((pi - p.block<2, 2>(2 * i, 2 * i)).norm(), 1e-10) << "axis " << i;
    EXPECT_GT(pi.determinant(), 0.0);
    EXPECT_GT(pi(0, 0), 0.0);
  }
  // Block diagonal: the axes do not couple through P.
  EXPECT_LT((p.block<2, 4>(0, 2).norm()), 1e-10);
  std::mt19937 rng(5);
  const Eigen::Vector3d e = SampleVector(rng, 3.0), e_dot = SampleVector(rng, 1.0);
  const Vector6d chi = Chi(e, e_dot);
  EXPECT_NEAR(RobustLyapunov3D(g, e, e_dot), chi.dot(p * chi), 1e-10);
}

TEST(RobustRedesign3DTest, MuIsTwiceBmTransposePChiInInputSpace) {
  const FormationGains3D g = Gains();
  const Matrix6d p = SolveLyapunov(H(g));
  const RobustOptions3D o{true, 0.3, 0.2, 0.1};
  std::mt19937 rng(7);
  for (int n = 0; n < 200; ++n) {
    const Unicycle3DState z = SampleState(rng);
    const Eigen::Matrix3d a = Unicycle3DInputMatrix(z);
    const Eigen::Vector3d e = SampleVector(rng, 5.0), e_dot = SampleVector(rng, 2.0);
    const RobustTerm3D t = ComputeRobustTerm3D(g, o, e, e_dot, a);
    const Eigen::Vector3d expected = 2.0 * Bm(a).transpose() * p * Chi(e, e_dot);
    ASSERT_LT((t.mu - expected).norm(), 1e-9 * (1.0 + expected.norm())) << n;
  }
}

TEST(RobustRedesign3DTest, SaturatesOutsideTheLayerIsLinearInsideAndContinuousAtItsEdge) {
  const FormationGains3D g = Gains();
  const RobustOptions3D o{true, 0.3, 0.25, 0.5};
  std::mt19937 rng(3);
  for (int n = 0; n < 2000; ++n) {
    const Unicycle3DState z = SampleState(rng);
    const double scale = std::pow(10.0, std::uniform_real_distribution<double>(-3.0, 0.5)(rng));
    const RobustTerm3D t = ComputeRobustTerm3D(g, o, SampleVector(rng, scale),
                                               SampleVector(rng, scale), Unicycle3DInputMatrix(z));
    const Eigen::Vector3d du = InputVector(t.du);
    const double mu = t.mu.norm();
    ASSERT_EQ(t.in_boundary_layer, mu <= o.epsilon);
    const double expected = o.rho / (1.0 - o.k) * std::min(mu / o.epsilon, 1.0);
    ASSERT_NEAR(du.norm(), expected, 1e-12);
    ASSERT_LE(t.mu.dot(du), 0.0);  // du opposes mu: it can only lower V
  }
  // Scaling the errors through the layer's edge gives no jump in du.
  const Unicycle3DState z = SampleState(rng);
  const Eigen::Matrix3d a = Unicycle3DInputMatrix(z);
  const Eigen::Vector3d e = SampleVector(rng, 1.0), e_dot = SampleVector(rng, 1.0);
  const double s = o.epsilon / ComputeRobustTerm3D(g, o, e, e_dot, a).mu.norm();
  const RobustTerm3D below =
      ComputeRobustTerm3D(g, o, s * (1 - 1e-9) * e, s * (1 - 1e-9) * e_dot, a);
  const RobustTerm3D above =
      ComputeRobustTerm3D(g, o, s * (1 + 1e-9) * e, s * (1 + 1e-9) * e_dot, a);
  EXPECT_TRUE(below.in_boundary_layer);
  EXPECT_FALSE(above.in_boundary_layer);
  EXPECT_LT((InputVector(below.du) - InputVector(above.du)).norm(), 1e-8);
  EXPECT_GT(InputVector(above.du).norm(), 0.99 * o.rho / (1.0 - o.k));  // premise: not tiny
}

// The step the bound rests on, in full: V' along chi' = H chi + Bm (du + delta), assembled
// here, is <= -|chi|^2 outside the layer and <= -|chi|^2 + rho epsilon / 4 inside, for
// disturbances sampled within |delta| <= rho + k |du| (the worst one, aligned with mu at the
// largest norm, among them).
TEST(RobustRedesign3DTest, LyapunovRateOutsideTheLayerIsAtMostMinusChiSquared) {
  const FormationGains3D g = Gains();
  const Matrix6d h = H(g);
  const Matrix6d p = SolveLyapunov(h);
  const RobustOptions3D o{true, 0.3, 0.4, 0.5};
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  int outside = 0, inside = 0;
  double worst_inside = -1e300;
  for (int n = 0; n < 20000; ++n) {
    const Unicycle3DState z = SampleState(rng);
    const Eigen::Matrix3d a = Unicycle3DInputMatrix(z);
    const double scale = std::pow(10.0, std::uniform_real_distribution<double>(-3.0, 0.5)(rng));
    const Eigen::Vector3d e = SampleVector(rng, scale), e_dot = SampleVector(rng, scale);
    const RobustTerm3D t = ComputeRobustTerm3D(g, o, e, e_dot, a);
    const Eigen::Vector3d du = InputVector(t.du);
    const double mu = t.mu.norm();
    if (mu == 0.0) continue;
    const double reach = o.rho + o.k * du.norm();
    // Half the draws the worst case, half a random admissible delta.
    Eigen::Vector3d delta = reach * t.mu / mu;
    if (n % 2 == 1) {
      const Eigen::Vector3d dir = SampleVector(rng, 1.0).normalized();
      delta = reach * unit(rng) * dir;
    }
    const Vector6d chi = Chi(e, e_dot);
    const Vector6d chi_dot = h * chi + Bm(a) * (du + delta);
    const double v_dot = 2.0 * chi.dot(p * chi_dot);
    const double tol = 1e-9 * (1.0 + chi.squaredNorm());
    if (!t.in_boundary_layer) {
      ++outside;
      ASSERT_LE(v_dot, -chi.squaredNorm() + tol) << n;
    } else {
      ++inside;
      const double excess = v_dot + chi.squaredNorm();
      ASSERT_LE(excess, o.rho * o.epsilon / 4.0 + tol) << n;
      worst_inside = std::max(worst_inside, excess);
    }
  }
  EXPECT_GT(outside, 2000);
  EXPECT_GT(inside, 2000);
  // The layer's term is attained (|mu| = epsilon / 2 is sampled closely): the bound is tight.
  EXPECT_GT(worst_inside, 0.9 * o.rho * o.epsilon / 4.0);
}

TEST(RobustRedesign3DTest, NoDisturbanceBoundNoTerm) {
  const FormationGains3D g = Gains();
  const RobustOptions3D o{true, 0.0, 0.0, 0.1};
  std::mt19937 rng(13);
  for (int n = 0; n < 100; ++n) {
    const Unicycle3DState z = SampleState(rng);
    const RobustTerm3D t = ComputeRobustTerm3D(g, o, SampleVector(rng, 2.0), SampleVector(rng, 2.0),
                                               Unicycle3DInputMatrix(z));
    ASSERT_EQ(t.du.omega, 0.0);
    ASSERT_EQ(t.du.tau, 0.0);
    ASSERT_EQ(t.du.u, 0.0);
  }
  EXPECT_EQ(RobustUltimateBound3D(g, o).position, 0.0);
}

// The bound's formulas: c* is the largest V on |chi|^2 <= rho epsilon / 4, and each bound
// is the largest of its quantity on V <= c* (sampled on the ellipsoid V = c*, attained).
TEST(RobustUltimateBound3DTest, IsTheLevelSetOfTheBallAndItsLargestErrors) {
  const FormationGains3D g = Gains();
  const RobustOptions3D o{true, 0.3, 0.0, 0.2};
  const RobustBound3D b = RobustUltimateBound3D(g, o);
  const Matrix6d p = SolveLyapunov(H(g));
  Eigen::SelfAdjointEigenSolver<Matrix6d> eig(p);
  EXPECT_NEAR(b.level, o.rho * o.epsilon / 4.0 * eig.eigenvalues().maxCoeff(), 1e-12);
  EXPECT_NEAR(b.chi, std::sqrt(b.level / eig.eigenvalues().minCoeff()), 1e-12);
  std::mt19937 rng(17);
  std::normal_distribution<double> normal;
  double max_e = 0.0, max_e_dot = 0.0, max_chi = 0.0;
  Eigen::Vector3d max_axis = Eigen::Vector3d::Zero();
  // x = sqrt(c*) P^-1/2 s, |s| = 1, lies on V = c*; the largest |E| is c* e^T P^-1 e at
  // s along P^-1/2 e, so also sample near the axes' extremes.
  const Matrix6d p_inv_sqrt = eig.operatorInverseSqrt();
  for (int n = 0; n < 200000; ++n) {
    Vector6d s;
    for (int i = 0; i < 6; ++i) s[i] = normal(rng);
    if (n % 4 == 0) s = p_inv_sqrt.col(2 * (n / 4 % 3)) + 0.05 * s;  // near each E_i extreme
    const Vector6d x = std::sqrt(b.level) * p_inv_sqrt * s.normalized();
    ASSERT_NEAR(x.dot(p * x), b.level, 1e-9 * b.level);
    const Eigen::Vector3d e(x(0), x(2), x(4)), e_dot(x(1), x(3), x(5));
    ASSERT_LE(e.norm(), b.position * (1 + 1e-12));
    ASSERT_LE(e_dot.norm(), b.velocity * (1 + 1e-12));
    ASSERT_LE(x.norm(), b.chi * (1 + 1e-12));
    for (int i = 0; i < 3; ++i) {
      ASSERT_LE(x.segment<2>(2 * i).norm(), b.axis[i] * (1 + 1e-12));
      max_axis[i] = std::max(max_axis[i], x.segment<2>(2 * i).norm());
    }
    max_e = std::max(max_e, e.norm());
    max_e_dot = std::max(max_e_dot, e_dot.norm());
    max_chi = std::max(max_chi, x.norm());
  }
  EXPECT_GT(max_e, 0.999 * b.position);  // attained: the bound is the level set's
  EXPECT_GT(max_chi, 0.95 * b.chi);
  // Per axis the bound uses all of c* on that axis; it is attained on the axis of the
  // largest lambda_max only if that axis also has the smallest lambda_min. Just below it:
  for (int i = 0; i < 3; ++i) EXPECT_GT(max_axis[i], 0.3 * b.axis[i]);
  // Scaling: every bound goes as sqrt(rho epsilon); k does not enter (it cancels).
  RobustOptions3D o4 = o;
  o4.epsilon = 4.0 * o.epsilon;
  EXPECT_NEAR(RobustUltimateBound3D(g, o4).position, 2.0 * b.position, 1e-12);
  o4 = o;
  o4.k = 0.5;
  EXPECT_DOUBLE_EQ(RobustUltimateBound3D(g, o4).position, b.position);
}

// The error system of math.md 5.3 integrated on its own (no plant): along a state whose A
// turns, climbs and changes speed, with the worst admissible disturbance (aligned with mu,
// the largest norm), the errors from 5 m end inside the derived bound, and without the
// term they do not.
TEST(RobustUltimateBound3DTest, TheWorstDisturbanceLeavesTheErrorsInsideTheBound) {
  const FormationGains3D g = Gains();
  const Matrix6d h = H(g);
  const RobustOptions3D o{true, 0.3, 0.0, 0.05};
  const RobustBound3D b = RobustUltimateBound3D(g, o);
  auto a_at = [](double t) {
    Unicycle3DState z;
    z.theta = 0.3 * t;
    z.phi = 0.6 * std::sin(0.2 * t);
    z.v = 2.0 + std::sin(0.1 * t);
    return Unicycle3DInputMatrix(z);
  };
  auto run = [&](bool robust) {
    Vector6d chi = Chi({5, -3, 2}, {1, 0, -1});
    const double dt = 1e-3;
    double worst_end = 0.0;
    for (int n = 0; n < 60000; ++n) {
      const double t = n * dt;
      auto rate = [&](const Vector6d& x, double at) {
        const Eigen::Matrix3d a = a_at(at);
        const Eigen::Vector3d e(x(0), x(2), x(4)), e_dot(x(1), x(3), x(5));
        const RobustTerm3D term = ComputeRobustTerm3D(g, o, e, e_dot, a);
        const Eigen::Vector3d du = robust ? InputVector(term.du) : Eigen::Vector3d::Zero();
        const double mu = term.mu.norm();
        // The worst delta pushes along +mu (raises V fastest); a constant one where mu = 0.
        const Eigen::Vector3d delta =
            mu > 0.0 ? Eigen::Vector3d(o.rho * term.mu / mu) : Eigen::Vector3d(o.rho, 0, 0);
        return Vector6d(h * x + Bm(a) * (du + delta));
      };
      const Vector6d k1 = rate(chi, t), k2 = rate(chi + 0.5 * dt * k1, t + 0.5 * dt);
      const Vector6d k3 = rate(chi + 0.5 * dt * k2, t + 0.5 * dt), k4 = rate(chi + dt * k3, t + dt);
      chi += dt / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4);
      if (t > 50.0) worst_end = std::max(worst_end, Eigen::Vector3d(chi(0), chi(2), chi(4)).norm());
    }
    return worst_end;
  };
  const double with_term = run(true);
  const double without = run(false);
  EXPECT_LT(with_term, b.position);
  EXPECT_GT(without, b.position);
}

}  // namespace
}  // namespace swarm

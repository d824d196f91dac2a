#include "agent/control/formation_errors.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "agent/control/geometry.h"

namespace swarm {
namespace {

// Leaders moving with constant accelerations: exact quadratic motion in time.
VirtualLeaders LeadersAt(const VirtualLeaders& l0, double t) {
  auto move = [t](const PointKinematics& k) {
    PointKinematics out;
    out.p = k.p + k.v * t + 0.5 * k.a * t * t;
    out.v = k.v + k.a * t;
    out.a = k.a;
    return out;
  };
  return {move(l0.vl1), move(l0.vl2)};
}

// The agent under a held input, advanced by t (either sign) in fine RK4 steps.
UnicycleState AgentAt(const UnicycleState& z, const UnicycleInput& in, double t) {
  const int n = 16;
  UnicycleState s = z;
  for (int k = 0; k < n; ++k) s = StepUnicycleRk4(s, in, t / n);
  return s;
}

struct Case {
  UnicycleState z;
  UnicycleInput in;
  VirtualLeaders leaders;
  Slot slot;
};

Case RandomCase(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Case c;
  c.z = {20 * u(rng), 20 * u(rng), kPi * u(rng), 1.0 + 4 * std::abs(u(rng))};
  c.in = {u(rng), 2 * u(rng)};
  c.leaders.vl1 = {{5 * u(rng), 5 * u(rng)}, {2 * u(rng), 2 * u(rng)}, {u(rng), u(rng)}};
  c.leaders.vl2 = {c.leaders.vl1.p + Eigen::Vector2d(8 + u(rng), 4 * u(rng)),
                   {2 * u(rng), 2 * u(rng)},
                   {u(rng), u(rng)}};
  c.slot = {5 + 5 * std::abs(u(rng)), kPi * u(rng)};
  return c;
}

struct ErrorsAt {
  double e_l, e_th;
};

ErrorsAt Evaluate(const Case& c, double t) {
  const LeaderGeometry g = ComputeLeaderGeometry(LeadersAt(c.leaders, t));
  const FormationErrors e = ComputeFormationErrors(AgentAt(c.z, c.in, t), g, c.slot);
  return {e.e_l, e.e_theta};
}

// D, DD, B, BB, C, CC against central differences of the errors along the motion.
TEST(FormationErrorsTest, SecondDerivativesMatchFiniteDifferences) {
  std::mt19937_64 rng(7);
  const double h = 1e-3;
  for (int trial = 0; trial < 200; ++trial) {
    const Case c = RandomCase(rng);
    const LeaderGeometry g = ComputeLeaderGeometry(c.leaders);
    const FormationErrors e = ComputeFormationErrors(c.z, g, c.slot);
    const ErrorsAt m = Evaluate(c, -h), p = Evaluate(c, h), z0 = Evaluate(c, 0.0);
    // e_theta is wrapped: unwrap the neighbours onto the centre's branch.
    const double th_m = z0.e_th + WrapAngle(m.e_th - z0.e_th);
    const double th_p = z0.e_th + WrapAngle(p.e_th - z0.e_th);
    const double fd_l1 = (p.e_l - m.e_l) / (2 * h);
    const double fd_l2 = (p.e_l - 2 * z0.e_l + m.e_l) / (h * h);
    const double fd_t1 = (th_p - th_m) / (2 * h);
    const double fd_t2 = (th_p - 2 * z0.e_th + th_m) / (h * h);
    const double ddl = e.D + e.B * c.in.u + e.C * c.in.omega;
    const double ddt = e.DD + e.BB * c.in.u + e.CC * c.in.omega;
    EXPECT_NEAR(e.e_l_dot, fd_l1, 1e-5 * (1 + std::abs(fd_l1))) << "trial " << trial;
    EXPECT_NEAR(ddl, fd_l2, 1e-4 * (1 + std::abs(fd_l2))) << "trial " << trial;
    EXPECT_NEAR(e.e_theta_dot, fd_t1, 1e-6 * (1 + std::abs(fd_t1))) << "trial " << trial;
    EXPECT_NEAR(ddt, fd_t2, 1e-4 * (1 + std::abs(fd_t2))) << "trial " << trial;
  }
}

// The printed BB = (rx cos - ry sin)/rho2 and the printed DD (VL2's absolute
// acceleration in place of q'') fail the same check: the test has teeth.
TEST(FormationErrorsTest, PrintedBBAndDDFailTheCheck) {
  std::mt19937_64 rng(11);
  const double h = 1e-3;
  int bb_failures = 0, dd_failures = 0;
  const int trials = 100;
  for (int trial = 0; trial < trials; ++trial) {
    const Case c = RandomCase(rng);
    const LeaderGeometry g = ComputeLeaderGeometry(c.leaders);
    const FormationErrors e = ComputeFormationErrors(c.z, g, c.slot);
    const ErrorsAt m = Evaluate(c, -h), p = Evaluate(c, h), z0 = Evaluate(c, 0.0);
    const double th_m = z0.e_th + WrapAngle(m.e_th - z0.e_th);
    const double th_p = z0.e_th + WrapAngle(p.e_th - z0.e_th);
    const double fd_t2 = (th_p - 2 * z0.e_th + th_m) / (h * h);
    const double printed_bb =
        (e.r.x() * std::cos(c.z.theta) - e.r.y() * std::sin(c.z.theta)) / e.rho2;
    const double tol = 1e-4 * (1 + std::abs(fd_t2));
    if (std::abs(e.DD + printed_bb * c.in.u + e.CC * c.in.omega - fd_t2) > tol) ++bb_failures;
    // Printed DD: phi_v'' computed from VL2's absolute acceleration.
    const Eigen::Vector2d q = c.leaders.vl2.p - c.leaders.vl1.p;
    const Eigen::Vector2d qd = c.leaders.vl2.v - c.leaders.vl1.v;
    const double q2 = q.squaredNorm();
    const double printed_phi_ddot =
        Cross(q, c.leaders.vl2.a) / q2 - 2 * Cross(q, qd) * q.dot(qd) / (q2 * q2);
    const double printed_dd = e.DD + g.phi_v_ddot - printed_phi_ddot;
    if (std::abs(printed_dd + e.BB * c.in.u + e.CC * c.in.omega - fd_t2) > tol) ++dd_failures;
  }
  EXPECT_GT(bb_failures, trials * 9 / 10);
  EXPECT_GT(dd_failures, trials * 9 / 10);
}

TEST(FormationErrorsTest, ZeroAtTheSlot) {
  VirtualLeaders l;
  l.vl1.p = {1, 2};
  l.vl2.p = {1, 12};  // phi_v = pi/2
  const Slot slot{10, kPi / 6};
  const LeaderGeometry g = ComputeLeaderGeometry(l);
  const Eigen::Vector2d p = SlotPosition(g, slot);
  const FormationErrors e = ComputeFormationErrors({p.x(), p.y(), 0.3, 0.0}, g, slot);
  EXPECT_NEAR(e.e_l, 0.0, 1e-12);
  EXPECT_NEAR(e.e_theta, 0.0, 1e-12);
  EXPECT_NEAR(p.x(), 1 + 10 * std::cos(kPi / 2 + kPi / 6), 1e-12);
}

TEST(FormationErrorsTest, DeterminantIsMinusTwoV) {
  std::mt19937_64 rng(3);
  for (int trial = 0; trial < 50; ++trial) {
    const Case c = RandomCase(rng);
    const FormationErrors e = ComputeFormationErrors(c.z, ComputeLeaderGeometry(c.leaders), c.slot);
    EXPECT_NEAR(e.C * e.BB - e.B * e.CC, -2 * c.z.v, 1e-12 * (1 + c.z.v));
  }
}

TEST(FormationErrorsTest, AgentOnLeaderGivesFiniteValues) {
  VirtualLeaders l;
  l.vl2.p = {10, 0};
  const FormationErrors e =
      ComputeFormationErrors({0, 0, 0.5, 1.0}, ComputeLeaderGeometry(l), Slot{5, 0});
  EXPECT_EQ(e.rho2, 0.0);
  EXPECT_TRUE(std::isfinite(e.DD) && std::isfinite(e.BB) && std::isfinite(e.CC));
}

TEST(LeaderGeometryTest, CoincidentLeadersAreInvalid) {
  VirtualLeaders l;
  EXPECT_FALSE(ComputeLeaderGeometry(l).valid);
  l.vl2.p = {1, 0};
  EXPECT_TRUE(ComputeLeaderGeometry(l).valid);
}

}  // namespace
}  // namespace swarm

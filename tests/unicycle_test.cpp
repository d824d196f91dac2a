#include "agent/control/unicycle.h"

#include <gtest/gtest.h>

#include <cmath>

namespace swarm {
namespace {

// Plain RK4 of eq. (2.5) with the input held, the textbook way, as the reference for
// the optimised step.
UnicycleState NaiveRk4(const UnicycleState& z, const UnicycleInput& in, double dt) {
  auto add = [](const UnicycleState& a, const UnicycleState& k, double s) {
    return UnicycleState{a.x + s * k.x, a.y + s * k.y, a.theta + s * k.theta, a.v + s * k.v};
  };
  const UnicycleState k1 = UnicycleDerivative(z, in);
  const UnicycleState k2 = UnicycleDerivative(add(z, k1, dt / 2), in);
  const UnicycleState k3 = UnicycleDerivative(add(z, k2, dt / 2), in);
  const UnicycleState k4 = UnicycleDerivative(add(z, k3, dt), in);
  return {z.x + dt / 6 * (k1.x + 2 * k2.x + 2 * k3.x + k4.x),
          z.y + dt / 6 * (k1.y + 2 * k2.y + 2 * k3.y + k4.y),
          z.theta + dt / 6 * (k1.theta + 2 * k2.theta + 2 * k3.theta + k4.theta),
          z.v + dt / 6 * (k1.v + 2 * k2.v + 2 * k3.v + k4.v)};
}

TEST(UnicycleTest, StepEqualsTextbookRk4) {
  const UnicycleState z{1.0, -2.0, 0.7, 3.0};
  const UnicycleInput in{0.9, -1.5};
  for (double dt : {1e-3, 1e-2, 0.1, 0.5}) {
    const UnicycleState a = StepUnicycleRk4(z, in, dt);
    const UnicycleState b = NaiveRk4(z, in, dt);
    EXPECT_NEAR(a.x, b.x, 1e-13);
    EXPECT_NEAR(a.y, b.y, 1e-13);
    EXPECT_NEAR(a.theta, b.theta, 1e-14);
    EXPECT_NEAR(a.v, b.v, 1e-14);
  }
}

TEST(UnicycleTest, CircleIsFollowedToFourthOrder) {
  // v constant, omega constant: a circle of radius v/omega about (0, v/omega).
  const double v = 2.0, omega = 0.5, R = v / omega;
  for (double dt : {0.1, 0.05}) {
    UnicycleState z{0.0, 0.0, 0.0, v};
    const int steps = static_cast<int>(std::lround(10.0 / dt));
    for (int k = 0; k < steps; ++k) z = StepUnicycleRk4(z, {omega, 0.0}, dt);
    const double t = dt * steps;
    EXPECT_NEAR(z.x, R * std::sin(omega * t), 2e-3 * std::pow(dt / 0.1, 4));
    EXPECT_NEAR(z.y, R * (1 - std::cos(omega * t)), 2e-3 * std::pow(dt / 0.1, 4));
  }
}

TEST(UnicycleTest, StraightLineWithAccelerationIsExact) {
  UnicycleState z{0.0, 0.0, 0.3, 1.0};
  for (int k = 0; k < 100; ++k) z = StepUnicycleRk4(z, {0.0, 0.2}, 0.1);
  const double s = 1.0 * 10.0 + 0.5 * 0.2 * 100.0;
  EXPECT_NEAR(z.x, s * std::cos(0.3), 1e-11);
  EXPECT_NEAR(z.y, s * std::sin(0.3), 1e-11);
  EXPECT_NEAR(z.v, 3.0, 1e-12);
}

}  // namespace
}  // namespace swarm

#include "agent/control/polar_controller.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "agent/control/geometry.h"

namespace swarm {
namespace {

// Along the kinematic loop (v = v_d exactly) V = (rho^2 + phi^2 + sigma^2)/2 never grows.
TEST(PolarControllerTest, LyapunovFunctionDecreasesOnTheKinematicLoop) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  const PolarGains g;
  for (int trial = 0; trial < 20; ++trial) {
    UnicycleState z{20 * u(rng), 20 * u(rng), kPi * u(rng), 0};
    const Eigen::Vector2d target(3 * u(rng), 3 * u(rng));
    const double heading = kPi * u(rng);
    double previous = 1e300;
    for (int k = 0; k < 12000; ++k) {  // 120 s
      const PolarControl pc = ComputePolarControl(z, target, heading, g);
      const double V = 0.5 * (pc.rho * pc.rho + pc.phi * pc.phi + pc.sigma * pc.sigma);
      ASSERT_LE(V, previous + 1e-6) << "trial " << trial << " step " << k;
      previous = V;
      z.v = pc.v_d;
      z = StepUnicycleRk4(z, {pc.input.omega, 0.0}, 1e-2);
    }
    EXPECT_LT((z.Position() - target).norm(), 0.5) << "trial " << trial;
  }
}

TEST(PolarControllerTest, InputsAreBoundedAndFiniteEverywhere) {
  const PolarGains g;
  const double omega_bound = 2 * kPi * g.k1 * g.M + g.k2 * g.M;
  for (double x : {-50.0, -1e-6, 0.0, 1e-6, 50.0}) {
    for (double theta : {-kPi, -1.0, 0.0, 1e-9, 2.0, kPi}) {
      const PolarControl pc = ComputePolarControl({x, 0.5 * x, theta, 0.0}, {0, 0}, 0.3, g);
      EXPECT_TRUE(std::isfinite(pc.input.omega) && std::isfinite(pc.input.u));
      EXPECT_LE(std::abs(pc.input.omega), omega_bound + 1e-9);
      EXPECT_LE(std::abs(pc.v_d), g.M);
    }
  }
}

}  // namespace
}  // namespace swarm

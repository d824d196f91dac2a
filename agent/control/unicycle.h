#pragma once
// The 2D unicycle with acceleration, eq. (2.5):
//   x' = v cos(theta), y' = v sin(theta), theta' = omega, v' = u.

#include <Eigen/Core>

namespace swarm {

struct UnicycleState {
  double x = 0.0;
  double y = 0.0;
  double theta = 0.0;  ///< heading, rad; not wrapped by the integrator
  double v = 0.0;      ///< speed along the heading, m/s

  Eigen::Vector2d Position() const { return {x, y}; }
};

struct UnicycleInput {
  double omega = 0.0;  ///< turn rate, rad/s
  double u = 0.0;      ///< acceleration, m/s^2
};

/// Time derivative of the state, eq. (2.5).
UnicycleState UnicycleDerivative(const UnicycleState& z, const UnicycleInput& in);

/// One classical RK4 step of length dt with the input held constant over the step
/// (zero-order hold). With a held input the stages k2 and k3 coincide, which the
/// implementation exploits; the result is bit-for-bit the same arithmetic on every call,
/// so the in-process and the distributed runs agree to rounding. Its sines and cosines are
/// the lane functions of agent/control/lane_math.h (what the in-process batch computes).
/// With `heading_after`, h(theta + omega dt) as the step's own rotation gives it (the last
/// stage's cos and sin) goes there.
UnicycleState StepUnicycleRk4(const UnicycleState& z, const UnicycleInput& in, double dt,
                              Eigen::Vector2d* heading_after = nullptr);

}  // namespace swarm

#pragma once
// The polar-coordinate standstill controller of chapter III A (eq. 3.1-3.5), in the
// smooth, consistent form of docs/math.md section 4. It drives a unicycle with
// acceleration to a point and a final heading where the feedback-linearizing law is
// singular (v -> 0: a formation at rest, a rendezvous, a start from standstill).
//
// With (x, y) the agent's position relative to the target, expressed in the target's
// heading frame, rho = |(x, y)|, phi = atan2(-y, -x), sigma = wrap(phi - theta):
//   v_d   = M tanh(k1 rho) cos(sigma)
//   omega = v_d (phi + sigma) sin(sigma) / (rho sigma) + k2 M tanh(sigma)
//   u     = v_d' - k_v (v - v_d)
// and V = (rho^2 + phi^2 + sigma^2)/2 has V' = -M rho tanh(k1 rho) cos^2 - k2 M s tanh s
// <= 0 along the kinematic loop. Since tanh(k1 rho)/rho <= k1, |v_d| <= M and
// |omega| <= 2 pi k1 M + k2 M: the inputs are bounded for every state.

#include <Eigen/Core>

#include "agent/control/unicycle.h"

namespace swarm {

struct PolarGains {
  double M = 1.0;   ///< speed scale, m/s (|v_d| <= M)
  double k1 = 0.5;  ///< 1/m
  double k2 = 1.0;  ///< turn gain
  double kv = 2.0;  ///< speed tracking gain, 1/s
};

struct PolarControl {
  UnicycleInput input;
  double rho = 0.0;    ///< distance to the target, m
  double phi = 0.0;    ///< rad
  double sigma = 0.0;  ///< rad
  double v_d = 0.0;    ///< desired speed, m/s
};

/// Below this distance (m) the target counts as reached: v_d = 0, omega = 0.
inline constexpr double kPolarArrivalRadius = 1e-9;

/// The law above for the agent `z` and a target point with its final heading.
PolarControl ComputePolarControl(const UnicycleState& z, const Eigen::Vector2d& target,
                                 double target_heading, const PolarGains& gains);

}  // namespace swarm

#pragma once
// Bounded disturbances delta on the plant's inputs (the uncertainty of the Lyapunov
// redesign, eq. 3.6): the 2D robot executes omega + delta_omega and u + delta_u instead of
// the commanded inputs, the 3D robot (eq. 2.10) omega + delta_omega, tau + delta_tau and
// u + delta_u. Each channel is a sum of
//   - a constant bias,
//   - a sinusoid amplitude sin(frequency t + phase),
//   - seeded random noise: uniform in [-random, random], held for random_period seconds
//     (a white sequence at 1 kHz would average out over the plant's time constants).
// The random part is a pure function of (seed, agent id, channel, time slot), not a
// stateful generator, so an agent process and the in-process simulation draw the same
// values at the same times whatever their step sizes. The channels hash as 0 (omega),
// 1 (u) and 2 (tau): tau came last, so adding it left every 2D draw as it was.

#include <cstdint>

#include "agent/control/unicycle.h"
#include "agent/control/unicycle3d.h"

namespace swarm {

struct ChannelDisturbance {
  double bias = 0.0;
  double amplitude = 0.0;
  double frequency = 0.0;      ///< rad/s
  double phase = 0.0;          ///< rad
  double random = 0.0;         ///< bound of the uniform noise, >= 0
  double random_period = 0.1;  ///< s, > 0: the noise is piecewise constant over this

  /// |value(t)| never exceeds this: |bias| + |amplitude| + random.
  double Bound() const;
  bool Zero() const { return bias == 0.0 && amplitude == 0.0 && random == 0.0; }
};

struct InputDisturbance {
  ChannelDisturbance omega;  ///< rad/s
  ChannelDisturbance u;      ///< m/s^2
  /// rad/s, on the climb-angle rate of a 3D agent. A 2D agent has no such input and
  /// ignores it (the scenario loader refuses it for 2D runs).
  ChannelDisturbance tau;
  std::uint64_t seed = 1;

  bool Zero() const { return omega.Zero() && u.Zero() && tau.Zero(); }
  /// Bound of the Euclidean norm of the disturbance vector, the rho of eq. (3.9) that a
  /// robust controller facing it needs: |[delta_omega, delta_u]| <= hypot(omega bound,
  /// u bound) in 2D, |[delta_omega, delta_tau, delta_u]| with the tau bound too in 3D
  /// (the same number when tau is zero).
  double NormBound() const;
};

/// delta(t) for agent `agent_id` (1-based), [delta_omega, delta_u] (the 2D plant's inputs).
UnicycleInput DisturbanceAt(const InputDisturbance& d, int agent_id, double t);

/// delta(t) for agent `agent_id` (1-based), [delta_omega, delta_tau, delta_u] (the 3D
/// plant's inputs): the omega and u parts are those of DisturbanceAt, bit for bit.
Unicycle3DInput DisturbanceAt3D(const InputDisturbance& d, int agent_id, double t);

/// The input the plant executes: the command plus the disturbance.
inline UnicycleInput Disturbed(const UnicycleInput& command, const UnicycleInput& delta) {
  return {command.omega + delta.omega, command.u + delta.u};
}

/// The input the 3D plant executes: the command plus the disturbance.
inline Unicycle3DInput Disturbed(const Unicycle3DInput& command, const Unicycle3DInput& delta) {
  return {command.omega + delta.omega, command.tau + delta.tau, command.u + delta.u};
}

}  // namespace swarm

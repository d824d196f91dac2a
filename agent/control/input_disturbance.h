#pragma once
// Bounded disturbances delta on the plant's inputs (the uncertainty of the Lyapunov
// redesign, eq. 3.6): the robot executes omega + delta_omega and u + delta_u instead of
// the commanded inputs. Each channel is a sum of
//   - a constant bias,
//   - a sinusoid amplitude sin(frequency t + phase),
//   - seeded random noise: uniform in [-random, random], held for random_period seconds
//     (a white sequence at 1 kHz would average out over the plant's time constants).
// The random part is a pure function of (seed, agent id, channel, time slot), not a
// stateful generator, so an agent process and the in-process simulation draw the same
// values at the same times whatever their step sizes.

#include <cstdint>

#include "agent/control/unicycle.h"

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
  std::uint64_t seed = 1;

  bool Zero() const { return omega.Zero() && u.Zero(); }
  /// Bound of the Euclidean norm |[delta_omega, delta_u]|, the rho of eq. (3.9) that a
  /// robust controller facing this disturbance needs.
  double NormBound() const;
};

/// delta(t) for agent `agent_id` (1-based), [delta_omega, delta_u].
UnicycleInput DisturbanceAt(const InputDisturbance& d, int agent_id, double t);

/// The input the plant executes: the command plus the disturbance.
inline UnicycleInput Disturbed(const UnicycleInput& command, const UnicycleInput& delta) {
  return {command.omega + delta.omega, command.u + delta.u};
}

}  // namespace swarm

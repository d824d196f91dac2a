#pragma once
// The virtual leaders a short time after a leader sample, predicted from the virtual
// structure's own motion (eq. 3.13-3.17; docs/math.md section 2.4).
//
// A realtime agent steps its law at instants between the leader's samples (its own control
// period, and the sample's age when it arrives), so it needs VL1 and VL2 at those instants.
// A Taylor series of each leader point (p + v tau + a tau^2 / 2) keeps the leaders'
// accelerations constant over the sample's age, but a leader on a curve or on a turning
// frame has a rotating acceleration: measured, that stale acceleration was a constant
// error in every agent's reference (2.5e-5 m in the 30-gon at 20 Hz, where lockstep ends at
// 5e-10 m). The structure's state (psi, v_VS, Theta_B, z_VS) with its rates to one order
// more moves both leaders as the structure moves them: on a circle at a constant rate the
// prediction is exact to the quadrature's rounding, and its error grows with the third
// derivative of the profiles only.

#include "agent/control/formation_controller3d.h"

namespace swarm {

/// The virtual structure's state and rates at one instant, as the leader publishes them.
struct LeaderMotion {
  VirtualLeaders3D leaders;   ///< VL1, VL2 at the instant (VL1 = r_VS, both at z_VS)
  double path_heading = 0.0;  ///< psi, rad
  double path_rate = 0.0;     ///< psi', rad/s
  double path_accel = 0.0;    ///< psi'', rad/s^2
  double speed = 0.0;         ///< v_VS, m/s
  double speed_rate = 0.0;    ///< v_VS', m/s^2
  double speed_accel = 0.0;   ///< v_VS'', m/s^3
  double frame_angle = 0.0;   ///< Theta_B, rad
  double frame_rate = 0.0;    ///< Omega, rad/s
  double frame_accel = 0.0;   ///< Omega', rad/s^2
  double frame_jerk = 0.0;    ///< Omega'', rad/s^3
  double climb_jerk = 0.0;    ///< z_VS''', m/s^3 (z_VS, z_VS', z_VS'' are the leaders' z parts)
};

/// VL1 and VL2 at `tau` seconds after `motion` (tau may be negative): the structure's rates
/// continued as polynomials (psi', v_VS' linear; Omega quadratic; z_VS''' constant), VL1's
/// path integrated by Gauss-Legendre quadrature (three nodes per 50 ms), VL2 = VL1 + d_v
/// h(Theta_B) with d_v the sample's horizontal VL1-VL2 distance. tau = 0 returns the
/// sample's leaders unchanged.
VirtualLeaders3D PredictLeaders(const LeaderMotion& motion, double tau);

}  // namespace swarm

#pragma once
// Formation errors of one agent, eq. (2.4), and the terms of their second derivatives,
// eq. (2.8), in the corrected form of docs/math.md section 1.
//
//   r = r_i - r_v1,  rho2 = |r|^2,  rd = v h(theta) - r_v1'
//   e_l  = rho2 - d^2                    e_l'  = 2 r.rd
//   e_th = angle(r) - phi_v - alpha      e_th' = (r x rd)/rho2 - phi_v'
//   e_l''  = D  + B u  + C omega
//   e_th'' = DD + BB u + CC omega
//
// An agent's errors depend only on its own state, its slot and the two leaders: that is
// what makes the scheme scale.

#include "agent/control/unicycle.h"
#include "agent/control/virtual_leaders.h"

namespace swarm {

/// Which plant and law a run's agents use: the planar unicycle (eq. 2.5, FormationController2D)
/// or the 3D unicycle (eq. 2.10, FormationController3D).
enum class AgentModel { k2D, k3D };

/// "2d" or "3d".
const char* AgentModelName(AgentModel model);

/// An agent's place in the formation (eq. 2.3): distance d from VL1 and angle alpha
/// from the VL1->VL2 direction. r_i* = r_v1 + d h(phi_v + alpha). In a 3D run z is the
/// altitude offset in frame B and the slot is the vector b = (d cos alpha, d sin alpha, z)
/// (SlotVector3D): for z = 0 its point r_v1 + Rz(phi_v) b is the 2D slot's point.
struct Slot {
  double d = 1.0;      ///< m, > 0 in 2D, >= 0 in 3D
  double alpha = 0.0;  ///< rad
  double z = 0.0;      ///< m, altitude offset in frame B; 0 in 2D
};

/// The slot's vector b in frame B: (d cos alpha, d sin alpha, z).
Eigen::Vector3d SlotVector3D(const Slot& slot);

struct FormationErrors {
  double e_l = 0.0;                     ///< m^2
  double e_l_dot = 0.0;                 ///< m^2/s
  double e_theta = 0.0;                 ///< rad, wrapped to (-pi, pi] (the branch is the caller's)
  double e_theta_dot = 0.0;             ///< rad/s
  double D = 0.0, B = 0.0, C = 0.0;     ///< e_l''  = D  + B u  + C omega
  double DD = 0.0, BB = 0.0, CC = 0.0;  ///< e_th'' = DD + BB u + CC omega
  double rho2 = 0.0;                    ///< |r_i - r_v1|^2, m^2
  Eigen::Vector2d r = Eigen::Vector2d::Zero();  ///< r_i - r_v1
};

/// Evaluates eq. (2.4) and (2.8). Requires geometry.valid; rho2 may be 0, in which case
/// the angular terms are set to 0 and the caller must treat the agent as singular.
FormationErrors ComputeFormationErrors(const UnicycleState& z, const LeaderGeometry& leaders,
                                       const Slot& slot);
/// The same with h(theta) = [cos theta, sin theta] of z given (Heading(z.theta)), for a
/// caller that needs it too: the result is the same to the bit.
FormationErrors ComputeFormationErrors(const UnicycleState& z, const Eigen::Vector2d& heading,
                                       const LeaderGeometry& leaders, const Slot& slot);

/// The slot's point in frame I: r_i* = r_v1 + d h(phi_v + alpha).
Eigen::Vector2d SlotPosition(const LeaderGeometry& leaders, const Slot& slot);

}  // namespace swarm

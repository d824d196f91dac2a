#pragma once
// What an agent knows of the formation's reference: the two virtual leaders VL1, VL2
// (positions, velocities, accelerations in frame I), as published by the leader.

#include <Eigen/Core>

namespace swarm {

struct PointKinematics {
  Eigen::Vector2d p = Eigen::Vector2d::Zero();  ///< position, m
  Eigen::Vector2d v = Eigen::Vector2d::Zero();  ///< velocity, m/s
  Eigen::Vector2d a = Eigen::Vector2d::Zero();  ///< acceleration, m/s^2
};

struct VirtualLeaders {
  PointKinematics vl1;  ///< VL1 = O_B, the origin of the formation frame B
  PointKinematics vl2;  ///< VL2 = VL1 + d_v h(Theta_B)
};

/// Quantities of the leader pair that every agent's law needs (eq. 2.4, 2.8):
/// q = r_v2 - r_v1 and the angle phi_v = angle(q) with its first two derivatives.
/// Computed once per tick and shared by all agents.
struct LeaderGeometry {
  PointKinematics vl1;
  Eigen::Vector2d q = Eigen::Vector2d::UnitX();
  double phi_v = 0.0;
  double phi_v_dot = 0.0;
  double phi_v_ddot = 0.0;
  bool valid = false;  ///< false when VL1 and VL2 coincide (phi_v undefined)
};

/// Fills a LeaderGeometry; `valid` is false when |q| is below 1e-9 m.
LeaderGeometry ComputeLeaderGeometry(const VirtualLeaders& leaders);

}  // namespace swarm

#include "agent/control/virtual_leaders.h"

#include "agent/control/geometry.h"

namespace swarm {

LeaderGeometry ComputeLeaderGeometry(const VirtualLeaders& leaders) {
  LeaderGeometry g;
  g.vl1 = leaders.vl1;
  g.q = leaders.vl2.p - leaders.vl1.p;
  const Eigen::Vector2d q_dot = leaders.vl2.v - leaders.vl1.v;
  // math.md section 1: phi_v'' uses the relative acceleration q'' (the printed DD uses
  // VL2's absolute acceleration, wrong whenever VL1 accelerates).
  const Eigen::Vector2d q_ddot = leaders.vl2.a - leaders.vl1.a;
  const double q2 = g.q.squaredNorm();
  g.valid = q2 > 1e-18;
  if (!g.valid) return g;
  g.phi_v = AngleOf(g.q);
  const double q_cross_qd = Cross(g.q, q_dot);
  g.phi_v_dot = q_cross_qd / q2;
  g.phi_v_ddot = Cross(g.q, q_ddot) / q2 - 2.0 * q_cross_qd * g.q.dot(q_dot) / (q2 * q2);
  return g;
}

}  // namespace swarm

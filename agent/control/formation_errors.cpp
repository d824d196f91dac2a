#include "agent/control/formation_errors.h"

#include <cmath>

#include "agent/control/geometry.h"
#include "agent/control/lane_math.h"

namespace swarm {

FormationErrors ComputeFormationErrors(const UnicycleState& z, const LeaderGeometry& leaders,
                                       const Slot& slot) {
  return ComputeFormationErrors(z, LaneHeading(z.theta), leaders, slot);
}

FormationErrors ComputeFormationErrors(const UnicycleState& z, const Eigen::Vector2d& heading,
                                       const LeaderGeometry& leaders, const Slot& slot) {
  FormationErrors e;
  const double c = heading.x();  // cos(theta)
  const double s = heading.y();  // sin(theta)
  const Eigen::Vector2d& h = heading;
  const Eigen::Vector2d r(z.x - leaders.vl1.p.x(), z.y - leaders.vl1.p.y());
  const Eigen::Vector2d rd = z.v * h - leaders.vl1.v;
  const double rho2 = r.squaredNorm();
  const double r_dot_rd = r.dot(rd);
  e.r = r;
  e.rho2 = rho2;
  e.e_l = rho2 - slot.d * slot.d;
  e.e_l_dot = 2.0 * r_dot_rd;
  e.D = 2.0 * rd.squaredNorm() - 2.0 * r.dot(leaders.vl1.a);
  e.B = 2.0 * (r.x() * c + r.y() * s);
  e.C = 2.0 * z.v * (r.y() * c - r.x() * s);
  if (rho2 <= 0.0) return e;  // agent on VL1: angle(r) undefined
  const double r_cross_rd = Cross(r, rd);
  // One division for all the angular terms (the in-process batch does the same
  // arithmetic, sim/runner/agent_batch.cpp, and divisions are what its time goes to).
  const double inv_rho2 = 1.0 / rho2;
  e.e_theta = WrapAngle(LaneAtan2(r.y(), r.x()) - leaders.phi_v - slot.alpha);
  e.e_theta_dot = r_cross_rd * inv_rho2 - leaders.phi_v_dot;
  e.DD = -Cross(r, leaders.vl1.a) * inv_rho2 - 2.0 * r_cross_rd * r_dot_rd * (inv_rho2 * inv_rho2) -
         leaders.phi_v_ddot;
  // math.md: the printed BB = (rx cos - ry sin)/rho2 is wrong; r x h(theta) is right.
  e.BB = (r.x() * s - r.y() * c) * inv_rho2;
  e.CC = z.v * (r.x() * c + r.y() * s) * inv_rho2;
  return e;
}

const char* AgentModelName(AgentModel model) { return model == AgentModel::k3D ? "3d" : "2d"; }

Eigen::Vector3d SlotVector3D(const Slot& slot) {
  return {slot.d * std::cos(slot.alpha), slot.d * std::sin(slot.alpha), slot.z};
}

Eigen::Vector2d SlotPosition(const LeaderGeometry& leaders, const Slot& slot) {
  return leaders.vl1.p + slot.d * Heading(leaders.phi_v + slot.alpha);
}

}  // namespace swarm

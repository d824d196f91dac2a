#include "agent/control/leader_prediction.h"

#include <algorithm>
#include <cmath>

#include "agent/control/geometry.h"

namespace swarm {
namespace {

// Three-node Gauss-Legendre on [0, 1]: exact for polynomials of degree 5; over one 50 ms
// piece of a path turning at rate psi' its error is of order (psi' * 0.05)^6.
constexpr double kNodeOffset = 0.38729833462074168852;  // sqrt(3/5) / 2
constexpr double kEdgeWeight = 5.0 / 18.0;
constexpr double kMiddleWeight = 8.0 / 18.0;
constexpr double kPieceS = 0.05;

}  // namespace

VirtualLeaders3D PredictLeaders(const LeaderMotion& m, double tau) {
  if (tau == 0.0) return m.leaders;
  const auto heading_at = [&m](double s) {
    return m.path_heading + s * (m.path_rate + 0.5 * s * m.path_accel);
  };
  const auto speed_at = [&m](double s) {
    return m.speed + s * (m.speed_rate + 0.5 * s * m.speed_accel);
  };
  const auto path_velocity = [&](double s) -> Eigen::Vector2d {
    return speed_at(s) * Heading(heading_at(s));
  };

  // r_VS(tau) = r_VS + integral_0^tau v_VS(s) h(psi(s)) ds (eq. 3.13).
  const int pieces = std::max(1, static_cast<int>(std::ceil(std::abs(tau) / kPieceS)));
  const double width = tau / pieces;
  Eigen::Vector2d travelled = Eigen::Vector2d::Zero();
  for (int k = 0; k < pieces; ++k) {
    const double begin = k * width;
    travelled += width * (kEdgeWeight * path_velocity(begin + (0.5 - kNodeOffset) * width) +
                          kMiddleWeight * path_velocity(begin + 0.5 * width) +
                          kEdgeWeight * path_velocity(begin + (0.5 + kNodeOffset) * width));
  }

  const double psi = heading_at(tau);
  const double psi_dot = m.path_rate + tau * m.path_accel;
  const double v = speed_at(tau);
  const double v_dot = m.speed_rate + tau * m.speed_accel;
  const double theta_b =
      m.frame_angle + tau * (m.frame_rate + tau * (0.5 * m.frame_accel + tau * m.frame_jerk / 6.0));
  const double omega = m.frame_rate + tau * (m.frame_accel + 0.5 * tau * m.frame_jerk);
  const double omega_dot = m.frame_accel + tau * m.frame_jerk;
  const Eigen::Vector3d& p1 = m.leaders.vl1.p;
  const double d_v = (m.leaders.vl2.p.head<2>() - p1.head<2>()).norm();

  // z_VS with z''' constant: both leaders fly at it.
  const double z_dot = m.leaders.vl1.v.z();
  const double z_ddot = m.leaders.vl1.a.z();
  const double z = p1.z() + tau * (z_dot + tau * (0.5 * z_ddot + tau * m.climb_jerk / 6.0));
  const double z_rate = z_dot + tau * (z_ddot + 0.5 * tau * m.climb_jerk);
  const double z_accel = z_ddot + tau * m.climb_jerk;

  // The leaders of the structure at tau (virtual_structure.h): VL1 = r_VS, VL2 = VL1 + d_v
  // h(Theta_B), with their first two derivatives.
  const Eigen::Vector2d vl1_p = p1.head<2>() + travelled;
  const Eigen::Vector2d vl1_v = v * Heading(psi);
  const Eigen::Vector2d vl1_a = v_dot * Heading(psi) + v * psi_dot * HeadingPerp(psi);
  const Eigen::Vector2d vl2_p = vl1_p + d_v * Heading(theta_b);
  const Eigen::Vector2d vl2_v = vl1_v + d_v * omega * HeadingPerp(theta_b);
  const Eigen::Vector2d vl2_a =
      vl1_a + d_v * omega_dot * HeadingPerp(theta_b) - d_v * omega * omega * Heading(theta_b);

  const auto spatial = [](const Eigen::Vector2d& xy, double vertical) {
    return Eigen::Vector3d(xy.x(), xy.y(), vertical);
  };
  VirtualLeaders3D out;
  out.vl1 = {spatial(vl1_p, z), spatial(vl1_v, z_rate), spatial(vl1_a, z_accel)};
  out.vl2 = {spatial(vl2_p, z), spatial(vl2_v, z_rate), spatial(vl2_a, z_accel)};
  return out;
}

}  // namespace swarm

#include "agent/control/polar_controller.h"

#include <cmath>

#include "agent/control/geometry.h"

namespace swarm {

PolarControl ComputePolarControl(const UnicycleState& z, const Eigen::Vector2d& target,
                                 double target_heading, const PolarGains& g) {
  PolarControl out;
  // Error in the target's heading frame, so the agent arrives facing target_heading.
  const double c = std::cos(target_heading), s = std::sin(target_heading);
  const Eigen::Vector2d d = z.Position() - target;
  const double x = c * d.x() + s * d.y();
  const double y = -s * d.x() + c * d.y();
  const double theta = WrapAngle(z.theta - target_heading);
  out.rho = std::hypot(x, y);
  if (out.rho < kPolarArrivalRadius) {
    out.input.u = -g.kv * z.v;  // arrived: brake, do not turn
    return out;
  }
  out.phi = std::atan2(-y, -x);
  out.sigma = WrapAngle(out.phi - theta);
  const double sg = out.sigma;
  const double sin_s = std::sin(sg), cos_s = std::cos(sg);
  // sin(sigma)/sigma -> 1 at sigma = 0: no division by zero.
  const double sinc = std::abs(sg) < 1e-8 ? 1.0 - sg * sg / 6.0 : sin_s / sg;
  const double th = std::tanh(g.k1 * out.rho);
  out.v_d = g.M * th * cos_s;
  out.input.omega = out.v_d * (out.phi + sg) * sinc / out.rho + g.k2 * g.M * std::tanh(sg);
  // v_d' along the motion: rho' = -v cos s, sigma' = v sin s / rho - omega.
  const double rho_dot = -z.v * cos_s;
  const double sigma_dot = z.v * sin_s / out.rho - out.input.omega;
  const double sech2 = 1.0 - th * th;
  const double v_d_dot = g.M * (g.k1 * sech2 * rho_dot * cos_s - th * sin_s * sigma_dot);
  out.input.u = v_d_dot - g.kv * (z.v - out.v_d);
  return out;
}

}  // namespace swarm

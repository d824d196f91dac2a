#include "agent/control/unicycle.h"

#include <cmath>

#include "agent/control/lane_math.h"

namespace swarm {

UnicycleState UnicycleDerivative(const UnicycleState& z, const UnicycleInput& in) {
  return {z.v * std::cos(z.theta), z.v * std::sin(z.theta), in.omega, in.u};
}

UnicycleState StepUnicycleRk4(const UnicycleState& z, const UnicycleInput& in, double dt,
                              Eigen::Vector2d* heading_after) {
  // theta and v are linear in time under a held input, so the RK4 stages are evaluated
  // at theta, theta + omega dt/2 (twice: k2 == k3) and theta + omega dt. Their cosines
  // and sines follow from one sincos of theta and one of omega dt/2 by rotation, which
  // halves the transcendental work of a naive RK4.
  const double half = 0.5 * dt;
  const double c0 = LaneCos(z.theta);
  const double s0 = LaneSin(z.theta);
  double sh, ch;  // sin and cos of the half-step turn
  HalfTurnSinCos(in.omega * half, sh, ch);
  const double cm = c0 * ch - s0 * sh;  // cos(theta + omega dt/2)
  const double sm = s0 * ch + c0 * sh;
  const double c1 = cm * ch - sm * sh;  // cos(theta + omega dt)
  const double s1 = sm * ch + cm * sh;
  const double vm = z.v + in.u * half;
  const double v1 = z.v + in.u * dt;
  const double w = dt / 6.0;
  UnicycleState next;
  next.x = z.x + w * (z.v * c0 + 4.0 * vm * cm + v1 * c1);
  next.y = z.y + w * (z.v * s0 + 4.0 * vm * sm + v1 * s1);
  next.theta = z.theta + in.omega * dt;
  next.v = v1;
  if (heading_after) *heading_after = {c1, s1};
  return next;
}

}  // namespace swarm

#include "agent/control/unicycle3d.h"

#include <cmath>

namespace swarm {
namespace {

// e_v at (theta, phi): the unit velocity direction.
Eigen::Vector3d VelocityDirection(double theta, double phi) {
  const double cp = std::cos(phi);
  return {std::cos(theta) * cp, std::sin(theta) * cp, std::sin(phi)};
}

}  // namespace

Unicycle3DFrame ComputeUnicycle3DFrame(const Unicycle3DState& z) {
  const double ct = std::cos(z.theta);
  const double st = std::sin(z.theta);
  const double cp = std::cos(z.phi);
  const double sp = std::sin(z.phi);
  return {{ct * cp, st * cp, sp}, {-ct * sp, -st * sp, cp}, {-st, ct, 0.0}};
}

Eigen::Vector3d Unicycle3DVelocity(const Unicycle3DState& z) {
  return z.v * VelocityDirection(z.theta, z.phi);
}

Eigen::Matrix3d Unicycle3DInputMatrix(const Unicycle3DState& z) {
  return Unicycle3DInputMatrix(z.v, ComputeUnicycle3DFrame(z));
}

Eigen::Matrix3d Unicycle3DInputMatrix(double v, const Unicycle3DFrame& f) {
  // Columns: d r''/d omega, d r''/d tau, d r''/d u (eq. 2.12 with z up); e_ph.z = cos(phi).
  Eigen::Matrix3d a;
  a.col(0) = v * f.e_ph.z() * f.e_th;
  a.col(1) = v * f.e_ph;
  a.col(2) = f.e_v;
  return a;
}

Unicycle3DState Unicycle3DDerivative(const Unicycle3DState& z, const Unicycle3DInput& in) {
  const Eigen::Vector3d r_dot = Unicycle3DVelocity(z);
  return {r_dot.x(), r_dot.y(), r_dot.z(), in.omega, in.tau, in.u};
}

Unicycle3DState StepUnicycle3DRk4(const Unicycle3DState& z, const Unicycle3DInput& in, double dt) {
  // Classical RK4 k1..k4 for the position are the velocities at the stage states; with a
  // held input those have theta, phi, v exactly at t, t + dt/2 (k2 and k3) and t + dt.
  const double half = 0.5 * dt;
  const Eigen::Vector3d k1 = z.v * VelocityDirection(z.theta, z.phi);
  const Eigen::Vector3d k23 =
      (z.v + in.u * half) * VelocityDirection(z.theta + in.omega * half, z.phi + in.tau * half);
  const Eigen::Vector3d k4 =
      (z.v + in.u * dt) * VelocityDirection(z.theta + in.omega * dt, z.phi + in.tau * dt);
  const Eigen::Vector3d p = z.Position() + (dt / 6.0) * (k1 + 4.0 * k23 + k4);
  Unicycle3DState next;
  next.x = p.x();
  next.y = p.y();
  next.z = p.z();
  next.theta = z.theta + in.omega * dt;
  next.phi = z.phi + in.tau * dt;
  next.v = z.v + in.u * dt;
  return next;
}

}  // namespace swarm

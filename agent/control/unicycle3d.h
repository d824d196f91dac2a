#pragma once
// The 3D unicycle with acceleration, eq. (2.10) in the consistent form of docs/math.md
// section 3 (z up, phi = climb angle; the printed text calls it alpha and flips the sign of
// z' in eq. 2.12):
//
//   x' = v cos(theta) cos(phi),  y' = v sin(theta) cos(phi),  z' = v sin(phi),
//   theta' = omega,  phi' = tau,  v' = u.
//
// Along a trajectory r'' = A(z) [omega, tau, u]^T (eq. 2.12-2.13) with
//
//   A = [v cos(phi) e_th | v e_ph | e_v],   det A = v^2 cos(phi),
//
// where e_v = [c_th c_ph, s_th c_ph, s_ph] (along the velocity), e_ph = [-c_th s_ph,
// -s_th s_ph, c_ph] (pitch up) and e_th = [-s_th, c_th, 0] (yaw left) form an orthonormal
// frame, right-handed in the order (e_th, e_ph, e_v). A is singular at v = 0 and at |phi| = pi/2.

#include <Eigen/Core>

namespace swarm {

struct Unicycle3DState {
  double x = 0.0;
  double y = 0.0;
  double z = 0.0;      ///< altitude, m (z up)
  double theta = 0.0;  ///< heading in the xy plane, rad; not wrapped by the integrator
  double phi = 0.0;    ///< climb angle above the xy plane, rad; not wrapped by the integrator
  double v = 0.0;      ///< speed along e_v, m/s

  Eigen::Vector3d Position() const { return {x, y, z}; }
};

struct Unicycle3DInput {
  double omega = 0.0;  ///< heading rate theta', rad/s
  double tau = 0.0;    ///< climb-angle rate phi', rad/s
  double u = 0.0;      ///< acceleration along e_v, m/s^2
};

/// The body directions of math.md section 3 at a state: the input u accelerates along
/// e_v, tau along e_ph (scaled by v), omega along e_th (scaled by v cos(phi)).
struct Unicycle3DFrame {
  Eigen::Vector3d e_v;
  Eigen::Vector3d e_ph;
  Eigen::Vector3d e_th;
};

/// e_v, e_ph, e_th at the state's heading and climb angle.
Unicycle3DFrame ComputeUnicycle3DFrame(const Unicycle3DState& z);

/// The velocity r' = v e_v in frame I.
Eigen::Vector3d Unicycle3DVelocity(const Unicycle3DState& z);

/// The input matrix A of eq. (2.13), math.md section 3: r'' = A [omega, tau, u]^T.
Eigen::Matrix3d Unicycle3DInputMatrix(const Unicycle3DState& z);
/// The same from the speed and the frame already evaluated at the state
/// (cos(phi) = e_ph.z): [v e_ph.z e_th | v e_ph | e_v].
Eigen::Matrix3d Unicycle3DInputMatrix(double v, const Unicycle3DFrame& f);

/// Time derivative of the state, eq. (2.10).
Unicycle3DState Unicycle3DDerivative(const Unicycle3DState& z, const Unicycle3DInput& in);

/// One classical RK4 step of length dt with the input held constant over the step
/// (zero-order hold), like StepUnicycleRk4. The derivative does not depend on the position
/// and theta, phi, v are linear in time under a held input, so the stages k2 and k3
/// coincide; the implementation evaluates the velocity at the three distinct stage times.
Unicycle3DState StepUnicycle3DRk4(const Unicycle3DState& z, const Unicycle3DInput& in, double dt);

}  // namespace swarm

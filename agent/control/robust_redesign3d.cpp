#include "agent/control/robust_redesign3d.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "agent/control/formation_controller3d.h"
#include "agent/control/robust_redesign.h"

namespace swarm {

Eigen::Matrix2d AxisLyapunovMatrix(const FormationGains3D& gains, int axis) {
  return PolePairLyapunovMatrix(gains.j[axis], gains.k[axis]);
}

double RobustLyapunov3D(const FormationGains3D& gains, const Eigen::Vector3d& E,
                        const Eigen::Vector3d& E_dot) {
  double v = 0.0;
  for (int i = 0; i < 3; ++i) {
    const Eigen::Vector2d chi(E[i], E_dot[i]);
    v += chi.dot(AxisLyapunovMatrix(gains, i) * chi);
  }
  return v;
}

RobustTerm3D ComputeRobustTerm3D(const FormationGains3D& gains, const RobustOptions3D& options,
                                 const Eigen::Vector3d& E, const Eigen::Vector3d& E_dot,
                                 const Eigen::Matrix3d& A) {
  // Bm^T P chi = A^T w with w_i = (P_i chi_i)_2 = p12_i E_i + p22_i E_i': P is block
  // diagonal over the axes and Bm puts A's row i on E_i'' (math.md 5.3).
  Eigen::Vector3d w;
  for (int i = 0; i < 3; ++i) {
    const Eigen::Matrix2d p = AxisLyapunovMatrix(gains, i);
    w[i] = p(1, 0) * E[i] + p(1, 1) * E_dot[i];
  }
  RobustTerm3D term;
  term.mu = 2.0 * A.transpose() * w;
  const double mu_norm = term.mu.norm();
  const double scale = options.rho / (1.0 - options.k);
  term.in_boundary_layer = mu_norm <= options.epsilon;
  const Eigen::Vector3d du =
      -scale * term.mu / (term.in_boundary_layer ? options.epsilon : mu_norm);
  term.du = {du[0], du[1], du[2]};
  return term;
}

RobustBound3D RobustUltimateBound3D(const FormationGains3D& gains, const RobustOptions3D& options) {
  using Solver = Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>;
  Eigen::Vector3d lambda_min, lambda_max, inverse_11, inverse_22;
  for (int i = 0; i < 3; ++i) {
    const Eigen::Matrix2d p = AxisLyapunovMatrix(gains, i);
    const Eigen::Vector2d ev = Solver(p).eigenvalues();
    lambda_min[i] = ev.minCoeff();
    lambda_max[i] = ev.maxCoeff();
    // max of E_i^2 (of E_i'^2) over chi_i^T P_i chi_i <= c is c (P_i^-1)_11 (_22).
    inverse_11[i] = p(1, 1) / p.determinant();
    inverse_22[i] = p(0, 0) / p.determinant();
  }
  RobustBound3D b;
  // V' < 0 outside |chi|^2 <= rho epsilon / 4; the largest V on that ball.
  b.level = options.rho * options.epsilon / 4.0 * lambda_max.maxCoeff();
  for (int i = 0; i < 3; ++i) b.axis[i] = std::sqrt(b.level / lambda_min[i]);
  // The level set splits c* among the axes; |E|^2 is largest with all of it on the axis
  // of the largest (P_i^-1)_11.
  b.position = std::sqrt(b.level * inverse_11.maxCoeff());
  b.velocity = std::sqrt(b.level * inverse_22.maxCoeff());
  b.chi = std::sqrt(b.level / lambda_min.minCoeff());
  return b;
}

}  // namespace swarm

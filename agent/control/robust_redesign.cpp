#include "agent/control/robust_redesign.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "agent/control/formation_controller.h"

namespace swarm {

Eigen::Matrix2d PolePairLyapunovMatrix(double g, double l) {
  const double a = g * l;  // g l
  const double b = g + l;  // g + l
  const double p12 = 1.0 / (2.0 * a);
  const double p22 = (1.0 + 1.0 / a) / (2.0 * b);
  const double p11 = b * p12 + a * p22;
  Eigen::Matrix2d p;
  p << p11, p12, p12, p22;
  return p;
}

Eigen::Matrix2d ChannelLyapunovMatrix(const ChannelGains& gains) {
  return PolePairLyapunovMatrix(gains.gamma, gains.lambda);
}

RobustTerm ComputeRobustTerm(const FormationGains& gains, const RobustOptions& options,
                             const FormationErrors& e) {
  RobustTerm term;
  const Eigen::Matrix2d pl = options.weight_distance * ChannelLyapunovMatrix(gains.distance);
  const Eigen::Matrix2d pt = options.weight_angle * ChannelLyapunovMatrix(gains.angle);
  // Bm^T P chi = M^T (P12 E + P22 E'), with P's blocks diagonal over the two channels.
  const Eigen::Vector2d w(pl(1, 0) * e.e_l + pl(1, 1) * e.e_l_dot,
                          pt(1, 0) * e.e_theta + pt(1, 1) * e.e_theta_dot);
  Eigen::Matrix2d m;  // rows: channels l, theta; columns: inputs omega, u (eq. 2.8)
  m << e.C, e.B, e.CC, e.BB;
  term.mu = 2.0 * m.transpose() * w;
  const double mu_norm = term.mu.norm();
  const double scale = options.rho / (1.0 - options.k);
  term.in_boundary_layer = mu_norm <= options.epsilon;
  const Eigen::Vector2d du =
      -scale * term.mu / (term.in_boundary_layer ? options.epsilon : mu_norm);
  term.du = {du.x(), du.y()};
  return term;
}

double ChiNorm(const FormationErrors& e) {
  return std::sqrt(e.e_l * e.e_l + e.e_theta * e.e_theta + e.e_l_dot * e.e_l_dot +
                   e.e_theta_dot * e.e_theta_dot);
}

RobustBound RobustUltimateBound(const FormationGains& gains, const RobustOptions& options) {
  using Solver = Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>;
  const Eigen::Vector2d ev_l = Solver(ChannelLyapunovMatrix(gains.distance)).eigenvalues();
  const Eigen::Vector2d ev_t = Solver(ChannelLyapunovMatrix(gains.angle)).eigenvalues();
  const double level =
      options.rho * options.epsilon / 4.0 * std::max(ev_l.maxCoeff(), ev_t.maxCoeff());
  const double min_l = options.weight_distance * ev_l.minCoeff();
  const double min_t = options.weight_angle * ev_t.minCoeff();
  RobustBound b;
  b.distance = std::sqrt(level / min_l);
  b.angle = std::sqrt(level / min_t);
  b.chi = std::sqrt(level / std::min(min_l, min_t));
  return b;
}

}  // namespace swarm

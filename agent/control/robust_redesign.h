#pragma once
// The Lyapunov redesign of eq. (3.6)-(3.12), corrected in docs/math.md section 5, for the
// 2D formation errors. With the feedback-linearizing law of eq. (2.9) in force, the
// stacked error chi = [E; E'], E = [e_l, e_theta], obeys
//
//   chi' = H chi + Bm (du + delta),   Bm = [0; M],   M = [[C, B], [CC, BB]]
//
// where the inputs are ordered [omega, u], H is the designed linear error dynamics of both
// channels (poles -gamma, -lambda), du is the extra input added here and delta the
// disturbance on the inputs. With V = chi^T P chi, H^T P + P H = -Q, mu = 2 Bm^T P chi and
// |delta| <= rho + k |du| (0 <= k < 1):
//
//   du = -(rho / (1 - k)) mu / |mu|        when |mu| > epsilon,
//   du = -(rho / (1 - k)) mu / epsilon     inside the boundary layer,
//
// which gives V' <= -chi^T Q chi outside the layer (eq. 3.12). Inside it,
//   mu^T (du + delta) <= rho |mu| (1 - |mu| / epsilon) <= rho epsilon / 4
// (k cancels), so V' < 0 wherever chi^T Q chi > rho epsilon / 4. chi therefore enters and
// stays in the level set V <= c* = max of V over {chi^T Q chi <= rho epsilon / 4}. With
// Q = diag(q_l I, q_t I) over the channels, P = diag(q_l P_l0, q_t P_t0) (P_c0 solves the
// channel's equation for -I), so
//
//   c* = (rho epsilon / 4) max_c lambda_max(P_c0)
//   |(e_c, e_c')| <= sqrt(c* / (q_c lambda_min(P_c0)))   per channel  (RobustUltimateBound)
//
// math.md section 5 takes Q = I (q_l = q_t = 1). The weights exist because the channels'
// units differ (e_l in m^2, e_theta in rad) and so do their input gains: |[C, B]| ~
// 2 rho_i sqrt(v^2 + 1) but |[CC, BB]| ~ sqrt(v^2 + 1) / rho_i, so with Q = I the term
// barely acts on e_theta. Raising q_t
// tightens the e_theta bound by 1/sqrt(q_t).
//
// The bound assumes the feedback-linearizing law is in force and the input limits do not
// clip its output (clipping breaks chi' = H chi + Bm (du + delta)).
//
// The layer makes du continuous in chi, which is what removes the chattering of the pure
// unit-vector law. Inside the layer du is linear feedback with gain about
// 2 rho q_c |M_c|^2 p22_c / ((1 - k) epsilon) per channel; in a sampled loop that gain must
// stay well below 1/dt, which is what bounds epsilon from below.

#include <Eigen/Core>

#include "agent/control/formation_errors.h"

namespace swarm {

struct ChannelGains;
struct FormationGains;

/// Lyapunov redesign settings: |delta| <= rho + k |du| is the assumed disturbance bound.
struct RobustOptions {
  bool enabled = false;
  double rho = 0.0;              ///< bound of |[delta_omega, delta_u]| (constant), >= 0
  double k = 0.0;                ///< share of du the disturbance may scale with, in [0, 1)
  double epsilon = 0.1;          ///< boundary layer half-width on |mu|, > 0
  double weight_distance = 1.0;  ///< q_l of Q, > 0
  double weight_angle = 1.0;     ///< q_t of Q, > 0
};

/// The derived ultimate bounds (see above), reached after the transient.
struct RobustBound {
  double distance = 0.0;  ///< on |(e_l, e_l')|
  double angle = 0.0;     ///< on |(e_theta, e_theta')|
  double chi = 0.0;       ///< on |chi|
};

struct RobustTerm {
  UnicycleInput du;                              ///< added to the nominal [omega, u]
  Eigen::Vector2d mu = Eigen::Vector2d::Zero();  ///< 2 Bm^T P chi, ordered [omega, u]
  bool in_boundary_layer = false;
};

/// The solution P of H^T P + P H = -I for H = [[0, 1], [-g l, -(g + l)]] (poles -g, -l,
/// both > 0), acting on (e, e'). Closed form (math.md section 1's Lyapunov function,
/// halved): p12 = 1/(2 g l), p22 = (1 + 1/(g l))/(2 (g + l)), p11 = (g + l) p12 + g l p22.
/// Symmetric in g and l. Shared by the 2D channels and the 3D axes (robust_redesign3d.h).
Eigen::Matrix2d PolePairLyapunovMatrix(double g, double l);

/// P_c0 of one channel: PolePairLyapunovMatrix(gamma, lambda).
Eigen::Matrix2d ChannelLyapunovMatrix(const ChannelGains& gains);

/// The redesign's input for the errors of one tick (e must carry the e_theta branch the
/// controller uses, and the M entries B, C, BB, CC of eq. 2.8).
RobustTerm ComputeRobustTerm(const FormationGains& gains, const RobustOptions& options,
                             const FormationErrors& e);

/// |chi| = |[e_l, e_theta, e_l', e_theta']|: the state of the redesign's Lyapunov function.
double ChiNorm(const FormationErrors& e);

/// The ultimate bounds derived above, for a constant rho.
RobustBound RobustUltimateBound(const FormationGains& gains, const RobustOptions& options);

}  // namespace swarm

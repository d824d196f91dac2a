#pragma once
// The Lyapunov redesign of eq. (3.6)-(3.12) for the 3D formation errors (docs/math.md
// section 5.3; the 2D term is robust_redesign.h). With the feedback-linearizing law of
// eq. (2.16) in force (mode fl, the soft rate bound and the climb blend not acting, the
// input limits not clipping), the plant executing [omega, tau, u] + du + delta gives
//
//   E'' = -(J + K) E' - J K E + A (du + delta),   A = [v cos(phi) e_th | v e_ph | e_v]
//
// so each axis i has chi_i = (E_i, E_i'), chi_i' = H_i chi_i + [0; 1] A_i (du + delta) with
// H_i = [[0, 1], [-j_i k_i, -(j_i + k_i)]] and A_i the i-th row of A. With
// H_i^T P_i + P_i H_i = -I (Q = I: the three axes share their unit, m, and A's columns
// reach every axis alike), V = sum_i chi_i^T P_i chi_i and w_i = p12_i E_i + p22_i E_i':
//
//   V' = -|chi|^2 + mu^T (du + delta),   mu = 2 A^T w   (ordered [omega, tau, u])
//
// and with |delta| <= rho + k |du| (0 <= k < 1) the boundary-layer unit-vector law
//
//   du = -(rho / (1 - k)) mu / max(|mu|, epsilon)
//
// gives V' <= -|chi|^2 outside the layer and mu^T (du + delta) <= rho epsilon / 4 inside
// it, so V' < 0 wherever |chi|^2 > rho epsilon / 4. chi therefore enters and stays in
// V <= c* = (rho epsilon / 4) max_i lambda_max(P_i), where
//
//   |(E_i, E_i')| <= sqrt(c* / lambda_min(P_i))     per axis
//   |E|           <= sqrt(c* max_i (P_i^-1)_11)      the position error pos_err
//   |E'|          <= sqrt(c* max_i (P_i^-1)_22)
//
// (RobustUltimateBound3D). Inside the layer du is linear feedback with gain about
// 2 rho p22 max(v^2, 1) / ((1 - k) epsilon) on E'; in a loop sampled at dt it must stay
// well below 1/dt, which bounds epsilon from below.

#include <Eigen/Core>

#include "agent/control/unicycle3d.h"

namespace swarm {

struct FormationGains3D;

/// Lyapunov redesign settings of a 3D agent: |delta| <= rho + k |du| is the assumed bound
/// of delta = [delta_omega, delta_tau, delta_u].
struct RobustOptions3D {
  bool enabled = false;
  double rho = 0.0;      ///< bound of |[delta_omega, delta_tau, delta_u]| (constant), >= 0
  double k = 0.0;        ///< share of du the disturbance may scale with, in [0, 1)
  double epsilon = 0.1;  ///< boundary layer half-width on |mu|, > 0
};

struct RobustTerm3D {
  Unicycle3DInput du;                            ///< added to the nominal [omega, tau, u]
  Eigen::Vector3d mu = Eigen::Vector3d::Zero();  ///< 2 A^T w, ordered [omega, tau, u]
  bool in_boundary_layer = false;
};

/// The derived ultimate bounds (see above), reached after the transient.
struct RobustBound3D {
  double level = 0.0;                              ///< c*: V ends at most this
  Eigen::Vector3d axis = Eigen::Vector3d::Zero();  ///< on |(E_i, E_i')|, per axis
  double position = 0.0;                           ///< on |E|, m
  double velocity = 0.0;                           ///< on |E'|, m/s
  double chi = 0.0;                                ///< on |chi| = |[E; E']|
};

/// P_i of axis i (0, 1, 2 for x, y, z): the solution of H_i^T P + P H_i = -I, acting on
/// (E_i, E_i').
Eigen::Matrix2d AxisLyapunovMatrix(const FormationGains3D& gains, int axis);

/// V = sum_i chi_i^T P_i chi_i, the redesign's Lyapunov function at the errors E, E'.
double RobustLyapunov3D(const FormationGains3D& gains, const Eigen::Vector3d& E,
                        const Eigen::Vector3d& E_dot);

/// The redesign's input for the errors E = r - r*, E' = r' - r*' of one tick, with the
/// input matrix A of the state (Unicycle3DInputMatrix).
RobustTerm3D ComputeRobustTerm3D(const FormationGains3D& gains, const RobustOptions3D& options,
                                 const Eigen::Vector3d& E, const Eigen::Vector3d& E_dot,
                                 const Eigen::Matrix3d& A);

/// The ultimate bounds derived above, for a constant rho.
RobustBound3D RobustUltimateBound3D(const FormationGains3D& gains, const RobustOptions3D& options);

}  // namespace swarm

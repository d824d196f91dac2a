#pragma once
// The 3D formation reference and the feedback-linearizing formation controller of
// eq. (2.13)-(2.16) for the 3D unicycle (agent/control/unicycle3d.h), in the consistent form of
// docs/math.md section 3 (z up, phi = climb angle).
//
// Reference. The leader publishes VL1 and VL2 as 3D point kinematics. The formation frame
// B has its origin at VL1, x_B along the horizontal projection of q = r_v2 - r_v1 (yaw
// phi_v = atan2(q_y, q_x)) and z_B = z_I, so the frame only yaws. A slot is a vector b in
// frame B; its point and derivatives in frame I are
//
//   r*   = r_v1   + Rz(phi_v) b
//   r*'  = r_v1'  + phi_v' Rz'(phi_v) b
//   r*'' = r_v1'' + phi_v'' Rz'(phi_v) b - phi_v'^2 Rz_xy(phi_v) b
//
// with Rz' = dRz/dphi_v and Rz_xy the rotation restricted to the xy plane: b_z is a fixed
// altitude offset and does not rotate.
//
// Law. E = r - r*, E'' = A [omega, tau, u]^T - r*'' (eq. 2.13). With the per-axis gains
// j, k > 0 of FormationGains3D,
//
//   nu = -(J + K) E' - J K E,   J = diag(j), K = diag(k)
//   a  = r*'' + nu,   u = a.e_v,   tau = a.e_ph / v,   omega = a.e_th / (v cos(phi))
//
// which solves A [omega, tau, u]^T = a exactly (A's columns are v cos(phi) e_th, v e_ph,
// e_v and the frame is orthonormal) and gives E'' + (j + k) E' + j k E = 0 on each axis.
// math.md section 3 and eq. (2.14) write nu = (J + K) E' - K J E for J, K Hurwitz, i.e.
// negative; in terms of positive gains J = -diag(j), K = -diag(k) that is the form above.
// Read with positive J, K (as a gain table would give them) the printed form is unstable.
//
// det A = v^2 cos(phi): the law is singular at v = 0 and at |phi| = pi/2. Those states, and
// a leader pair without a horizontal direction, are detected and reported through
// ControlMode3D with a bounded fallback, never a division by zero. Near the thresholds the
// rates are bounded softly and the climb fallback is blended in, so that the input is
// continuous across them (docs/math.md section 3.5).
//
// Sampled and held (docs/math.md section 8.7): with ControlLaw::kHold (the default) the
// regular mode chooses the held input so that each axis's sampled error follows the exact
// discrete-time map of E_i'' + (j_i + k_i) E_i' + j_i k_i E_i = 0 over the hold, predicting
// the agent with the plant's own RK4 step (StepUnicycle3DRk4) and the leaders from their
// latest samples, as the 2D law does per channel; kContinuous evaluates the formula above at
// each tick and holds it (an O(dt) bias).
//
// Robust term. With ControllerOptions3D::robust enabled, the regular mode adds the
// Lyapunov-redesign input du of robust_redesign3d.h (eq. 3.6-3.12, docs/math.md section
// 5.3) to [omega, tau, u] before the soft rate bound, the climb blend and the limits, which
// then act on the sum; the other modes do not add it (there E'' = A [omega, tau, u] - r*''
// is not linearized, so the derivation does not hold).

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <limits>
#include <optional>
#include <string_view>

#include "agent/control/hold_design.h"
#include "agent/control/robust_redesign3d.h"
#include "agent/control/unicycle3d.h"

namespace swarm {

/// Position, velocity and acceleration of a point in frame I.
struct PointKinematics3D {
  Eigen::Vector3d p = Eigen::Vector3d::Zero();  ///< position, m
  Eigen::Vector3d v = Eigen::Vector3d::Zero();  ///< velocity, m/s
  Eigen::Vector3d a = Eigen::Vector3d::Zero();  ///< acceleration, m/s^2
};

/// What an agent knows of the 3D formation's reference, as published by the leader.
struct VirtualLeaders3D {
  PointKinematics3D vl1;  ///< VL1 = O_B, the origin of the formation frame B
  PointKinematics3D vl2;  ///< VL2; only its horizontal offset from VL1 orients frame B
};

/// The leader pair's quantities every agent's law needs: VL1's kinematics and the yaw
/// phi_v of frame B with its first two derivatives, computed from the xy components of
/// q = r_v2 - r_v1 exactly as in the 2D ComputeLeaderGeometry (math.md section 1:
/// phi_v'' = (q x q'')/|q|^2 - 2 (q x q')(q.q')/|q|^4 with q'' the relative acceleration).
struct LeaderGeometry3D {
  PointKinematics3D vl1;
  double phi_v = 0.0;       ///< rad, in (-pi, pi]
  double phi_v_dot = 0.0;   ///< rad/s
  double phi_v_ddot = 0.0;  ///< rad/s^2
  bool valid = false;       ///< false when |q_xy| < 1e-9 m (phi_v undefined)
};

/// Fills a LeaderGeometry3D; `valid` is false when the horizontal distance between VL1
/// and VL2 is below 1e-9 m, and phi_v and its derivatives are then 0.
LeaderGeometry3D ComputeLeaderGeometry3D(const VirtualLeaders3D& leaders);

/// The reference point r* of the slot b (in frame B) with its analytic first and second
/// derivatives, in frame I (see the file comment). Throws std::invalid_argument if
/// leaders.valid is false.
PointKinematics3D SlotReference3D(const LeaderGeometry3D& leaders, const Eigen::Vector3d& slot_b);

/// Per-axis gains: E_i'' + (j_i + k_i) E_i' + j_i k_i E_i = 0, so axis i has the poles
/// -j_i and -k_i. All must be finite and > 0. The defaults are the paper's 2D gains
/// (lambda = 0.5, gamma = 0.4) on every axis.
struct FormationGains3D {
  Eigen::Vector3d j = Eigen::Vector3d::Constant(0.5);  ///< 1/s
  Eigen::Vector3d k = Eigen::Vector3d::Constant(0.4);  ///< 1/s
};

/// What the robot can do, as InputLimits for the 2D agent: every law's output is clamped
/// to |omega| <= omega_max, |tau| <= tau_max, |u| <= u_max, and the speed is kept in
/// [v_min, v_max] by limiting u to speed_limit_gain (v_max - v) from above and
/// speed_limit_gain (v_min - v) from below (an exponential approach, so a sampled loop with
/// dt * gain < 1 never crosses the bound). Defaults: unlimited.
struct InputLimits3D {
  double omega_max = std::numeric_limits<double>::infinity();  ///< rad/s
  double tau_max = std::numeric_limits<double>::infinity();    ///< rad/s
  double u_max = std::numeric_limits<double>::infinity();      ///< m/s^2
  double v_min = -std::numeric_limits<double>::infinity();     ///< m/s
  double v_max = std::numeric_limits<double>::infinity();      ///< m/s
  double speed_limit_gain = 10.0;                              ///< 1/s

  bool Unlimited() const;
};

struct ControllerOptions3D {
  FormationGains3D gains;
  /// The regular mode's law: designed for the hold (math.md section 8.7) or eq. 2.16 held.
  ControlLaw law = ControlLaw::kHold;
  InputLimits3D limits;
  /// The Lyapunov-redesign term added to the feedback-linearizing law (eq. 3.6-3.12).
  RobustOptions3D robust;
  /// Below this |v| (m/s) tau = a.e_ph / v and omega are ill-conditioned: low-speed
  /// fallback.
  double singular_speed = 1e-2;
  /// Below this cos(phi) (|phi| within about 0.01 rad of pi/2, or beyond it) omega =
  /// a.e_th / (v cos(phi)) is ill-conditioned: climb-singular fallback. In (0, 1).
  double singular_cos = 1e-2;
  /// Bound of |omega| and |tau| in the fallbacks.
  double fallback_rate_max = 2.0;  ///< rad/s
  /// Bound of |u| in the fallbacks.
  double fallback_accel_max = 5.0;  ///< m/s^2
  /// Climb-singular fallback: tau = -climb_recovery_gain wrap(phi), clamped.
  double climb_recovery_gain = 1.0;  ///< 1/s
  /// No-leaders fallback: u = -fallback_brake_gain v, omega = tau = 0.
  double fallback_brake_gain = 1.0;  ///< 1/s
};

/// Which law produced a 3D agent's input. The numeric values cross the wire in
/// AgentState.mode for 3D agents; they are a separate enumeration from the 2D ControlMode,
/// whose values 1 and 2 mean something else (low_speed / at_leader there), so a reader
/// must know the agent's dimension to decode the field.
enum class ControlMode3D : std::uint8_t {
  kFeedbackLinearization = 0,  ///< eq. (2.16), regular
  kLowSpeed = 1,               ///< |v| < singular_speed: rates bounded, u = a.e_v
  kClimbSingular = 2,          ///< cos(phi) < singular_cos: omega = 0, phi driven to 0
  kNoLeaders = 3,              ///< no horizontal VL1->VL2 direction: braking
};

/// Short, stable name of a mode ("fl", "low_speed", "climb_singular", "no_leaders").
std::string_view ControlMode3DName(ControlMode3D mode);
/// Inverse of ControlMode3DName; nullopt for an unknown name.
std::optional<ControlMode3D> ControlMode3DFromName(std::string_view name);
/// Validated conversion from the wire value; nullopt when out of range.
std::optional<ControlMode3D> ControlMode3DFromValue(std::uint8_t value);

struct ControlOutput3D {
  Unicycle3DInput input;
  ControlMode3D mode = ControlMode3D::kFeedbackLinearization;
  Eigen::Vector3d E = Eigen::Vector3d::Zero();      ///< r - r*, m (zero without leaders)
  Eigen::Vector3d E_dot = Eigen::Vector3d::Zero();  ///< r' - r*', m/s
  double pos_err = 0.0;                             ///< |E|, m
  /// true when InputLimits3D changed the law's output, or near a singularity the soft rate
  /// bound or the blend into the climb fallback did (the error then leaves eq. 2.16's
  /// designed dynamics)
  bool saturated = false;
  /// The robust term added to the regular mode's input before the soft bound, the blend
  /// and the limits (zero unless robust.enabled and the mode is fl).
  Unicycle3DInput robust;
};

/// What the 3D law works from besides the leaders and the plant: the slot vector b in
/// frame B, and what the law designed for the hold remembers (math.md section 8.7). Eq.
/// 2.16 itself has no memory (no branch, no mode hysteresis). Passed in and out like the
/// 2D ControllerState so both laws are driven alike.
struct ControllerState3D {
  Eigen::Vector3d slot_b = Eigen::Vector3d::Zero();
  struct Hold {
    /// VL1's and phi_v's accelerations at the latest contiguous samples (section 8.4).
    AccelerationHistory<Eigen::Vector3d> vl1;
    AccelerationHistory<double> phi_v;
    /// The end t + dt of the latest step that followed the design (unsaturated, mode fl);
    /// a step starting there continues the designed coordinates, any other is an entry.
    /// NaN: none.
    double designed_until = std::numeric_limits<double>::quiet_NaN();
    /// Per axis x, y, z, the deviation d of the designed coordinates from the designed
    /// trajectory that the latest step was predicted to leave; d decays deadbeat.
    std::array<Eigen::Vector2d, 3> deviation{
        {Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero()}};
    /// The axes' designs for the hold `design_dt` (recomputed when dt changes).
    double design_dt = 0.0;
    std::array<HoldChannelDesign, 3> axes{};
  } hold;
};

/// The per-agent 3D law. Holds its options only (the parameters); the slot comes in a
/// ControllerState3D.
class FormationController3D {
 public:
  /// Throws std::invalid_argument if a gain or option is not finite and > 0 (limits may
  /// be infinite), singular_cos is not below 1, or v_min is not below v_max; with the
  /// robust term enabled, unless rho is finite and >= 0, k in [0, 1) and epsilon > 0.
  explicit FormationController3D(const ControllerOptions3D& options);

  const ControllerOptions3D& options() const { return options_; }

  /// The state of a law that starts tracking `slot_b`. Throws std::invalid_argument if
  /// slot_b is not finite.
  static ControllerState3D Start(const Eigen::Vector3d& slot_b);
  /// `state` with its slot replaced (reshaping): the leaders' history carries over, the
  /// next step is an entry of the hold law (the errors jump). Validates as Start.
  static ControllerState3D Reslot(const ControllerState3D& state, const Eigen::Vector3d& slot_b);

  /// Evaluates the law for state z against the leaders of this tick, then the limits,
  /// from the law's state `in` (made by Start or Reslot), for an input held over `hold`
  /// (options().law == kHold designs the regular mode's input for it; hold.dt <= 0 or
  /// kContinuous: eq. 2.16 held). The state after the evaluation goes to `*next`, which may
  /// be `&in`; nullptr discards it.
  ControlOutput3D Compute(const ControllerState3D& in, const Unicycle3DState& z,
                          const LeaderGeometry3D& leaders, const HoldInterval& hold,
                          ControllerState3D* next) const;
  /// The same with no hold known: eq. 2.16 evaluated at z (the continuous-time law).
  ControlOutput3D Compute(const ControllerState3D& in, const Unicycle3DState& z,
                          const LeaderGeometry3D& leaders,
                          ControllerState3D* next = nullptr) const {
    return Compute(in, z, leaders, HoldInterval{}, next);
  }

 private:
  ControlOutput3D ComputeUnlimited(ControllerState3D& state, const Unicycle3DState& z,
                                   const LeaderGeometry3D& leaders, const HoldInterval& hold) const;
  /// The held input of the regular mode designed for `hold` (math.md section 8.7).
  Unicycle3DInput HoldInput(ControllerState3D::Hold& memory, const Unicycle3DState& z,
                            const Unicycle3DFrame& f, const ControlOutput3D& errors,
                            const PointKinematics3D& ref, const Eigen::Vector3d& slot_b,
                            const LeaderGeometry3D& leaders, const HoldInterval& hold) const;
  /// The climb-singular fallback's input (`along` = a.e_v).
  Unicycle3DInput ClimbRecoveryInput(const Unicycle3DState& z, double along) const;
  ControllerOptions3D options_;
};

/// x where |x| <= bound / 2; beyond, bound / 2 (1 + tanh((|x| - bound / 2) / (bound / 2)))
/// with x's sign: continuously differentiable, strictly below `bound` in magnitude (bound
/// itself once tanh rounds to 1). How the 3D law bounds its rates near the singularities.
double SoftBound(double x, double bound);

/// The analytic solution of e'' + (j + k) e' + j k e = 0 on each axis from E(0) = e0,
/// E'(0) = e0_dot: e(t) = ((k e0 + e0') exp(-j t) - (j e0 + e0') exp(-k t)) / (k - j), and
/// its limit (e0 + (e0' + j e0) t) exp(-j t) where j == k.
Eigen::Vector3d ClosedLoopError3D(const FormationGains3D& gains, const Eigen::Vector3d& e0,
                                  const Eigen::Vector3d& e0_dot, double t);

}  // namespace swarm

#pragma once
// The feedback-linearizing formation controller of eq. (2.9) for the 2D unicycle with
// acceleration, in the corrected closed form of docs/math.md section 1:
//
//   F = -(g_l + l_l) e_l' - g_l l_l e_l - D
//   G = -(g_t + l_t) e_th' - g_t l_t e_th - DD
//   a* = F/(2 rho2) r + G [-r_y, r_x]        (the agent acceleration that realises both)
//   u = a*.h(theta),   omega = a*.hp(theta) / v
//
// which gives e'' + (g + l) e' + g l e = 0 on each channel. det[[C,B],[CC,BB]] = -2 v, so
// the law is singular only at v = 0 (and at rho = 0, where e_theta is undefined). Those
// cases are detected and reported through ControlMode, with a bounded fallback, never a
// division by zero.
//
// Sampled and held (docs/math.md section 8): with ControlLaw::kHold (the default) the
// regular mode chooses the held input so that the sampled errors follow the exact
// discrete-time map of those dynamics over each hold, predicting the agent with the
// plant's own RK4 step and the leaders from their latest samples; kContinuous evaluates
// the formula above at each tick and holds it (an O(dt) bias).

#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <string_view>

#include "agent/control/formation_errors.h"
#include "agent/control/hold_design.h"
#include "agent/control/polar_controller.h"
#include "agent/control/robust_redesign.h"
#include "agent/control/unicycle.h"
#include "agent/control/virtual_leaders.h"

namespace swarm {

/// Gains of one error channel: e'' + (gamma + lambda) e' + gamma lambda e = 0, so the
/// channel's poles are -gamma and -lambda. Both must be > 0.
struct ChannelGains {
  double lambda = 0.5;
  double gamma = 0.4;
};

/// Gains of both channels; the defaults are the paper's (lambda = 0.5, gamma = 0.4).
struct FormationGains {
  ChannelGains distance;  ///< e_l channel
  ChannelGains angle;     ///< e_theta channel
};

/// The standstill (polar) controller and the hysteresis that switches to it: the agent
/// enters polar mode when |v| < enter_speed (or it sits on VL1) and leaves it only when
/// both its speed and its slot's speed exceed exit_speed, so it cannot chatter between the
/// two laws, and a slot at rest is held by the polar law.
struct StandstillOptions {
  bool enabled = true;
  PolarGains gains;
  double enter_speed = 0.02;  ///< m/s
  double exit_speed = 0.1;    ///< m/s, > enter_speed
};

/// What the robot can do. Every law's output is clamped to |omega| <= omega_max and
/// |u| <= u_max, and the speed is kept in [v_min, v_max] by limiting u to
/// speed_limit_gain (v_max - v) from above and speed_limit_gain (v_min - v) from below (an
/// exponential approach, so a sampled loop with dt * gain < 1 never crosses the bound).
/// Defaults: unlimited.
struct InputLimits {
  double omega_max = std::numeric_limits<double>::infinity();  ///< rad/s
  double u_max = std::numeric_limits<double>::infinity();      ///< m/s^2
  double v_min = -std::numeric_limits<double>::infinity();     ///< m/s
  double v_max = std::numeric_limits<double>::infinity();      ///< m/s
  double speed_limit_gain = 10.0;                              ///< 1/s

  bool Unlimited() const {
    return std::isinf(omega_max) && std::isinf(u_max) && std::isinf(v_min) && std::isinf(v_max);
  }
};

struct ControllerOptions {
  FormationGains gains;
  /// The regular mode's law: designed for the hold (math.md section 8) or eq. 2.9 held.
  ControlLaw law = ControlLaw::kHold;
  StandstillOptions standstill;
  InputLimits limits;
  /// The Lyapunov-redesign term added to the feedback-linearizing law (eq. 3.6-3.12).
  RobustOptions robust;
  /// Below this |v| (m/s) omega = a*.hp/v is ill-conditioned: low-speed fallback.
  double singular_speed = 1e-2;
  /// Below this distance to VL1 (m) e_theta is undefined: at-leader fallback.
  double singular_distance = 1e-3;
  /// Bounds of the fallback inputs.
  double fallback_omega_max = 2.0;  ///< rad/s
  double fallback_accel_max = 5.0;  ///< m/s^2
  /// At-leader fallback: u = -brake_gain v, omega = 0 (brake along the heading).
  double fallback_brake_gain = 1.0;  ///< 1/s
};

/// Which law produced the input. The numeric values cross the wire (AgentState.mode).
enum class ControlMode : std::uint8_t {
  kFeedbackLinearization = 0,  ///< eq. (2.9), regular
  kLowSpeedFallback = 1,       ///< |v| < singular_speed: omega clamped
  kAtLeaderFallback = 2,       ///< rho < singular_distance: braking, omega = 0
  kNoLeaders = 3,              ///< VL1 and VL2 coincide or no leader data: braking
  kPolar = 4,                  ///< the standstill controller (eq. 3.1-3.5)
};

/// Short, stable name of a mode ("fl", "low_speed", "at_leader", "no_leaders", "polar").
std::string_view ControlModeName(ControlMode mode);
/// Inverse of ControlModeName; nullopt for an unknown name.
std::optional<ControlMode> ControlModeFromName(std::string_view name);
/// Validated conversion from the wire value; nullopt when out of range.
std::optional<ControlMode> ControlModeFromValue(std::uint8_t value);

struct ControlOutput {
  UnicycleInput input;
  ControlMode mode = ControlMode::kFeedbackLinearization;
  /// Errors with e_theta on the controller's continuous branch.
  FormationErrors errors;
  /// |r_i - r_i*|, m.
  double pos_err = 0.0;
  /// True when InputLimits changed the law's output.
  bool saturated = false;
  /// The robust term included in `input` (zero unless robust.enabled and the law is fl).
  UnicycleInput robust;
};

/// What the law remembers from one evaluation to the next, kept by the caller (the agent
/// core) and passed in and out of FormationController2D::Compute, which is const:
///  - the slot it tracks;
///  - the branch of e_theta, so a wrap of angle(r) - phi_v - alpha by 2 pi never restarts
///    the transient: chosen at the first evaluation after Start or Reslot (wrapped to
///    (-pi, pi]) and continued from then on;
///  - the hysteresis of StandstillOptions: whether the polar law is in force.
struct ControllerState {
  Slot slot;
  /// e_theta on the continuous branch at the latest evaluation that set one; nullopt
  /// until the first such evaluation after Start or Reslot.
  std::optional<double> e_theta_branch;
  bool polar_active = false;
  /// What the law designed for the hold remembers (math.md section 8).
  struct Hold {
    /// VL1's and phi_v's accelerations at the latest contiguous samples (section 8.4).
    AccelerationHistory<Eigen::Vector2d> vl1;
    AccelerationHistory<double> phi_v;
    /// The end t + dt of the latest step that followed the design (unsaturated, regular
    /// mode); a step starting there continues the designed coordinates, any other is an
    /// entry (section 8.3). NaN: none.
    double designed_until = std::numeric_limits<double>::quiet_NaN();
    /// Per channel, the deviation d of the designed coordinates from the designed
    /// trajectory that the latest step's input was predicted to leave (its one input per
    /// channel places only the matched combination, section 8.5); d decays deadbeat.
    Eigen::Vector2d deviation_distance = Eigen::Vector2d::Zero();
    Eigen::Vector2d deviation_angle = Eigen::Vector2d::Zero();
    /// The channels' designs for the hold `design_dt` (recomputed when dt changes).
    double design_dt = 0.0;
    HoldChannelDesign distance, angle;

    /// Remembers the leaders' sample of the hold starting at hold.t (section 8.4).
    void Remember(const LeaderGeometry& leaders, const HoldInterval& hold);
    /// The channels' designs for a hold of dt > 0 with `gains`, made again only when dt
    /// changed.
    void DesignFor(const FormationGains& gains, double dt);
    /// VL1 and phi_v at the end of a hold of dt from the latest sample `leaders` and the
    /// remembered trend (section 8.4).
    struct LeadersAfterHold {
      PredictedPoint<Eigen::Vector2d> vl1;
      PredictedPoint<double> phi_v;
    };
    LeadersAfterHold PredictLeaders(const LeaderGeometry& leaders, double dt) const;
  } hold;
};

/// The per-agent law. Holds its options only (the parameters); the state it evolves is a
/// ControllerState passed in and returned, so one evaluation is a function of
/// (state, z, leaders) and any runner stepping the same inputs gets the same outputs.
class FormationController2D {
 public:
  /// Throws std::invalid_argument if a gain is not finite and > 0, or an option is
  /// not finite and > 0 (the loader reports config errors; this guards the API).
  explicit FormationController2D(const ControllerOptions& options);

  const ControllerOptions& options() const { return options_; }

  /// The state of a law that starts tracking `slot`: no e_theta branch yet, the
  /// feedback-linearizing law. Throws std::invalid_argument unless slot.d is finite and
  /// > 0 and slot.alpha finite.
  static ControllerState Start(const Slot& slot);
  /// `state` with its slot replaced (reshaping): the e_theta branch restarts from the
  /// wrapped value, the standstill hysteresis carries over. Validates as Start.
  static ControllerState Reslot(const ControllerState& state, const Slot& slot);

  /// Evaluates the law for state z against the leaders of this tick, from the law's state
  /// `in` (made by Start or Reslot), for an input held over `hold` (options().law ==
  /// kHold designs the regular mode's input for it; hold.dt <= 0 or kContinuous: eq. 2.9
  /// held). The state after the evaluation goes to `*next`, which may be `&in`; nullptr
  /// discards it.
  ControlOutput Compute(const ControllerState& in, const UnicycleState& z,
                        const LeaderGeometry& leaders, const HoldInterval& hold,
                        ControllerState* next) const;
  /// The same with no hold known: eq. 2.9 evaluated at z (the continuous-time law).
  ControlOutput Compute(const ControllerState& in, const UnicycleState& z,
                        const LeaderGeometry& leaders, ControllerState* next) const {
    return Compute(in, z, leaders, HoldInterval{}, next);
  }

 private:
  ControlOutput ComputeUnlimited(ControllerState& state, const UnicycleState& z,
                                 const LeaderGeometry& leaders, const HoldInterval& hold) const;
  /// The held input of the regular mode designed for `hold` (math.md section 8.5).
  UnicycleInput HoldInput(ControllerState::Hold& memory, const UnicycleState& z,
                          const Eigen::Vector2d& heading, const FormationErrors& e,
                          const Slot& slot, const LeaderGeometry& leaders,
                          const HoldInterval& hold) const;
  ControllerOptions options_;
};

/// The largest turn |omega| dt, rad, of one hold for which the law designed for the hold
/// is used (math.md 8.5).
constexpr double kHoldMaxTurn = 0.2;

/// Whether the input the law designed for the hold chose over dt may be applied: it turns
/// the agent by at most kHoldMaxTurn and its speed v + u dt keeps v's sign and stays at
/// least singular_speed in magnitude over the hold. The design predicts the errors at the
/// hold's end through the input map at its start (eq. 2.8's M); with a large turn in one
/// hold, or the speed through the singular v = 0 within it, that prediction fails and its
/// correction grows without bound (measured: the 300-gon of config/polygon30.yaml at
/// dt = 0.01 s, gains 0.8/0.7, an agent starting 52 m off its slot went to NaN within
/// 1.5 s). Elsewhere the law falls back to eq. 2.9 held for the step.
bool HoldDesignApplies(const UnicycleInput& held, double v, double dt, double singular_speed);

/// Clamps `input` to the limits at state z (see InputLimits); true when it changed it.
bool ApplyInputLimits(const InputLimits& limits, const UnicycleState& z, UnicycleInput& input);

/// Braking along the heading: omega = 0, u = -fallback_brake_gain v, clamped to
/// fallback_accel_max. Used when there is no usable reference.
UnicycleInput BrakingInput(const UnicycleState& z, const ControllerOptions& options);

/// Stopping along the heading when the leader is lost (a realtime agent's no_leaders brake,
/// AgentCore::Brake): omega = 0 and the full fallback deceleration, u = -sign(v)
/// fallback_accel_max, down to what brings v exactly to 0 over the step `dt` held (no
/// reversal). A robot at speed v stands still after |v| / fallback_accel_max (0.4 s from
/// 2 m/s at the default 5 m/s^2); BrakingInput's u = -gain v would only decay (e^-t: 1%
/// of v after 4.6 s), far from the standstill within 2 s of a leader loss that issue #12
/// asks for.
UnicycleInput StoppingInput(const UnicycleState& z, const ControllerOptions& options, double dt);

/// The analytic solution of e'' + (g + l) e' + g l e = 0 from e(0) = e0, e'(0) = e0_dot
/// (math.md section 1); requires g != l.
double ClosedLoopError(const ChannelGains& gains, double e0, double e0_dot, double t);

}  // namespace swarm

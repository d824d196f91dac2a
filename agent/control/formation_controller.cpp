#include "agent/control/formation_controller.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "agent/control/geometry.h"

namespace swarm {
namespace {

void RequirePositive(double value, const char* name) {
  if (!std::isfinite(value) || value <= 0.0) {
    throw std::invalid_argument(std::string("ControllerOptions.") + name + " = " +
                                std::to_string(value) + ": must be finite and > 0");
  }
}

// Limits may be +infinity (no limit), but not NaN, zero or negative.
void RequirePositiveLimit(double value, const char* name) {
  if (std::isnan(value) || value <= 0.0) {
    throw std::invalid_argument(std::string("ControllerOptions.") + name + " = " +
                                std::to_string(value) + ": must be > 0 (or unlimited)");
  }
}

void RequireValidSlot(const Slot& slot) {
  RequirePositive(slot.d, "slot.d");
  if (!std::isfinite(slot.alpha)) throw std::invalid_argument("slot.alpha: must be finite");
}

// Moves e.e_theta onto the continuous branch and remembers it in `branch`: the wrapped
// value jumps by 2 pi when angle(r) - phi_v crosses the cut; the physical error does not.
void ContinueThetaBranch(FormationErrors& e, std::optional<double>& branch) {
  if (branch) e.e_theta = *branch + WrapAngle(e.e_theta - *branch);
  branch = e.e_theta;
}

}  // namespace

UnicycleInput BrakingInput(const UnicycleState& z, const ControllerOptions& o) {
  const double u =
      std::clamp(-o.fallback_brake_gain * z.v, -o.fallback_accel_max, o.fallback_accel_max);
  return {0.0, u};
}

UnicycleInput StoppingInput(const UnicycleState& z, const ControllerOptions& o, double dt) {
  const double a = o.fallback_accel_max;
  if (!(dt > 0.0)) return {0.0, z.v > 0.0 ? -a : z.v < 0.0 ? a : 0.0};
  return {0.0, std::clamp(-z.v / dt, -a, a)};
}

std::string_view ControlModeName(ControlMode mode) {
  switch (mode) {
    case ControlMode::kFeedbackLinearization:
      return "fl";
    case ControlMode::kLowSpeedFallback:
      return "low_speed";
    case ControlMode::kAtLeaderFallback:
      return "at_leader";
    case ControlMode::kNoLeaders:
      return "no_leaders";
    case ControlMode::kPolar:
      return "polar";
  }
  return "unknown";
}

std::optional<ControlMode> ControlModeFromValue(std::uint8_t value) {
  if (value > static_cast<std::uint8_t>(ControlMode::kPolar)) return std::nullopt;
  return static_cast<ControlMode>(value);
}

std::optional<ControlMode> ControlModeFromName(std::string_view name) {
  for (std::uint8_t v = 0; v <= static_cast<std::uint8_t>(ControlMode::kPolar); ++v) {
    const auto mode = static_cast<ControlMode>(v);
    if (ControlModeName(mode) == name) return mode;
  }
  return std::nullopt;
}

FormationController2D::FormationController2D(const ControllerOptions& options) : options_(options) {
  RequirePositive(options.gains.distance.lambda, "gains.distance.lambda");
  RequirePositive(options.gains.distance.gamma, "gains.distance.gamma");
  RequirePositive(options.gains.angle.lambda, "gains.angle.lambda");
  RequirePositive(options.gains.angle.gamma, "gains.angle.gamma");
  RequirePositive(options.singular_speed, "singular_speed");
  RequirePositive(options.singular_distance, "singular_distance");
  RequirePositive(options.fallback_omega_max, "fallback_omega_max");
  RequirePositive(options.fallback_accel_max, "fallback_accel_max");
  RequirePositive(options.fallback_brake_gain, "fallback_brake_gain");
  RequirePositiveLimit(options.limits.omega_max, "limits.omega_max");
  RequirePositiveLimit(options.limits.u_max, "limits.u_max");
  RequirePositive(options.limits.speed_limit_gain, "limits.speed_limit_gain");
  if (std::isnan(options.limits.v_min) || std::isnan(options.limits.v_max) ||
      !(options.limits.v_min < options.limits.v_max)) {
    throw std::invalid_argument("ControllerOptions.limits: v_min must be below v_max");
  }
  if (options.robust.enabled) {
    if (!std::isfinite(options.robust.rho) || options.robust.rho < 0.0) {
      throw std::invalid_argument("ControllerOptions.robust.rho: must be finite and >= 0");
    }
    if (!(options.robust.k >= 0.0 && options.robust.k < 1.0)) {
      throw std::invalid_argument("ControllerOptions.robust.k: must be in [0, 1)");
    }
    RequirePositive(options.robust.epsilon, "robust.epsilon");
    RequirePositive(options.robust.weight_distance, "robust.weight_distance");
    RequirePositive(options.robust.weight_angle, "robust.weight_angle");
  }
  if (options.standstill.enabled) {
    RequirePositive(options.standstill.gains.M, "standstill.gains.M");
    RequirePositive(options.standstill.gains.k1, "standstill.gains.k1");
    RequirePositive(options.standstill.gains.k2, "standstill.gains.k2");
    RequirePositive(options.standstill.gains.kv, "standstill.gains.kv");
    RequirePositive(options.standstill.enter_speed, "standstill.enter_speed");
    if (!(options.standstill.exit_speed > options.standstill.enter_speed)) {
      throw std::invalid_argument(
          "ControllerOptions.standstill.exit_speed must exceed enter_speed (hysteresis)");
    }
  }
}

ControllerState FormationController2D::Start(const Slot& slot) {
  RequireValidSlot(slot);
  ControllerState state;
  state.slot = slot;
  return state;
}

ControllerState FormationController2D::Reslot(const ControllerState& state, const Slot& slot) {
  RequireValidSlot(slot);
  ControllerState next = state;
  next.slot = slot;
  next.e_theta_branch.reset();
  return next;
}

ControlOutput FormationController2D::Compute(const ControllerState& in, const UnicycleState& z,
                                             const LeaderGeometry& leaders,
                                             ControllerState* next) const {
  if (next != &in) {
    // The law evolves its state in place: in a copy of `in`, handed out afterwards.
    ControllerState state = in;
    ControlOutput out = Compute(state, z, leaders, &state);
    if (next) *next = state;
    return out;
  }
  ControlOutput out = ComputeUnlimited(*next, z, leaders);
  out.saturated = ApplyInputLimits(options_.limits, z, out.input);
  return out;
}

bool ApplyInputLimits(const InputLimits& l, const UnicycleState& z, UnicycleInput& input) {
  if (l.Unlimited()) return false;
  const UnicycleInput wanted = input;
  double u_hi = l.u_max, u_lo = -l.u_max;
  if (std::isfinite(l.v_max)) u_hi = std::min(u_hi, l.speed_limit_gain * (l.v_max - z.v));
  if (std::isfinite(l.v_min)) u_lo = std::max(u_lo, l.speed_limit_gain * (l.v_min - z.v));
  input.u = u_lo <= u_hi ? std::clamp(input.u, u_lo, u_hi) : u_hi;
  input.omega = std::clamp(input.omega, -l.omega_max, l.omega_max);
  return input.u != wanted.u || input.omega != wanted.omega;
}

ControlOutput FormationController2D::ComputeUnlimited(ControllerState& state,
                                                      const UnicycleState& z,
                                                      const LeaderGeometry& leaders) const {
  const Slot& slot = state.slot;
  ControlOutput out;
  if (!leaders.valid) {
    out.mode = ControlMode::kNoLeaders;
    out.input = BrakingInput(z, options_);
    return out;
  }
  const Eigen::Vector2d h = Heading(z.theta);  // h(theta), for the errors and the law
  FormationErrors e = ComputeFormationErrors(z, h, leaders, slot);
  out.pos_err = (z.Position() - SlotPosition(leaders, slot)).norm();
  const double singular_rho2 = options_.singular_distance * options_.singular_distance;
  const StandstillOptions& st = options_.standstill;
  if (st.enabled) {
    // Hysteresis: in at low speed (or on VL1); out only at a clearly higher speed and
    // while the slot itself moves (a slot at rest needs v -> 0, where the feedback
    // linearization is singular: the standstill controller holds it).
    const bool on_leader = e.rho2 < 4.0 * singular_rho2;
    if (state.polar_active) {
      const Eigen::Vector2d slot_velocity =
          leaders.vl1.v + slot.d * leaders.phi_v_dot * HeadingPerp(leaders.phi_v + slot.alpha);
      state.polar_active =
          !(std::abs(z.v) > st.exit_speed && slot_velocity.norm() > st.exit_speed && !on_leader);
    } else {
      state.polar_active = std::abs(z.v) < st.enter_speed || on_leader;
    }
  }
  if (state.polar_active) {
    if (e.rho2 > 0.0) ContinueThetaBranch(e, state.e_theta_branch);
    const PolarControl pc =
        ComputePolarControl(z, SlotPosition(leaders, slot), leaders.phi_v, st.gains);
    out.mode = ControlMode::kPolar;
    out.input = pc.input;
    out.errors = e;
    return out;
  }
  if (e.rho2 < singular_rho2) {
    out.mode = ControlMode::kAtLeaderFallback;
    out.input = BrakingInput(z, options_);
    if (state.e_theta_branch) e.e_theta = *state.e_theta_branch;
    out.errors = e;
    return out;
  }

  ContinueThetaBranch(e, state.e_theta_branch);

  const ChannelGains& gl = options_.gains.distance;
  const ChannelGains& gt = options_.gains.angle;
  const double F = -(gl.gamma + gl.lambda) * e.e_l_dot - gl.gamma * gl.lambda * e.e_l - e.D;
  const double G =
      -(gt.gamma + gt.lambda) * e.e_theta_dot - gt.gamma * gt.lambda * e.e_theta - e.DD;
  const Eigen::Vector2d r_perp(-e.r.y(), e.r.x());
  const Eigen::Vector2d a_star = (F / (2.0 * e.rho2)) * e.r + G * r_perp;
  const double c = h.x();                                  // cos(theta)
  const double s = h.y();                                  // sin(theta)
  const double along = a_star.x() * c + a_star.y() * s;    // a*.h(theta)
  const double across = -a_star.x() * s + a_star.y() * c;  // a*.hp(theta)

  if (std::abs(z.v) < options_.singular_speed) {
    // det = -2 v -> 0: keep the acceleration along the heading (it builds up speed) and
    // turn as if v were at the threshold, both bounded.
    const double v_floor = std::copysign(options_.singular_speed, z.v);
    out.mode = ControlMode::kLowSpeedFallback;
    out.input.u = std::clamp(along, -options_.fallback_accel_max, options_.fallback_accel_max);
    out.input.omega =
        std::clamp(across / v_floor, -options_.fallback_omega_max, options_.fallback_omega_max);
  } else {
    out.mode = ControlMode::kFeedbackLinearization;
    out.input.u = along;
    out.input.omega = across / z.v;
    if (options_.robust.enabled) {
      // Only where eq. (2.9) linearizes exactly is chi' = H chi + Bm (du + delta) true.
      out.robust = ComputeRobustTerm(options_.gains, options_.robust, e).du;
      out.input.u += out.robust.u;
      out.input.omega += out.robust.omega;
    }
  }
  out.errors = e;
  return out;
}

double ClosedLoopError(const ChannelGains& gains, double e0, double e0_dot, double t) {
  const double g = gains.gamma;
  const double l = gains.lambda;
  return ((l * e0 + e0_dot) * std::exp(-g * t) - (g * e0 + e0_dot) * std::exp(-l * t)) / (l - g);
}

}  // namespace swarm

#include "agent/control/formation_controller.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "agent/control/geometry.h"
#include "agent/control/lane_math.h"

namespace swarm {
namespace {

// Corrections of the held input on the RK4 prediction (math.md 8.5). One leaves a residual
// of the matched combinations that the deviation loop removes in the next holds; more
// change the Table I run's pos_err by less than 5e-9 m (measured).
constexpr int kHoldCorrections = 1;

}  // namespace

bool HoldDesignApplies(const UnicycleInput& held, double v, double dt, double singular_speed) {
  const double v_end = v + held.u * dt;
  const bool keeps_speed = v > 0.0 ? v_end >= singular_speed : v_end <= -singular_speed;
  return std::abs(held.omega) * dt <= kHoldMaxTurn && keeps_speed;
}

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

void ControllerState::Hold::Remember(const LeaderGeometry& leaders, const HoldInterval& hold) {
  vl1.Add(hold.t, leaders.vl1.a, hold.dt);
  phi_v.Add(hold.t, leaders.phi_v_ddot, hold.dt);
}

void ControllerState::Hold::DesignFor(const FormationGains& gains, double dt) {
  if (design_dt == dt) return;
  distance = DesignHoldChannel(gains.distance.gamma, gains.distance.lambda, dt);
  angle = DesignHoldChannel(gains.angle.gamma, gains.angle.lambda, dt);
  design_dt = dt;
}

ControllerState::Hold::LeadersAfterHold ControllerState::Hold::PredictLeaders(
    const LeaderGeometry& leaders, double dt) const {
  return {PredictPoint(leaders.vl1.p, leaders.vl1.v, leaders.vl1.a,
                       vl1.Trend(Eigen::Vector2d::Zero()), dt),
          PredictPoint(leaders.phi_v, leaders.phi_v_dot, leaders.phi_v_ddot, phi_v.Trend(0.0), dt)};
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
  next.hold.designed_until = std::numeric_limits<double>::quiet_NaN();  // errors jump: entry
  return next;
}

ControlOutput FormationController2D::Compute(const ControllerState& in, const UnicycleState& z,
                                             const LeaderGeometry& leaders,
                                             const HoldInterval& hold,
                                             ControllerState* next) const {
  if (next != &in) {
    // The law evolves its state in place: in a copy of `in`, handed out afterwards.
    ControllerState state = in;
    ControlOutput out = Compute(state, z, leaders, hold, &state);
    if (next) *next = state;
    return out;
  }
  ControlOutput out = ComputeUnlimited(*next, z, leaders, hold);
  out.saturated = ApplyInputLimits(options_.limits, z, out.input);
  // A clipped input does not follow the design: the next step is an entry (math.md 8.3).
  if (out.saturated) next->hold.designed_until = std::numeric_limits<double>::quiet_NaN();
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
                                                      const LeaderGeometry& leaders,
                                                      const HoldInterval& hold) const {
  const Slot& slot = state.slot;
  ControlOutput out;
  const bool designing = DesignsForHold(options_.law, hold);
  // Whether this step continues the designed coordinates is decided by the previous one;
  // unless the regular mode's hold law runs below, the next step is an entry.
  const double designed_until = state.hold.designed_until;
  state.hold.designed_until = std::numeric_limits<double>::quiet_NaN();
  // Every sample is remembered, whatever the mode, so a hold that starts has a trend.
  if (designing && leaders.valid) state.hold.Remember(leaders, hold);
  if (!leaders.valid) {
    out.mode = ControlMode::kNoLeaders;
    out.input = BrakingInput(z, options_);
    return out;
  }
  const Eigen::Vector2d h = LaneHeading(z.theta);  // h(theta), for the errors and the law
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
  const Eigen::Vector2d a_star = (F * (0.5 / e.rho2)) * e.r + G * r_perp;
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
    if (designing) {
      state.hold.designed_until = designed_until;  // read by HoldInput: entry or not
      out.input = HoldInput(state.hold, z, h, e, slot, leaders, hold);
      if (!HoldDesignApplies(out.input, z.v, hold.dt, options_.singular_speed)) {
        // Outside the design's regime (math.md 8.5): eq. 2.9 held for this step, and the
        // next step enters the design again.
        out.input.u = along;
        out.input.omega = across / z.v;
        state.hold.designed_until = std::numeric_limits<double>::quiet_NaN();
      }
    } else {
      out.input.u = along;
      out.input.omega = across / z.v;
    }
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

UnicycleInput FormationController2D::HoldInput(ControllerState::Hold& memory,
                                               const UnicycleState& z,
                                               const Eigen::Vector2d& heading,
                                               const FormationErrors& e, const Slot& slot,
                                               const LeaderGeometry& leaders,
                                               const HoldInterval& hold) const {
  const double dt = hold.dt;
  memory.DesignFor(options_.gains, dt);
  const HoldChannelDesign& dl = memory.distance;
  const HoldChannelDesign& dth = memory.angle;
  // Entry unless the previous step followed the design and ended where this one starts:
  // then the designed state starts from the measured errors (math.md 8.3).
  const bool entry = !(std::abs(memory.designed_until - hold.t) <= 1e-6 * dt);
  memory.designed_until = hold.t + dt;
  // The designed trajectory y-hat = S^-1 chi - d (d: the deviation left by the previous
  // holds) and the deviation, both from the measured errors at an entry.
  const Eigen::Vector2d d_l = entry ? Eigen::Vector2d::Zero() : memory.deviation_distance;
  const Eigen::Vector2d d_t = entry ? Eigen::Vector2d::Zero() : memory.deviation_angle;
  const Eigen::Vector2d y_l = entry ? Eigen::Vector2d(e.e_l, e.e_l_dot)
                                    : Eigen::Vector2d(dl.Designed(e.e_l, e.e_l_dot) - d_l);
  const Eigen::Vector2d y_t = entry ? Eigen::Vector2d(e.e_theta, e.e_theta_dot)
                                    : Eigen::Vector2d(dth.Designed(e.e_theta, e.e_theta_dot) - d_t);
  const Eigen::Vector2d next_l = dl.Map(y_l);  // Phi y-hat: where the design goes
  const Eigen::Vector2d next_t = dth.Map(y_t);
  const double target_l = dl.Matched(next_l) + dl.DeviationTarget(d_l);
  const double target_t = dth.Matched(next_t) + dth.DeviationTarget(d_t);

  // M^-1 of eq. 2.9 in the closed form of math.md 1.6: the input whose error
  // accelerations at z are D + f (distance) and DD + g (angle).
  const Eigen::Vector2d r_perp(-e.r.y(), e.r.x());
  const double inv_2rho2 = 0.5 / e.rho2;
  const double inv_v = 1.0 / z.v;
  auto input_for = [&](double f, double g) {
    const Eigen::Vector2d a = (f * inv_2rho2) * e.r + g * r_perp;
    return UnicycleInput{(-a.x() * heading.y() + a.y() * heading.x()) * inv_v,
                         a.x() * heading.x() + a.y() * heading.y()};
  };
  // First guess: the held error accelerations that bring the ZOH double integrator to the
  // targets (math.md 8.5), realised at t_k; chi predicted by that double integrator.
  const double a_l = dl.HeldAcceleration(e.e_l, e.e_l_dot, target_l);
  const double a_t = dth.HeldAcceleration(e.e_theta, e.e_theta_dot, target_t);
  UnicycleInput w = input_for(a_l - e.D, a_t - e.DD);

  // The leaders at t_k + dt from their samples (math.md 8.4).
  const ControllerState::Hold::LeadersAfterHold next = memory.PredictLeaders(leaders, dt);
  const PredictedPoint<Eigen::Vector2d>& vl1 = next.vl1;
  const PredictedPoint<double>& phi = next.phi_v;
  // The errors at t_k + dt predicted for the held input w: the agent stepped by the
  // plant's own RK4, against the predicted leaders (e_theta on e's branch).
  Eigen::Vector2d chi_l, chi_t;
  auto predict = [&](const UnicycleInput& held) {
    Eigen::Vector2d h1;  // h(theta) at t_k + dt, from the step's rotation
    const UnicycleState z1 = StepUnicycleRk4(z, held, dt, &h1);
    const Eigen::Vector2d r1(z1.x - vl1.p.x(), z1.y - vl1.p.y());
    const Eigen::Vector2d rd1 = z1.v * h1 - vl1.v;
    const double rho2 = r1.squaredNorm();
    if (!(rho2 > 0.0)) return false;
    chi_l = Eigen::Vector2d(rho2 - slot.d * slot.d, 2.0 * r1.dot(rd1));
    chi_t = Eigen::Vector2d(
        e.e_theta + WrapAngle(LaneAtan2(r1.y(), r1.x()) - phi.p - slot.alpha - e.e_theta),
        Cross(r1, rd1) / rho2 - phi.v);
    return true;
  };
  // Corrections on the prediction: the residual of each matched combination mapped back
  // through the double integrator's gain and M(t_k). Whatever residual is left, and the
  // part of chi no input places, goes into the deviation d from the final prediction.
  bool predicted = predict(w);
  for (int i = 0; predicted && i < kHoldCorrections; ++i) {
    const UnicycleInput dw =
        input_for((target_l - dl.Combination(chi_l.x(), chi_l.y())) * dl.inv_gain,
                  (target_t - dth.Combination(chi_t.x(), chi_t.y())) * dth.inv_gain);
    w.omega += dw.omega;
    w.u += dw.u;
    predicted = predict(w);
  }
  if (predicted) {
    memory.deviation_distance = dl.Designed(chi_l.x(), chi_l.y()) - next_l;
    memory.deviation_angle = dth.Designed(chi_t.x(), chi_t.y()) - next_t;
  } else {  // the prediction ends on VL1, where e_theta is undefined: the next step enters
    memory.designed_until = std::numeric_limits<double>::quiet_NaN();
  }
  return w;
}

double ClosedLoopError(const ChannelGains& gains, double e0, double e0_dot, double t) {
  const double g = gains.gamma;
  const double l = gains.lambda;
  return ((l * e0 + e0_dot) * std::exp(-g * t) - (g * e0 + e0_dot) * std::exp(-l * t)) / (l - g);
}

}  // namespace swarm

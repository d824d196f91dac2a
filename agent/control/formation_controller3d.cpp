#include "agent/control/formation_controller3d.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "agent/control/geometry.h"

namespace swarm {
namespace {

// Corrections of the held input on its RK4 prediction (math.md 8.5, 8.7), as in 2D.
constexpr int kHoldCorrections3D = 1;

void RequirePositive(double value, const std::string& name) {
  if (!std::isfinite(value) || value <= 0.0) {
    throw std::invalid_argument("ControllerOptions3D." + name + " = " + std::to_string(value) +
                                ": must be finite and > 0");
  }
}

// Limits may be +infinity (no limit), but not NaN, zero or negative.
void RequirePositiveLimit(double value, const std::string& name) {
  if (std::isnan(value) || value <= 0.0) {
    throw std::invalid_argument("ControllerOptions3D." + name + " = " + std::to_string(value) +
                                ": must be > 0 (or unlimited)");
  }
}

void RequirePositive(const Eigen::Vector3d& value, const std::string& name) {
  for (int i = 0; i < 3; ++i) RequirePositive(value[i], name + "[" + std::to_string(i) + "]");
}

void RequireFiniteSlot(const Eigen::Vector3d& slot_b) {
  if (!slot_b.allFinite()) {
    throw std::invalid_argument("FormationController3D slot_b = [" + std::to_string(slot_b.x()) +
                                ", " + std::to_string(slot_b.y()) + ", " +
                                std::to_string(slot_b.z()) + "]: must be finite");
  }
}

Unicycle3DInput BrakingInput3D(const Unicycle3DState& z, const ControllerOptions3D& o) {
  const double u =
      std::clamp(-o.fallback_brake_gain * z.v, -o.fallback_accel_max, o.fallback_accel_max);
  return {0.0, 0.0, u};
}

Eigen::Vector2d Xy(const Eigen::Vector3d& a) { return a.head<2>(); }

}  // namespace

LeaderGeometry3D ComputeLeaderGeometry3D(const VirtualLeaders3D& leaders) {
  LeaderGeometry3D g;
  g.vl1 = leaders.vl1;
  // Frame B only yaws, so only the horizontal projection of q orients it; the vertical
  // offset of VL2 is irrelevant. The rest is the 2D ComputeLeaderGeometry, with q'' the
  // relative acceleration (math.md section 1).
  const Eigen::Vector2d q = Xy(leaders.vl2.p - leaders.vl1.p);
  const Eigen::Vector2d q_dot = Xy(leaders.vl2.v - leaders.vl1.v);
  const Eigen::Vector2d q_ddot = Xy(leaders.vl2.a - leaders.vl1.a);
  const double q2 = q.squaredNorm();
  g.valid = q2 > 1e-18;
  if (!g.valid) return g;
  g.phi_v = AngleOf(q);
  const double q_cross_qd = Cross(q, q_dot);
  g.phi_v_dot = q_cross_qd / q2;
  g.phi_v_ddot = Cross(q, q_ddot) / q2 - 2.0 * q_cross_qd * q.dot(q_dot) / (q2 * q2);
  return g;
}

PointKinematics3D SlotReference3D(const LeaderGeometry3D& leaders, const Eigen::Vector3d& slot_b) {
  if (!leaders.valid) {
    throw std::invalid_argument("SlotReference3D: leaders.valid is false (phi_v undefined)");
  }
  const double c = std::cos(leaders.phi_v);
  const double s = std::sin(leaders.phi_v);
  // Rz_xy(phi_v) b and Rz'(phi_v) b = d/dphi_v (Rz b): both have no z component, since
  // b_z is an altitude offset that the yaw does not move.
  const Eigen::Vector3d rotated_xy(c * slot_b.x() - s * slot_b.y(), s * slot_b.x() + c * slot_b.y(),
                                   0.0);
  const Eigen::Vector3d rotated_xy_prime(-rotated_xy.y(), rotated_xy.x(), 0.0);
  const double w = leaders.phi_v_dot;
  PointKinematics3D ref;
  ref.p = leaders.vl1.p + rotated_xy + Eigen::Vector3d(0.0, 0.0, slot_b.z());
  ref.v = leaders.vl1.v + w * rotated_xy_prime;
  ref.a = leaders.vl1.a + leaders.phi_v_ddot * rotated_xy_prime - w * w * rotated_xy;
  return ref;
}

bool InputLimits3D::Unlimited() const {
  return std::isinf(omega_max) && std::isinf(tau_max) && std::isinf(u_max) && std::isinf(v_min) &&
         std::isinf(v_max);
}

std::string_view ControlMode3DName(ControlMode3D mode) {
  switch (mode) {
    case ControlMode3D::kFeedbackLinearization:
      return "fl";
    case ControlMode3D::kLowSpeed:
      return "low_speed";
    case ControlMode3D::kClimbSingular:
      return "climb_singular";
    case ControlMode3D::kNoLeaders:
      return "no_leaders";
  }
  return "unknown";
}

std::optional<ControlMode3D> ControlMode3DFromValue(std::uint8_t value) {
  if (value > static_cast<std::uint8_t>(ControlMode3D::kNoLeaders)) return std::nullopt;
  return static_cast<ControlMode3D>(value);
}

std::optional<ControlMode3D> ControlMode3DFromName(std::string_view name) {
  for (std::uint8_t v = 0; v <= static_cast<std::uint8_t>(ControlMode3D::kNoLeaders); ++v) {
    const auto mode = static_cast<ControlMode3D>(v);
    if (ControlMode3DName(mode) == name) return mode;
  }
  return std::nullopt;
}

FormationController3D::FormationController3D(const ControllerOptions3D& options)
    : options_(options) {
  RequirePositive(options.gains.j, "gains.j");
  RequirePositive(options.gains.k, "gains.k");
  RequirePositive(options.singular_speed, "singular_speed");
  RequirePositive(options.singular_cos, "singular_cos");
  if (!(options.singular_cos < 1.0)) {
    throw std::invalid_argument("ControllerOptions3D.singular_cos = " +
                                std::to_string(options.singular_cos) + ": must be < 1");
  }
  RequirePositive(options.fallback_rate_max, "fallback_rate_max");
  RequirePositive(options.fallback_accel_max, "fallback_accel_max");
  RequirePositive(options.climb_recovery_gain, "climb_recovery_gain");
  RequirePositive(options.fallback_brake_gain, "fallback_brake_gain");
  if (options.robust.enabled) {
    const RobustOptions3D& r = options.robust;
    if (!std::isfinite(r.rho) || r.rho < 0.0) {
      throw std::invalid_argument("ControllerOptions3D.robust.rho = " + std::to_string(r.rho) +
                                  ": must be finite and >= 0");
    }
    if (!(r.k >= 0.0 && r.k < 1.0)) {
      throw std::invalid_argument("ControllerOptions3D.robust.k = " + std::to_string(r.k) +
                                  ": must be in [0, 1)");
    }
    RequirePositive(r.epsilon, "robust.epsilon");
  }
  RequirePositiveLimit(options.limits.omega_max, "limits.omega_max");
  RequirePositiveLimit(options.limits.tau_max, "limits.tau_max");
  RequirePositiveLimit(options.limits.u_max, "limits.u_max");
  RequirePositive(options.limits.speed_limit_gain, "limits.speed_limit_gain");
  if (std::isnan(options.limits.v_min) || std::isnan(options.limits.v_max) ||
      !(options.limits.v_min < options.limits.v_max)) {
    throw std::invalid_argument("ControllerOptions3D.limits: v_min (" +
                                std::to_string(options.limits.v_min) + ") must be below v_max (" +
                                std::to_string(options.limits.v_max) + ")");
  }
}

ControllerState3D FormationController3D::Start(const Eigen::Vector3d& slot_b) {
  RequireFiniteSlot(slot_b);
  ControllerState3D state;
  state.slot_b = slot_b;
  return state;
}

ControllerState3D FormationController3D::Reslot(const ControllerState3D& state,
                                                const Eigen::Vector3d& slot_b) {
  RequireFiniteSlot(slot_b);
  ControllerState3D next = state;
  next.slot_b = slot_b;
  next.hold.designed_until = std::numeric_limits<double>::quiet_NaN();  // errors jump: entry
  return next;
}

ControlOutput3D FormationController3D::Compute(const ControllerState3D& in,
                                               const Unicycle3DState& z,
                                               const LeaderGeometry3D& leaders,
                                               const HoldInterval& hold,
                                               ControllerState3D* next) const {
  if (next != &in) {
    // The law evolves its state in place: in a copy of `in`, handed out afterwards.
    ControllerState3D state = in;
    ControlOutput3D out = Compute(state, z, leaders, hold, &state);
    if (next) *next = state;
    return out;
  }
  ControlOutput3D out = ComputeUnlimited(*next, z, leaders, hold);
  const InputLimits3D& l = options_.limits;
  if (l.Unlimited()) {
    if (out.saturated) next->hold.designed_until = std::numeric_limits<double>::quiet_NaN();
    return out;
  }
  const Unicycle3DInput wanted = out.input;
  // As FormationController2D::Compute: the speed bounds act through u, so the state never
  // has to be clipped; if they conflict with u_max, the upper bound wins.
  double u_hi = l.u_max, u_lo = -l.u_max;
  if (std::isfinite(l.v_max)) u_hi = std::min(u_hi, l.speed_limit_gain * (l.v_max - z.v));
  if (std::isfinite(l.v_min)) u_lo = std::max(u_lo, l.speed_limit_gain * (l.v_min - z.v));
  out.input.u = u_lo <= u_hi ? std::clamp(out.input.u, u_lo, u_hi) : u_hi;
  out.input.omega = std::clamp(out.input.omega, -l.omega_max, l.omega_max);
  out.input.tau = std::clamp(out.input.tau, -l.tau_max, l.tau_max);
  out.saturated = out.saturated || out.input.u != wanted.u || out.input.omega != wanted.omega ||
                  out.input.tau != wanted.tau;
  // A clipped (or softly bounded, or blended) input does not follow the design: the next
  // step is an entry (math.md 8.3).
  if (out.saturated) next->hold.designed_until = std::numeric_limits<double>::quiet_NaN();
  return out;
}

ControlOutput3D FormationController3D::ComputeUnlimited(ControllerState3D& state,
                                                        const Unicycle3DState& z,
                                                        const LeaderGeometry3D& leaders,
                                                        const HoldInterval& hold) const {
  const Eigen::Vector3d& slot_b = state.slot_b;
  ControlOutput3D out;
  const bool designing = DesignsForHold(options_.law, hold);
  // Whether this step continues the designed coordinates is decided by the previous one;
  // unless the regular mode's hold law runs below, the next step is an entry.
  const double designed_until = state.hold.designed_until;
  state.hold.designed_until = std::numeric_limits<double>::quiet_NaN();
  if (designing && leaders.valid) {
    // Every sample is remembered, whatever the mode, so a hold that starts has a trend.
    state.hold.vl1.Add(hold.t, leaders.vl1.a, hold.dt);
    state.hold.phi_v.Add(hold.t, leaders.phi_v_ddot, hold.dt);
  }
  if (!leaders.valid) {
    out.mode = ControlMode3D::kNoLeaders;
    out.input = BrakingInput3D(z, options_);
    return out;
  }
  const PointKinematics3D ref = SlotReference3D(leaders, slot_b);
  out.E = z.Position() - ref.p;
  // One evaluation of the frame at z serves r' = v e_v (Unicycle3DVelocity) and A below.
  const Unicycle3DFrame f = ComputeUnicycle3DFrame(z);
  out.E_dot = z.v * f.e_v - ref.v;
  out.pos_err = out.E.norm();

  // Stable form of eq. (2.14) for positive gains (see the header): with
  // eta = E' + J E the law gives eta' = -K eta and E' = -J E + eta, a cascade of two
  // stable first-order systems per axis. math.md section 3 prints nu = (J + K) E' - K J E,
  // which is this law only when J, K are read as the Hurwitz (negative) matrices
  // -diag(j), -diag(k); with positive J, K it is unstable.
  const FormationGains3D& g = options_.gains;
  const Eigen::Vector3d nu =
      -(g.j + g.k).cwiseProduct(out.E_dot) - g.j.cwiseProduct(g.k).cwiseProduct(out.E);
  const Eigen::Vector3d a = ref.a + nu;  // the acceleration r'' that realises nu

  // A = [v cos(phi) e_th | v e_ph | e_v] with an orthonormal frame, so A^-1 a is three
  // projections, each divided by its column's length.
  const double along = a.dot(f.e_v);
  const double pitch = a.dot(f.e_ph);
  const double yaw = a.dot(f.e_th);
  const double cos_phi = f.e_ph.z();  // cos(phi)
  const double rate_max = options_.fallback_rate_max;
  const double accel_max = options_.fallback_accel_max;

  // How far the state is from each singularity, in thresholds: >= 1 outside the fallbacks.
  const double speed_margin = std::abs(z.v) / options_.singular_speed;
  const double climb_margin = cos_phi / options_.singular_cos;
  if (climb_margin < 1.0) {
    // Near (or past) vertical the heading has no effect on the velocity: stop turning,
    // pitch back towards level flight and keep the acceleration along the velocity, which
    // is the only direction A still reaches well. Checked before low speed because omega
    // is ill-conditioned here whatever v is.
    out.mode = ControlMode3D::kClimbSingular;
    out.input = ClimbRecoveryInput(z, along);
    return out;
  }
  if (speed_margin < 1.0) {
    // det A = v^2 cos(phi) -> 0: keep the acceleration along e_v (it builds up speed) and
    // turn and pitch as if |v| were at the threshold, all bounded.
    const double v_floor = std::copysign(options_.singular_speed, z.v);
    out.mode = ControlMode3D::kLowSpeed;
    out.input.u = std::clamp(along, -accel_max, accel_max);
    out.input.tau = SoftBound(pitch / v_floor, rate_max);
    out.input.omega = SoftBound(yaw / (v_floor * cos_phi), rate_max);
  } else {
    // Eq. (2.16), with the rates softly bounded by rate_max times the squared margin to
    // the nearer singularity (docs/math.md section 3.5): the bound is rate_max where the
    // fallback takes over, so the rates are continuous across the threshold (they used to
    // jump from the fallback's 2 rad/s to 1e4 rad/s just outside it), and it grows so fast
    // (2e4 rad/s at 1 m/s and level flight) that away from the thresholds the law is the
    // exact linearization (SoftBound is the identity below half its bound).
    out.mode = ControlMode3D::kFeedbackLinearization;
    const double near = std::min(speed_margin, climb_margin);
    double u = along;
    double tau = pitch / z.v;
    double omega = yaw / (z.v * cos_phi);
    if (designing) {
      state.hold.designed_until = designed_until;  // read by HoldInput: entry or not
      const Unicycle3DInput w = HoldInput(state.hold, z, f, out, ref, slot_b, leaders, hold);
      u = w.u;
      tau = w.tau;
      omega = w.omega;
    }
    if (options_.robust.enabled) {
      // Only where eq. (2.16) linearizes is chi' = H chi + Bm (du + delta) true (math.md
      // 5.3); the soft bound below then bounds the sum near the singularities.
      out.robust =
          ComputeRobustTerm3D(g, options_.robust, out.E, out.E_dot, Unicycle3DInputMatrix(z.v, f))
              .du;
      u += out.robust.u;
      tau += out.robust.tau;
      omega += out.robust.omega;
    }
    out.input.u = u;
    out.input.tau = SoftBound(tau, rate_max * speed_margin * speed_margin);
    out.input.omega = SoftBound(omega, rate_max * near * near);
    // Reported like a limit that acted: the error then leaves the designed dynamics.
    out.saturated = out.input.tau != tau || out.input.omega != omega;
  }
  if (climb_margin < 2.0) {
    out.saturated = true;  // blended with the fallback: not the designed dynamics either
    // Within a threshold of the climb fallback, blend into it smoothly (smoothstep in the
    // margin): omega goes to 0 and tau to the levelling rate without a jump at the
    // threshold.
    const double w = climb_margin - 1.0;
    const double blend = w * w * (3.0 - 2.0 * w);
    const Unicycle3DInput recovery = ClimbRecoveryInput(z, along);
    out.input.omega = blend * out.input.omega + (1.0 - blend) * recovery.omega;
    out.input.tau = blend * out.input.tau + (1.0 - blend) * recovery.tau;
    out.input.u = blend * out.input.u + (1.0 - blend) * recovery.u;
  }
  return out;
}

Unicycle3DInput FormationController3D::HoldInput(
    ControllerState3D::Hold& memory, const Unicycle3DState& z, const Unicycle3DFrame& f,
    const ControlOutput3D& errors, const PointKinematics3D& ref, const Eigen::Vector3d& slot_b,
    const LeaderGeometry3D& leaders, const HoldInterval& hold) const {
  const double dt = hold.dt;
  if (memory.design_dt != dt) {
    for (int i = 0; i < 3; ++i) {
      memory.axes[static_cast<std::size_t>(i)] =
          DesignHoldChannel(options_.gains.j[i], options_.gains.k[i], dt);
    }
    memory.design_dt = dt;
  }
  // Entry unless the previous step followed the design and ended where this one starts:
  // then the designed state starts from the measured errors (math.md 8.3).
  const bool entry = !(std::abs(memory.designed_until - hold.t) <= 1e-6 * dt);
  memory.designed_until = hold.t + dt;
  const Eigen::Vector3d& e = errors.E;
  const Eigen::Vector3d& e_dot = errors.E_dot;
  // Per axis: the designed trajectory y-hat = S^-1 chi - d, where the design goes (Phi
  // y-hat) and the target of the matched combination, with the deadbeat decay of d.
  std::array<Eigen::Vector2d, 3> next_y;
  Eigen::Vector3d target, held;
  for (int i = 0; i < 3; ++i) {
    const auto a = static_cast<std::size_t>(i);
    const HoldChannelDesign& d = memory.axes[a];
    const Eigen::Vector2d dev = entry ? Eigen::Vector2d::Zero() : memory.deviation[a];
    const Eigen::Vector2d y =
        entry ? Eigen::Vector2d(e[i], e_dot[i]) : Eigen::Vector2d(d.Designed(e[i], e_dot[i]) - dev);
    next_y[a] = d.Map(y);
    target[i] = d.Matched(next_y[a]) + d.DeviationTarget(dev);
    // First guess: the held error acceleration of the ZOH double integrator (math.md 8.5).
    held[i] = d.HeldAcceleration(e[i], e_dot[i], target[i]);
  }
  // A^-1 at t_k: the input whose r'' is `accel` (three projections, math.md 3.2).
  const double v_cos_phi = z.v * f.e_ph.z();
  auto input_for = [&](const Eigen::Vector3d& accel) {
    return Unicycle3DInput{accel.dot(f.e_th) / v_cos_phi, accel.dot(f.e_ph) / z.v,
                           accel.dot(f.e_v)};
  };
  Unicycle3DInput w = input_for(ref.a + held);

  // The leaders at t_k + dt from their samples (math.md 8.4), and the slot's reference.
  const PredictedPoint<Eigen::Vector3d> vl1 = PredictPoint(
      leaders.vl1.p, leaders.vl1.v, leaders.vl1.a, memory.vl1.Trend(Eigen::Vector3d::Zero()), dt);
  const PredictedPoint<double> phi = PredictPoint(leaders.phi_v, leaders.phi_v_dot,
                                                  leaders.phi_v_ddot, memory.phi_v.Trend(0.0), dt);
  LeaderGeometry3D predicted_leaders;
  predicted_leaders.vl1 = {vl1.p, vl1.v, vl1.a};
  predicted_leaders.phi_v = phi.p;
  predicted_leaders.phi_v_dot = phi.v;
  predicted_leaders.phi_v_ddot = phi.a;
  predicted_leaders.valid = true;
  const PointKinematics3D ref1 = SlotReference3D(predicted_leaders, slot_b);
  // The errors at t_k + dt predicted for the held input: the agent stepped by the plant's
  // own RK4 against the predicted reference.
  Eigen::Vector3d e1, e1_dot;
  auto predict = [&](const Unicycle3DInput& input) {
    const Unicycle3DState z1 = StepUnicycle3DRk4(z, input, dt);
    e1 = z1.Position() - ref1.p;
    e1_dot = Unicycle3DVelocity(z1) - ref1.v;
  };
  // Corrections on the prediction: each axis's residual of its matched combination, an
  // error acceleration through the double integrator's gain, mapped by A^-1 at t_k.
  predict(w);
  for (int n = 0; n < kHoldCorrections3D; ++n) {
    Eigen::Vector3d residual;
    for (int i = 0; i < 3; ++i) {
      const HoldChannelDesign& d = memory.axes[static_cast<std::size_t>(i)];
      residual[i] = (target[i] - d.Combination(e1[i], e1_dot[i])) / d.gain;
    }
    const Unicycle3DInput dw = input_for(residual);
    w.omega += dw.omega;
    w.tau += dw.tau;
    w.u += dw.u;
    predict(w);
  }
  // What one input per axis cannot place stays as the deviation d (math.md 8.5).
  for (int i = 0; i < 3; ++i) {
    const auto a = static_cast<std::size_t>(i);
    memory.deviation[a] = memory.axes[a].Designed(e1[i], e1_dot[i]) - next_y[a];
  }
  return w;
}

Unicycle3DInput FormationController3D::ClimbRecoveryInput(const Unicycle3DState& z,
                                                          double along) const {
  const double rate_max = options_.fallback_rate_max;
  const double accel_max = options_.fallback_accel_max;
  Unicycle3DInput in;
  in.omega = 0.0;
  in.tau = std::clamp(-options_.climb_recovery_gain * WrapAngle(z.phi), -rate_max, rate_max);
  in.u = std::clamp(along, -accel_max, accel_max);
  return in;
}

double SoftBound(double x, double bound) {
  const double half = 0.5 * bound;
  if (!(std::abs(x) > half)) return x;
  return std::copysign(half * (1.0 + std::tanh((std::abs(x) - half) / half)), x);
}

Eigen::Vector3d ClosedLoopError3D(const FormationGains3D& gains, const Eigen::Vector3d& e0,
                                  const Eigen::Vector3d& e0_dot, double t) {
  Eigen::Vector3d e;
  for (int i = 0; i < 3; ++i) {
    const double j = gains.j[i];
    const double k = gains.k[i];
    if (std::abs(k - j) <= 1e-12 * (j + k)) {
      // Repeated pole: the limit k -> j of the distinct-pole formula.
      e[i] = (e0[i] + (e0_dot[i] + j * e0[i]) * t) * std::exp(-j * t);
    } else {
      e[i] = ((k * e0[i] + e0_dot[i]) * std::exp(-j * t) -
              (j * e0[i] + e0_dot[i]) * std::exp(-k * t)) /
             (k - j);
    }
  }
  return e;
}

}  // namespace swarm

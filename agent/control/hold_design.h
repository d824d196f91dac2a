#pragma once
// The law designed for the sample-and-hold (docs/math.md section 8): the pieces the 2D and
// 3D controllers share, independent of the plant.
//
// Each error channel of the feedback-linearizing laws (eq. 2.9, 2.16) is designed to obey
// e'' + (p1 + p2) e' + p1 p2 e = 0, chi = (e, e'), chi' = H chi with H = [[0, 1],
// [-p1 p2, -(p1 + p2)]]. A real controller samples the errors at t_k = k dt and holds its
// input over [t_k, t_k + dt]. Sampled, the designed loop is the exact map
//
//   chi(t_k + dt) = Phi chi(t_k),   Phi = exp(H dt)                       (section 8.1)
//
// With one held input per channel the sampled error can follow Phi only in coordinates
// made for the hold: y = S^-1 chi = (e, s21 e + s22 e'), the designed coordinates, in
// which the pole-placed ZOH double integrator is exactly Phi (section 8.2). Each tick the
// law chooses the held input so that one combination c.y of the predicted state at
// t_k + dt equals c.(Phi y_k), c = (1 - Phi22, Phi12) / dt, the combination whose residual
// leaves no steady-state error in e (section 8.3). Where the hold starts (the law's entry,
// or after a step that did not follow the design) y_k = chi_k: the designed solution then
// starts from the measured error, not from its designed coordinates. What one input per
// channel cannot place is kept as a deviation d from the designed trajectory, removed
// deadbeat by the gains kd (section 8.5).
//
// The leaders are predicted over the hold from their latest samples: position, velocity
// and acceleration of the newest, and a quadratic through the accelerations of the last
// three contiguous samples for the jerk and snap (section 8.4).

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <optional>
#include <string_view>

namespace swarm {

/// Which formation law the agents run: the law designed for the sample-and-hold (the
/// default) or the continuous-time law of eq. 2.9 / 2.16 evaluated at each tick and held
/// (today's law, for comparison). The scenario's `controller.law`.
enum class ControlLaw : std::uint8_t { kHold = 0, kContinuous = 1 };

/// The sampling of one evaluation: the run time t of the tick and the hold dt over which
/// its input will be applied (dt <= 0: none known, the continuous-time law).
struct HoldInterval {
  double t = 0.0;
  double dt = 0.0;
};

/// Whether `law` designs this evaluation's input for `hold`: the law designed for the hold,
/// with a finite hold of dt > 0 at a finite t (otherwise the continuous-time law is held).
inline bool DesignsForHold(ControlLaw law, const HoldInterval& hold) {
  return law == ControlLaw::kHold && hold.dt > 0.0 && std::isfinite(hold.dt) &&
         std::isfinite(hold.t);
}

/// "hold" or "continuous".
std::string_view ControlLawName(ControlLaw law);
/// Inverse of ControlLawName; nullopt for an unknown name.
std::optional<ControlLaw> ControlLawFromName(std::string_view name);

/// One error channel's design for a hold of dt (docs/math.md section 8): the exact map
/// Phi, the designed coordinates y = (e, s21 e + s22 e'), and the combination the law
/// matches, as a row on chi: gamma.chi = c.(S^-1 chi).
struct HoldChannelDesign {
  double dt = 0.0;
  double phi11 = 1.0, phi12 = 0.0, phi21 = 0.0, phi22 = 1.0;  ///< Phi = exp(H dt)
  double s21 = 0.0, s22 = 1.0;                                ///< y2 = s21 e + s22 e'
  double c1 = 0.0, c2 = 1.0;                                  ///< the matched c.y
  double gamma1 = 0.0, gamma2 = 1.0;                          ///< c.(S^-1 chi) = gamma.chi
  /// gamma.(dt^2/2, dt): how the matched combination moves with a held error
  /// acceleration (the ZOH double integrator).
  double gain = 1.0;
  double inv_gain = 1.0;  ///< 1 / gain
  /// Deadbeat gains on the deviation d from the designed trajectory: Phi - g kd is
  /// nilpotent, g = S^-1 (dt^2/2, dt) (math.md 8.5).
  double kd1 = 0.0, kd2 = 0.0;

  /// The designed coordinates y = S^-1 chi of chi = (e, e').
  Eigen::Vector2d Designed(double e, double e_dot) const { return {e, s21 * e + s22 * e_dot}; }
  /// Phi y.
  Eigen::Vector2d Map(const Eigen::Vector2d& y) const {
    return {phi11 * y.x() + phi12 * y.y(), phi21 * y.x() + phi22 * y.y()};
  }
  /// The matched combination c.y.
  double Matched(const Eigen::Vector2d& y) const { return c1 * y.x() + c2 * y.y(); }
  /// What the matched combination of the deviation d should be after the hold:
  /// c.((Phi - g kd) d), the deadbeat decay of d.
  double DeviationTarget(const Eigen::Vector2d& d) const {
    return Matched(Map(d)) - gain * (kd1 * d.x() + kd2 * d.y());
  }
  /// The matched combination of chi = (e, e'): c.(S^-1 chi).
  double Combination(double e, double e_dot) const { return gamma1 * e + gamma2 * e_dot; }
  /// The held error acceleration that makes the ZOH double integrator from (e, e') reach
  /// `target` in the matched combination (the first guess of the law, before the
  /// corrections on the prediction).
  double HeldAcceleration(double e, double e_dot, double target) const {
    return (target - gamma1 * (e + e_dot * dt) - gamma2 * e_dot) * inv_gain;
  }
};

/// The design for poles -p1, -p2 (> 0; p1 == p2 allowed) and a hold of dt > 0.
HoldChannelDesign DesignHoldChannel(double p1, double p2, double dt);

/// The designed map Phi = exp(H dt) of one channel applied to (e, e'): the closed-loop
/// solution of e'' + (p1 + p2) e' + p1 p2 e = 0 after dt (p1 == p2 allowed).
Eigen::Vector2d ExactChannelMap(double p1, double p2, double dt, double e, double e_dot);

/// The trend of a sampled acceleration: a(s) = a0 + jerk s + snap s^2 / 2 about the
/// newest sample (s = 0), fitted through the accelerations of up to three contiguous
/// samples (fewer: lower order, the missing terms 0).
template <class Vec>
struct AccelerationTrend {
  Vec jerk;
  Vec snap;
};

/// Up to three samples (newest first) of one point's acceleration and when they were
/// taken, with the hold that followed each one, to tell contiguous samples.
template <class Vec>
struct AccelerationHistory {
  std::array<double, 3> t{};
  std::array<Vec, 3> a{};
  int count = 0;
  double last_hold = 0.0;  ///< the hold after the newest sample

  /// Adds the sample at time t (held over `hold` afterwards). A sample that does not
  /// follow the newest one by its hold (a gap, a repeat, a restart) starts the history
  /// anew.
  void Add(double time, const Vec& accel, double hold) {
    const bool contiguous =
        count > 0 && std::abs(t[0] + last_hold - time) <= 1e-6 * std::max(last_hold, 1e-9);
    if (!contiguous) count = 0;
    for (int i = std::min(count, 2); i > 0; --i) {
      t[static_cast<std::size_t>(i)] = t[static_cast<std::size_t>(i - 1)];
      a[static_cast<std::size_t>(i)] = a[static_cast<std::size_t>(i - 1)];
    }
    t[0] = time;
    a[0] = accel;
    count = std::min(count + 1, 3);
    last_hold = hold;
  }

  /// Newton's divided differences on the samples: jerk and snap at the newest one.
  AccelerationTrend<Vec> Trend(const Vec& zero) const {
    AccelerationTrend<Vec> trend{zero, zero};
    if (count < 2) return trend;
    const double h1 = t[0] - t[1];
    const Vec d01 = (a[0] - a[1]) / h1;
    if (count < 3) {
      trend.jerk = d01;
      return trend;
    }
    const double h2 = t[1] - t[2];
    const Vec d12 = (a[1] - a[2]) / h2;
    const Vec d012 = (d01 - d12) / (h1 + h2);
    trend.jerk = d01 + d012 * h1;  // a'(0) of a0 + d01 s + d012 s (s + h1)
    trend.snap = 2.0 * d012;
    return trend;
  }
};

/// A point's state after h from position p, velocity v, acceleration a with the trend:
/// the Taylor polynomial to the snap.
template <class Vec>
struct PredictedPoint {
  Vec p, v, a;
};
template <class Vec>
PredictedPoint<Vec> PredictPoint(const Vec& p, const Vec& v, const Vec& a,
                                 const AccelerationTrend<Vec>& trend, double h) {
  const double h2 = h * h;
  const double h3 = h2 * h;
  return {p + v * h + a * (h2 / 2.0) + trend.jerk * (h3 / 6.0) + trend.snap * (h3 * h / 24.0),
          v + a * h + trend.jerk * (h2 / 2.0) + trend.snap * (h3 / 6.0),
          a + trend.jerk * h + trend.snap * (h2 / 2.0)};
}

}  // namespace swarm

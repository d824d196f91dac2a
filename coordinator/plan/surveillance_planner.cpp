#include "coordinator/plan/surveillance_planner.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <tuple>
#include <utility>

#include "agent/control/number_text.h"

namespace swarm {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// Arcs that touch in exact arithmetic (e.g. Theta' = 0 with N = 2 pi / gamma) meet only up
// to rounding; a gap this narrow is not a gap a target could hide in.
constexpr double kGapTolerance = 1e-12;  // rad

// Short numbers for explanations read by people (the plan's fields keep full precision).
std::string Short(double v) {
  std::ostringstream os;
  os.precision(6);
  os << v;
  return os.str();
}

std::string JoinMessages(const std::vector<std::string>& messages) {
  std::string all;
  for (const auto& m : messages) all += (all.empty() ? "" : "; ") + m;
  return all;
}

std::vector<double> Linspace(double lo, double hi, int samples) {
  if (samples <= 1 || hi <= lo) return {lo};
  std::vector<double> values;
  for (int k = 0; k < samples; ++k) {
    values.push_back(k == samples - 1 ? hi : lo + (hi - lo) * k / (samples - 1));
  }
  return values;
}

double RadiusOf(const SurveillanceInputs& in) {
  return in.radius ? *in.radius : 0.5 * (in.l_min + in.l_max);
}

// Does a UAV at phase kappa (given through s = sin kappa) see the target? eq. 4.7:
// cos beta = (w - v_t s) / v_i, and |beta| <= gamma/2 <=> cos beta >= cos(gamma/2) since
// gamma/2 < pi.
bool SeesAt(double s, double v_target, double w, double cos_half,
            const std::optional<SpeedBand>& band) {
  const double v2 = v_target * v_target + w * w - 2.0 * v_target * w * s;
  if (!(v2 > 0.0)) return false;  // a UAV at rest has no heading, hence no sensor axis
  const double v = std::sqrt(v2);
  if (band && (v < band->v_min || v > band->v_max)) return false;
  return w - v_target * s >= cos_half * v;
}

// The pair at which one UAV fewer than `n_found` leaves the longest gap (so the pair that
// decides N); the first pair when n_found <= 1.
std::pair<double, double> HardestPair(SurveillanceCase c,
                                      const std::vector<std::pair<double, double>>& pairs,
                                      double gamma, int n_found, int max_agents) {
  const int probe = n_found == 0 ? max_agents : std::max(n_found - 1, 1);
  const auto slots = SurveillanceSlotAngles(c, probe, 0.0);
  std::pair<double, double> hardest = pairs.front();
  double longest = -1.0;
  for (const auto& [v_t, w] : pairs) {
    const double gap = CoverageOverPhases(slots, v_t, w, gamma).longest_gap_rad;
    if (gap > longest) {
      longest = gap;
      hardest = {v_t, w};
    }
  }
  return hardest;
}

// The smallest N covering every (v_t, w) pair at once; 0 if none <= max_agents.
int SmallestCoveringNForAll(SurveillanceCase c, const std::vector<std::pair<double, double>>& pairs,
                            double gamma, int max_agents) {
  for (int n = 1; n <= max_agents; ++n) {
    const auto slots = SurveillanceSlotAngles(c, n, 0.0);
    bool all = true;
    for (const auto& [v_t, w] : pairs) {
      if (CoverageOverPhases(slots, v_t, w, gamma).longest_gap_rad > kGapTolerance) {
        all = false;
        break;
      }
    }
    if (all) return n;
  }
  return 0;
}

// Fraction of phases kappa at which the slot's speed (eq. 4.9) is >= v_min: v_i^2 >= v_min^2
// <=> w sin kappa <= (v_t^2 + w^2 - v_min^2) / (2 v_t).
double FractionAtOrAboveSpeed(double v_target, double w, double v_min) {
  if (v_target == 0.0 || w == 0.0) {
    return v_target * v_target + w * w >= v_min * v_min ? 1.0 : 0.0;
  }
  const double c = std::clamp(
      (v_target * v_target + w * w - v_min * v_min) / (2.0 * v_target * std::abs(w)), -1.0, 1.0);
  // w > 0: sin kappa <= c; w < 0: sin kappa >= -c. Both have measure pi + 2 asin(c).
  return (kPi + 2.0 * std::asin(c)) / kTwoPi;
}

SurveillancePlan PlanCaseI(const SurveillanceInputs& in, double d) {
  SurveillancePlan p;
  p.surveillance_case = SurveillanceCase::kCaseI;
  p.radius = d;
  p.n_naive = static_cast<int>(std::ceil(kTwoPi / in.gamma));
  // eq. 4.12/4.13: max dbeta/dkappa = v_t / (v_t - |w|) over region I peaks at
  // v_t = (V_max + V_min)/2, |w| = (V_max - V_min)/2, giving (V_max + V_min) / (2 V_min).
  p.n_star_quotient = kPi * (in.v_max + in.v_min) / (in.gamma * in.v_min);
  p.n_star = static_cast<int>(std::ceil(p.n_star_quotient));
  p.delta_alpha = kTwoPi / p.n_star;
  p.design_v_target = 0.5 * (in.v_max + in.v_min);
  p.design_w = 0.5 * (in.v_max - in.v_min);
  p.max_separation_angle = kNaN;
  const double w_max = std::min(in.v_target - in.v_min, in.v_max - in.v_target);
  p.theta_rate_min = -w_max / d;
  p.theta_rate_max = w_max / d;
  p.slot_angles =
      SurveillanceSlotAngles(SurveillanceCase::kCaseI, p.n_star, in.alpha_1 ? *in.alpha_1 : 0.0);
  p.explanation = "case I: V_min <= v_t <= V_max (" + Short(in.v_min) +
                  " <= " + Short(in.v_target) + " <= " + Short(in.v_max) +
                  "); N* = ceil(pi (V_max + V_min) / (gamma V_min)) = ceil(" +
                  Short(p.n_star_quotient) + ") = " + std::to_string(p.n_star) +
                  " (eq. 4.13, sized for v_t = " + Short(p.design_v_target) +
                  ", |Theta' d| = " + Short(p.design_w) +
                  "); delta_alpha = 2 pi / N*; |Theta'| <= min(v_t - V_min, V_max - v_t) / d = " +
                  Short(p.theta_rate_max) + " rad/s (eq. 4.10)";
  return p;
}

SurveillancePlan PlanCaseII(const SurveillanceInputs& in, double d) {
  SurveillancePlan p;
  p.surveillance_case = SurveillanceCase::kCaseII;
  p.radius = d;
  p.n_naive = static_cast<int>(std::ceil(kTwoPi / in.gamma));
  // eq. 4.14: |beta| peaks at asin(v_t / w); over region II at v_t = (V_max - V_min)/2,
  // w = (V_max + V_min)/2.
  p.max_separation_angle =
      std::atan((in.v_max - in.v_min) / (2.0 * std::sqrt(in.v_max * in.v_min)));
  p.design_v_target = 0.5 * (in.v_max - in.v_min);
  p.design_w = 0.5 * (in.v_max + in.v_min);
  std::string rule;
  if (0.5 * in.gamma >= p.max_separation_angle) {
    p.n_star_quotient = kNaN;
    p.n_star = 1;
    rule = "gamma/2 = " + Short(0.5 * in.gamma) +
           " >= max|beta| = " + Short(p.max_separation_angle) + " (eq. 4.14): N* = 1 (eq. 4.16)";
  } else {
    // Delta_2 (math.md section 6) at its smallest, the pair above.
    const double delta_2 =
        2.0 * std::asin((in.v_max + in.v_min) / (in.v_max - in.v_min) * std::sin(0.5 * in.gamma)) -
        in.gamma;
    p.n_star_quotient = kPi / delta_2;
    p.n_star = static_cast<int>(std::ceil(p.n_star_quotient));
    rule =
        "N* = ceil(pi / (2 asin((V_max + V_min)/(V_max - V_min) sin(gamma/2)) - gamma)) = ceil(" +
        Short(p.n_star_quotient) + ") = " + std::to_string(p.n_star) +
        " (eq. 4.16, sized for v_t = " + Short(p.design_v_target) +
        ", Theta' d = " + Short(p.design_w) + ")";
  }
  p.delta_alpha = kPi / p.n_star;
  p.theta_rate_min = (in.v_target + in.v_min) / d;
  p.theta_rate_max = (in.v_max - in.v_target) / d;
  p.slot_angles = SurveillanceSlotAngles(SurveillanceCase::kCaseII, p.n_star,
                                         in.alpha_1 ? *in.alpha_1 : kPi / 4);
  p.explanation = "case II: v_t <= (V_max - V_min)/2 (" + Short(in.v_target) +
                  " <= " + Short(0.5 * (in.v_max - in.v_min)) + "); " + rule +
                  "; delta_alpha = pi / N* on a half circle; Theta' in [(v_t + V_min)/d, "
                  "(V_max - v_t)/d] = [" +
                  Short(p.theta_rate_min) + ", " + Short(p.theta_rate_max) +
                  "] rad/s, > 0 because the sensor looks left (eq. 4.10)";
  return p;
}

}  // namespace

const char* SurveillanceCaseName(SurveillanceCase c) {
  switch (c) {
    case SurveillanceCase::kCaseI:
      return "I";
    case SurveillanceCase::kCaseII:
      return "II";
    case SurveillanceCase::kBand:
      return "band";
    case SurveillanceCase::kTooFast:
      return "too-fast";
  }
  return "?";
}

std::vector<std::string> ValidateSurveillanceInputs(const SurveillanceInputs& in,
                                                    const std::string& where) {
  std::vector<std::string> errors;
  const std::string w = where + ".";
  if (!std::isfinite(in.v_min) || in.v_min <= 0.0) {
    errors.push_back(w + "v_min = " + NumberText(in.v_min) +
                     ": must be finite and > 0 (a UAV cannot stop or fly backward)");
  }
  if (!std::isfinite(in.v_max)) {
    errors.push_back(w + "v_max = " + NumberText(in.v_max) + ": must be finite");
  } else if (std::isfinite(in.v_min) && in.v_max <= in.v_min) {
    errors.push_back(w + "v_max = " + NumberText(in.v_max) + ": must be > v_min (" +
                     NumberText(in.v_min) + ")");
  }
  // Up to 2 pi, beta in (-pi, pi] separates seen from unseen; a 2 pi footprint sees every
  // bearing and needs no planning (one UAV).
  if (!std::isfinite(in.gamma) || in.gamma <= 0.0 || in.gamma >= kTwoPi) {
    errors.push_back(w + "gamma = " + NumberText(in.gamma) + ": must be in (0, 2 pi) rad");
  }
  if (!std::isfinite(in.v_target) || in.v_target < 0.0) {
    errors.push_back(w + "v_target = " + NumberText(in.v_target) + ": must be finite and >= 0");
  }
  if (!std::isfinite(in.l_min) || in.l_min < 0.0) {
    errors.push_back(w + "l_min = " + NumberText(in.l_min) + ": must be finite and >= 0");
  }
  if (!std::isfinite(in.l_max)) {
    errors.push_back(w + "l_max = " + NumberText(in.l_max) + ": must be finite");
  } else if (std::isfinite(in.l_min) && in.l_max <= in.l_min) {
    errors.push_back(w + "l_max = " + NumberText(in.l_max) + ": must be > l_min (" +
                     NumberText(in.l_min) + ")");
  }
  if (in.radius) {
    const double d = *in.radius;
    if (!std::isfinite(d) || d <= 0.0) {
      errors.push_back(w + "radius = " + NumberText(d) + ": must be finite and > 0");
    } else if (d < in.l_min || d > in.l_max) {
      errors.push_back(w + "radius = " + NumberText(d) + ": must lie in [l_min, l_max] = [" +
                       NumberText(in.l_min) + ", " + NumberText(in.l_max) +
                       "] or the target leaves the sensor's range");
    }
  } else if (std::isfinite(in.l_max) && in.l_max <= 0.0) {
    errors.push_back(w + "l_max = " + NumberText(in.l_max) +
                     ": must be > 0 (the radius is its midpoint)");
  }
  if (in.alpha_1 && !std::isfinite(*in.alpha_1)) {
    errors.push_back(w + "alpha_1 = " + NumberText(*in.alpha_1) + ": must be finite");
  }
  return errors;
}

InvalidSurveillanceInputs::InvalidSurveillanceInputs(std::vector<std::string> errors)
    : std::invalid_argument(JoinMessages(errors)), errors_(std::move(errors)) {}

std::vector<double> SurveillanceSlotAngles(SurveillanceCase c, int n, double alpha_1) {
  const double spacing = (c == SurveillanceCase::kCaseII ? kPi : kTwoPi) / n;
  std::vector<double> slots;
  for (int k = 0; k < n; ++k) slots.push_back(WrapAngle(alpha_1 + k * spacing));
  return slots;
}

SurveillancePlanResult PlanSurveillance(const SurveillanceInputs& in) {
  const auto errors = ValidateSurveillanceInputs(in);
  if (!errors.empty()) throw InvalidSurveillanceInputs(errors);
  const double d = RadiusOf(in);
  const double v_t = in.v_target;
  const double half_span = 0.5 * (in.v_max - in.v_min);  // (V_max - V_min)/2
  SurveillancePlanResult r;

  if (v_t > in.v_max) {
    r.surveillance_case = SurveillanceCase::kTooFast;
    r.error = "v_t = " + Short(v_t) + " exceeds V_max = " + Short(in.v_max) +
              ": some UAV would need v_i >= v_t + |Theta' d| > V_max at every Theta' (eq. 4.9, "
              "4.10), so no UAV keeps its distance to the target";
    r.remedies.push_back("raise V_max to at least v_t = " + Short(v_t) +
                         " (case I; more than that widens the Theta' range)");
    return r;
  }
  const bool in_case_i = v_t >= in.v_min;  // and v_t <= V_max, checked above
  const bool in_case_ii = v_t <= half_span;
  if (!in_case_i && !in_case_ii) {
    r.surveillance_case = SurveillanceCase::kBand;
    r.error = "v_t = " + Short(v_t) + " lies in the band ((V_max - V_min)/2, V_min) = (" +
              Short(half_span) + ", " + Short(in.v_min) +
              ") that the paper leaves undefined (eq. 4.17): case I needs v_t >= V_min and "
              "case II needs v_t <= (V_max - V_min)/2, so at every constant Theta' some slot "
              "asks for a speed below V_min (eq. 4.9, 4.10)";
    r.remedies.push_back("lower V_min to v_t = " + Short(v_t) +
                         " or less (case I; at equality only Theta' = 0)");
    r.remedies.push_back("raise V_max to 2 v_t + V_min = " + Short(2.0 * v_t + in.v_min) +
                         " or more (case II; at equality only Theta' = (v_t + V_min)/d = " +
                         Short((v_t + in.v_min) / d) + " rad/s)");
    if (in.v_max - 2.0 * v_t > 0.0) {
      r.remedies.push_back("lower V_min to V_max - 2 v_t = " + Short(in.v_max - 2.0 * v_t) +
                           " or less (case II)");
    }
    return r;
  }

  std::optional<SurveillancePlan> case_i, case_ii;
  if (in_case_i) case_i = PlanCaseI(in, d);
  if (in_case_ii) case_ii = PlanCaseII(in, d);
  if (case_i && case_ii) {
    // Only when V_max >= 3 V_min: both regions hold v_t. Fewer UAVs wins; case I on a tie
    // because it does not need the formation to spin.
    const bool take_ii = case_ii->n_star < case_i->n_star;
    SurveillancePlan chosen = take_ii ? *case_ii : *case_i;
    const SurveillancePlan& other = take_ii ? *case_i : *case_ii;
    chosen.explanation += "; v_t also lies in case " +
                          std::string(SurveillanceCaseName(other.surveillance_case)) +
                          " (V_max >= 3 V_min), which needs N* = " + std::to_string(other.n_star);
    r.plan = chosen;
  } else {
    r.plan = case_i ? *case_i : *case_ii;
  }
  r.surveillance_case = r.plan->surveillance_case;
  return r;
}

// ---------------------------------------------------------------- kinematic evaluation

SlotMotion MotionOnSlot(const Eigen::Vector2d& target_position, double target_heading,
                        double v_target, double theta, double alpha, double radius,
                        double theta_rate) {
  SlotMotion m;
  m.position = target_position + radius * Heading(theta + alpha);
  const Eigen::Vector2d velocity =
      v_target * Heading(target_heading) + theta_rate * radius * HeadingPerp(theta + alpha);
  m.speed = velocity.norm();
  m.heading = m.speed > 0.0 ? AngleOf(velocity) : 0.0;
  return m;
}

std::vector<AngleArc> DetectionArcs(double v_target, double w, double gamma,
                                    const std::optional<SpeedBand>& band) {
  const double half = 0.5 * gamma;
  const double cos_half = std::cos(half);
  // The truth of SeesAt can change only where cos beta = cos(gamma/2) — the roots of
  // (w - v_t s)^2 = cos^2(g) (v_t^2 + w^2 - 2 v_t w s), i.e.
  //   s = (w sin^2 g +- cos g sqrt(v_t^2 - w^2 sin^2 g)) / v_t,  g = gamma/2
  // — or where v_i crosses a band edge: s = (v_t^2 + w^2 - V^2) / (2 v_t w).
  std::vector<double> cuts = {-1.0, 1.0};
  const double sin_half = std::sin(half);
  const double disc = v_target * v_target - w * w * sin_half * sin_half;
  if (v_target > 0.0 && disc >= 0.0) {
    const double root = cos_half * std::sqrt(disc);
    cuts.push_back((w * sin_half * sin_half + root) / v_target);
    cuts.push_back((w * sin_half * sin_half - root) / v_target);
  }
  if (band && v_target * w != 0.0) {
    for (double v : {band->v_min, band->v_max}) {
      cuts.push_back((v_target * v_target + w * w - v * v) / (2.0 * v_target * w));
    }
  }
  cuts.erase(
      std::remove_if(cuts.begin(), cuts.end(), [](double s) { return !(s >= -1.0 && s <= 1.0); }),
      cuts.end());
  std::sort(cuts.begin(), cuts.end());

  // Maximal runs of s where the target is seen.
  std::vector<std::pair<double, double>> seen;
  for (std::size_t k = 0; k + 1 < cuts.size(); ++k) {
    const double lo = cuts[k], hi = cuts[k + 1];
    if (!(hi > lo)) continue;
    if (!SeesAt(0.5 * (lo + hi), v_target, w, cos_half, band)) continue;
    if (!seen.empty() && seen.back().second == lo) {
      seen.back().second = hi;
    } else {
      seen.emplace_back(lo, hi);
    }
  }
  // s in [s_lo, s_hi] holds on kappa in [asin s_lo, asin s_hi] and its mirror about pi/2.
  std::vector<AngleArc> arcs;
  for (const auto& [s_lo, s_hi] : seen) {
    const double k_lo = std::asin(s_lo), k_hi = std::asin(s_hi);
    arcs.push_back({k_lo, k_hi});
    arcs.push_back({kPi - k_hi, kPi - k_lo});
  }
  return arcs;
}

PhaseCoverage CoverageOverPhases(const std::vector<double>& slot_angles, double v_target, double w,
                                 double gamma, const std::optional<SpeedBand>& band) {
  const auto arcs = DetectionArcs(v_target, w, gamma, band);
  // Phase phi is seen by slot i when phi + alpha_i lies in an arc: shift each arc by
  // -alpha_i and put it on [0, 2 pi), splitting it where it wraps.
  std::vector<std::pair<double, double>> pieces;
  for (double alpha : slot_angles) {
    for (const AngleArc& a : arcs) {
      const double width = a.hi - a.lo;
      if (width >= kTwoPi) return {1.0, 0.0};
      double lo = std::fmod(a.lo - alpha, kTwoPi);
      if (lo < 0.0) lo += kTwoPi;
      const double hi = lo + width;
      if (hi > kTwoPi) {
        pieces.emplace_back(lo, kTwoPi);
        pieces.emplace_back(0.0, hi - kTwoPi);
      } else {
        pieces.emplace_back(lo, hi);
      }
    }
  }
  if (pieces.empty()) return {0.0, kTwoPi};
  std::sort(pieces.begin(), pieces.end());
  double uncovered = 0.0, longest = 0.0;
  auto add_gap = [&](double gap) {
    if (gap <= kGapTolerance) return;
    uncovered += gap;
    longest = std::max(longest, gap);
  };
  double reach = pieces.front().second;
  const double first = pieces.front().first;
  for (std::size_t k = 1; k < pieces.size(); ++k) {
    add_gap(pieces[k].first - reach);
    reach = std::max(reach, pieces[k].second);
  }
  add_gap(first + kTwoPi - reach);  // across phi = 0
  return {1.0 - uncovered / kTwoPi, longest};
}

CoverageVerification VerifySurveillancePlan(const SurveillanceInputs& in,
                                            const SurveillancePlan& plan,
                                            const CoverageSearchOptions& options) {
  const SurveillanceCase c = plan.surveillance_case;
  const double d = plan.radius > 0.0 ? plan.radius : RadiusOf(in);
  CoverageVerification v;

  // At the given v_t, over the plan's Theta' range.
  std::vector<std::pair<double, double>> here;
  for (double rate : Linspace(plan.theta_rate_min, plan.theta_rate_max, options.rate_samples)) {
    here.emplace_back(in.v_target, rate * d);
  }
  v.n_at_target_speed = SmallestCoveringNForAll(c, here, in.gamma, options.max_agents);
  v.hardest_theta_rate =
      HardestPair(c, here, in.gamma, v.n_at_target_speed, options.max_agents).second / d;
  v.plan_worst_coverage = 1.0;
  for (const auto& [v_t, w] : here) {
    const auto cov = CoverageOverPhases(plan.slot_angles, v_t, w, in.gamma);
    v.plan_worst_coverage = std::min(v.plan_worst_coverage, cov.fraction);
    v.plan_worst_gap_rad = std::max(v.plan_worst_gap_rad, cov.longest_gap_rad);
  }

  // Every (v_t, w) pair of the case (eq. 4.10), which N* is sized for.
  std::vector<std::pair<double, double>> all;
  const bool case_ii = c == SurveillanceCase::kCaseII;
  const double vt_lo = case_ii ? 0.0 : in.v_min;
  const double vt_hi = case_ii ? 0.5 * (in.v_max - in.v_min) : in.v_max;
  for (double v_t : Linspace(vt_lo, vt_hi, options.speed_samples)) {
    const double w_lo = case_ii ? v_t + in.v_min : -std::min(v_t - in.v_min, in.v_max - v_t);
    const double w_hi = case_ii ? in.v_max - v_t : std::min(v_t - in.v_min, in.v_max - v_t);
    for (double w : Linspace(w_lo, w_hi, options.rate_samples)) all.emplace_back(v_t, w);
  }
  v.n_case_wide = SmallestCoveringNForAll(c, all, in.gamma, options.max_agents);
  std::tie(v.hardest_case_v_target, v.hardest_case_w) =
      HardestPair(c, all, in.gamma, v.n_case_wide, options.max_agents);
  return v;
}

BandAdvice AdviseBand(const SurveillanceInputs& in, int max_band_agents, int rate_samples) {
  const auto errors = ValidateSurveillanceInputs(in);
  if (!errors.empty()) throw InvalidSurveillanceInputs(errors);
  const double d = RadiusOf(in);
  const double v_t = in.v_target;
  BandAdvice advice;
  const double w_cap = in.v_max - v_t;
  advice.theta_rate_cap = w_cap / d;
  // min over kappa of v_i is |v_t - |w||; over |w| <= w_cap it peaks at w = 0 or |w| = w_cap.
  advice.best_min_speed = w_cap >= 0.0 ? std::max(v_t, std::abs(v_t - w_cap)) : kNaN;
  if (!(w_cap > 0.0)) return advice;

  std::vector<double> rates;  // Theta' d values; 0 is left out (the phase would not move)
  for (double w : Linspace(-w_cap, w_cap, rate_samples)) {
    if (w != 0.0) rates.push_back(w);
  }
  const SpeedBand band{in.v_min, in.v_max};
  for (int n = 1; n <= max_band_agents; ++n) {
    BandOption best;
    best.n = n;
    best.longest_gap_rad = kTwoPi + 1.0;
    best.coverage = -1.0;
    for (bool half : {false, true}) {
      if (half && n == 1) continue;  // one slot: the spacing is moot
      const auto slots = SurveillanceSlotAngles(
          half ? SurveillanceCase::kCaseII : SurveillanceCase::kCaseI, n, 0.0);
      for (double w : rates) {
        const auto cov = CoverageOverPhases(slots, v_t, w, in.gamma, band);
        // Most coverage, then the shortest gap, then the least weaving.
        const double on_slot = FractionAtOrAboveSpeed(v_t, w, in.v_min);
        const bool same_coverage = std::abs(cov.fraction - best.coverage) <= 1e-12;
        const bool same_gap = std::abs(cov.longest_gap_rad - best.longest_gap_rad) <= 1e-12;
        const bool better = cov.fraction > best.coverage + 1e-12 ||
                            (same_coverage && cov.longest_gap_rad < best.longest_gap_rad - 1e-12) ||
                            (same_coverage && same_gap && on_slot > best.on_slot_fraction + 1e-12);
        if (!better) continue;
        best.on_slot_fraction = on_slot;
        best.half_circle = half;
        best.theta_rate = w / d;
        best.coverage = cov.fraction;
        best.longest_gap_rad = cov.longest_gap_rad;
      }
    }
    best.longest_gap_s = best.longest_gap_rad / std::abs(best.theta_rate);
    advice.options.push_back(best);
  }
  return advice;
}

FlownBandAdvice AdviseBandAsFlown(const SurveillanceInputs& in, const BandFlight& fly,
                                  const FlownBandSearch& search) {
  const auto errors = ValidateSurveillanceInputs(in);
  if (!errors.empty()) throw InvalidSurveillanceInputs(errors);
  if (search.max_agents < 1 || search.rate_samples < 1) {
    throw std::invalid_argument("AdviseBandAsFlown: max_agents and rate_samples must be >= 1");
  }
  const double d = RadiusOf(in);
  FlownBandAdvice advice;
  advice.theta_rate_cap = (in.v_max - in.v_target) / d;
  advice.coverage_goal = search.coverage_goal;
  if (!(advice.theta_rate_cap > 0.0)) return advice;

  const SpeedBand band{in.v_min, in.v_max};
  for (int n = 1; n <= search.max_agents; ++n) {
    std::optional<FlownBandOption> best;
    for (bool half : {false, true}) {
      if (half && n == 1) continue;  // one slot: the spacing is moot
      for (int k = 1; k <= search.rate_samples; ++k) {
        // The last sample is the cap itself, not cap k / samples rounded.
        const double rate = k == search.rate_samples
                                ? advice.theta_rate_cap
                                : advice.theta_rate_cap * k / search.rate_samples;
        const BandFormation formation{n, half, rate};
        const BandFlightTally flown = fly(formation);
        ++advice.flights;
        // Most coverage, then the shortest longest gap; ties keep the earlier (full
        // spacing, lower Theta').
        const bool better = !best || flown.coverage > best->flown.coverage + 1e-12 ||
                            (std::abs(flown.coverage - best->flown.coverage) <= 1e-12 &&
                             flown.longest_gap_s < best->flown.longest_gap_s - 1e-12);
        if (better) best = FlownBandOption{formation, flown, 0.0};
      }
    }
    const auto slots = SurveillanceSlotAngles(
        best->formation.half_circle ? SurveillanceCase::kCaseII : SurveillanceCase::kCaseI, n, 0.0);
    best->kinematic_coverage =
        CoverageOverPhases(slots, in.v_target, best->formation.theta_rate * d, in.gamma, band)
            .fraction;
    advice.options.push_back(*best);
    if (best->flown.coverage >= search.coverage_goal) {
      advice.n_for_goal = n;
      break;
    }
  }
  return advice;
}

}  // namespace swarm

#include "coordinator/plan/surveillance_planner.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "agent/control/geometry.h"
#include "agent/control/sensor_footprint.h"

namespace swarm {
namespace {

// Fig. 16 (math.md section 7): V 7..13, gamma = pi/2, L = 8..12, d = 10, v_t = 10.
SurveillanceInputs Fig16() {
  SurveillanceInputs in;
  in.v_min = 7.0;
  in.v_max = 13.0;
  in.gamma = kPi / 2;
  in.v_target = 10.0;
  return in;
}

// Fig. 17: the same UAVs and range, gamma = 0.4, v_t = 2.5 (seed text, section D).
SurveillanceInputs Fig17() {
  SurveillanceInputs in = Fig16();
  in.gamma = 0.4;
  in.v_target = 2.5;
  return in;
}

bool Contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

// Flies the formation for `duration` s with every UAV exactly on its slot (eq. 4.3/4.5)
// and tallies with the sensor model whether any UAV sees the target.
CoverageTracker FlyFormation(const std::vector<double>& slots, double v_target, double theta_rate,
                             double radius, const SensorParams& sensor,
                             double (*target_turn_rate)(double), double duration) {
  const double dt = 0.01;
  CoverageTracker tracker(dt);
  Eigen::Vector2d target(0, 0);
  double target_heading = 0.0;
  for (int k = 0; k * dt < duration; ++k) {
    const double t = k * dt;
    const double theta = theta_rate * t;
    bool seen = false;
    for (double alpha : slots) {
      const SlotMotion m =
          MotionOnSlot(target, target_heading, v_target, theta, alpha, radius, theta_rate);
      seen = seen || Detects(m.position, m.heading, target, sensor);
    }
    tracker.Observe(t, seen);
    target += dt * v_target * Heading(target_heading);
    target_heading += dt * target_turn_rate(t);
  }
  return tracker;
}

double Fig16TurnRate(double t) { return 2.0 * std::sin(2.0 * t / 3.0); }
double Fig17TurnRate(double t) { return 2.0 * std::sin(t / 2.0); }

// ---------------------------------------------------------------- the paper's figures

TEST(PlanSurveillance, Fig16IsCaseIWithSixUavs) {
  const auto r = PlanSurveillance(Fig16());
  ASSERT_TRUE(r.plan) << r.error;
  const SurveillancePlan& p = *r.plan;
  EXPECT_EQ(r.surveillance_case, SurveillanceCase::kCaseI);
  EXPECT_EQ(p.surveillance_case, SurveillanceCase::kCaseI);
  EXPECT_NEAR(p.n_star_quotient, 40.0 / 7.0, 1e-12);  // pi 20 / (pi/2 7)
  EXPECT_EQ(p.n_star, 6);
  EXPECT_EQ(p.n_naive, 4);
  EXPECT_NEAR(p.delta_alpha, kPi / 3, 1e-15);
  EXPECT_DOUBLE_EQ(p.radius, 10.0);
  ASSERT_EQ(p.slot_angles.size(), 6u);
  for (std::size_t i = 0; i < 6; ++i) {
    EXPECT_NEAR(WrapAngle(p.slot_angles[i] - static_cast<double>(i) * kPi / 3), 0.0, 1e-12);
  }
  // |Theta'| <= min(v_t - V_min, V_max - v_t)/d = 0.3: the paper's Theta' = -0.3 is allowed.
  EXPECT_NEAR(p.theta_rate_min, -0.3, 1e-15);
  EXPECT_NEAR(p.theta_rate_max, 0.3, 1e-15);
  EXPECT_LE(p.theta_rate_min, -0.3 + 1e-12);
  EXPECT_DOUBLE_EQ(p.design_v_target, 10.0);
  EXPECT_DOUBLE_EQ(p.design_w, 3.0);
  EXPECT_TRUE(Contains(p.explanation, "case I"));
}

TEST(PlanSurveillance, Fig17IsCaseIIWithThreeUavsOnAHalfCircle) {
  const auto r = PlanSurveillance(Fig17());
  ASSERT_TRUE(r.plan) << r.error;
  const SurveillancePlan& p = *r.plan;
  EXPECT_EQ(r.surveillance_case, SurveillanceCase::kCaseII);
  // math.md: pi / Delta_2 = 2.99889..., 1.1e-3 below 3; N* must follow the formula.
  EXPECT_NEAR(p.n_star_quotient, 2.99889, 1e-5);
  const double exact = kPi / (2.0 * std::asin(20.0 / 6.0 * std::sin(0.2)) - 0.4);
  EXPECT_EQ(p.n_star_quotient, exact);
  EXPECT_EQ(p.n_star, 3);
  EXPECT_NEAR(p.delta_alpha, kPi / 3, 1e-15);
  ASSERT_EQ(p.slot_angles.size(), 3u);
  EXPECT_NEAR(p.slot_angles[0], kPi / 4, 1e-15);  // alpha_1 = pi/4 as in Fig. 17
  EXPECT_NEAR(p.slot_angles[1], kPi / 4 + kPi / 3, 1e-12);
  EXPECT_NEAR(p.slot_angles[2], kPi / 4 + 2 * kPi / 3, 1e-12);
  // Theta' in [(v_t + V_min)/d, (V_max - v_t)/d] = [0.95, 1.05]; the paper flies 1 rad/s.
  EXPECT_NEAR(p.theta_rate_min, 0.95, 1e-15);
  EXPECT_NEAR(p.theta_rate_max, 1.05, 1e-15);
  EXPECT_NEAR(p.max_separation_angle, std::atan(6.0 / (2.0 * std::sqrt(91.0))), 1e-15);
  EXPECT_LT(0.2, p.max_separation_angle);  // gamma/2 < max|beta|: the ceil branch
}

TEST(PlanSurveillance, CeilingIsTakenOnTheExactQuotient) {
  // gamma chosen so that the case-I quotient is 6 (1 + 1e-13): a rounding step would give 6.
  SurveillanceInputs in = Fig16();
  in.gamma = kPi * 20.0 / (7.0 * 6.0) * (1.0 - 1e-13);
  auto r = PlanSurveillance(in);
  ASSERT_TRUE(r.plan);
  EXPECT_GT(r.plan->n_star_quotient, 6.0);
  EXPECT_EQ(r.plan->n_star, 7);
  in.gamma = kPi * 20.0 / (7.0 * 6.0) * (1.0 + 1e-13);
  r = PlanSurveillance(in);
  ASSERT_TRUE(r.plan);
  EXPECT_EQ(r.plan->n_star, 6);
}

TEST(PlanSurveillance, CaseIIWithAWideSensorNeedsOneUav) {
  // gamma/2 = 0.75 >= max|beta| = atan(6 / (2 sqrt 91)) = 0.305 (eq. 4.14): N* = 1.
  SurveillanceInputs in = Fig17();
  in.gamma = 1.5;
  const auto r = PlanSurveillance(in);
  ASSERT_TRUE(r.plan);
  EXPECT_EQ(r.plan->surveillance_case, SurveillanceCase::kCaseII);
  EXPECT_EQ(r.plan->n_star, 1);
  EXPECT_TRUE(std::isnan(r.plan->n_star_quotient));
  EXPECT_EQ(r.plan->slot_angles.size(), 1u);
  const auto v = VerifySurveillancePlan(in, *r.plan);
  EXPECT_EQ(v.n_at_target_speed, 1);
  EXPECT_EQ(v.n_case_wide, 1);
}

TEST(PlanSurveillance, OverlappingCasesTakeTheSmallerNStar) {
  // V_max >= 3 V_min: v_t = 3 lies in case I (>= 2) and case II (<= 4).
  SurveillanceInputs in;
  in.v_min = 2.0;
  in.v_max = 10.0;
  in.gamma = 0.6;
  in.v_target = 3.0;
  const auto r = PlanSurveillance(in);
  ASSERT_TRUE(r.plan);
  // N_I* = ceil(pi 12 / (0.6 2)) = 32; N_II* = ceil(pi / (2 asin(1.5 sin 0.3) - 0.6)) = 10.
  EXPECT_EQ(r.plan->surveillance_case, SurveillanceCase::kCaseII);
  EXPECT_EQ(r.plan->n_star, 10);
  EXPECT_TRUE(Contains(r.plan->explanation, "also lies in case I"));
  EXPECT_TRUE(Contains(r.plan->explanation, "N* = 32"));
}

// ---------------------------------------------------------------- outside the cases

TEST(PlanSurveillance, BandIsReportedWithRemediesAndAdvice) {
  SurveillanceInputs in = Fig16();
  in.v_target = 5.0;  // (13 - 7)/2 = 3 < 5 < 7
  const auto r = PlanSurveillance(in);
  EXPECT_EQ(r.surveillance_case, SurveillanceCase::kBand);
  EXPECT_FALSE(r.plan);
  EXPECT_TRUE(Contains(r.error, "band ((V_max - V_min)/2, V_min) = (3, 7)")) << r.error;
  ASSERT_EQ(r.remedies.size(), 3u);
  EXPECT_TRUE(Contains(r.remedies[0], "lower V_min to v_t = 5")) << r.remedies[0];
  EXPECT_TRUE(Contains(r.remedies[1], "raise V_max to 2 v_t + V_min = 17")) << r.remedies[1];
  EXPECT_TRUE(Contains(r.remedies[2], "lower V_min to V_max - 2 v_t = 3")) << r.remedies[2];
  // Each remedy indeed gives a plan.
  SurveillanceInputs fixed = in;
  fixed.v_min = 5.0;
  EXPECT_EQ(PlanSurveillance(fixed).surveillance_case, SurveillanceCase::kCaseI);
  fixed = in;
  fixed.v_max = 17.0;
  EXPECT_EQ(PlanSurveillance(fixed).surveillance_case, SurveillanceCase::kCaseII);
  fixed = in;
  fixed.v_min = 3.0;
  EXPECT_EQ(PlanSurveillance(fixed).surveillance_case, SurveillanceCase::kCaseII);

  // Within |Theta'| <= (V_max - v_t)/d = 0.8 the slowest slot still needs 5 < V_min.
  const BandAdvice a = AdviseBand(in);
  EXPECT_NEAR(a.theta_rate_cap, 0.8, 1e-15);
  EXPECT_DOUBLE_EQ(a.best_min_speed, 5.0);
  ASSERT_EQ(a.options.size(), 12u);
  // One UAV is blind while its slot is slower than V_min: coverage < 1 with a gap.
  EXPECT_LT(a.options[0].coverage, 1.0);
  EXPECT_GT(a.options[0].longest_gap_s, 0.0);
  // At Theta' d = 8 the cone holds every direction (gamma/2 >= asin(5/8)) and the slot is
  // too slow only for sin kappa > 0.5, an arc of 2 pi/3; two UAVs pi apart cover the rest.
  EXPECT_DOUBLE_EQ(a.options[1].coverage, 1.0);
  EXPECT_EQ(a.options[1].longest_gap_rad, 0.0);
  for (const BandOption& o : a.options) {
    EXPECT_GT(o.theta_rate, 0.0);  // the left-looking sensor needs the formation to turn left
    EXPECT_LE(o.theta_rate, a.theta_rate_cap + 1e-15);
  }
}

// The band as flown: the search over N, spacings and Theta' (the flights themselves are
// sim/runner/surveillance_flight.h's, tested in surveillance_flight_test.cpp; here a made-up
// flight whose coverage grows with N and Theta' and is lower on a half circle).
TEST(PlanSurveillance, BandAsFlownKeepsTheBestFlightPerNUpToTheGoal) {
  SurveillanceInputs in = Fig16();
  in.v_target = 5.0;
  std::vector<BandFormation> flown;
  const BandFlight fly = [&](const BandFormation& f) {
    flown.push_back(f);
    BandFlightTally t;
    t.coverage = std::min(1.0, 0.2 * f.n + 0.1 * f.theta_rate - (f.half_circle ? 0.05 : 0.0));
    t.longest_gap_s = 1.0 - t.coverage;
    return t;
  };
  FlownBandSearch search;
  search.rate_samples = 4;
  search.coverage_goal = 0.85;
  const FlownBandAdvice a = AdviseBandAsFlown(in, fly, search);
  EXPECT_NEAR(a.theta_rate_cap, 0.8, 1e-15);
  // N = 1: 4 rates on one spacing; N = 2..4: 4 rates on each of two.
  EXPECT_EQ(a.flights, 4 + 3 * 8);
  EXPECT_EQ(static_cast<int>(flown.size()), a.flights);
  ASSERT_EQ(a.options.size(), 4u);  // 0.2 n + 0.08 reaches 0.85 at n = 4
  EXPECT_EQ(a.n_for_goal, 4);
  for (int n = 1; n <= 4; ++n) {
    const FlownBandOption& o = a.options[static_cast<std::size_t>(n - 1)];
    EXPECT_EQ(o.formation.n, n);
    EXPECT_FALSE(o.formation.half_circle);
    EXPECT_EQ(o.formation.theta_rate, a.theta_rate_cap);  // the cap itself, not 0.8 * 4 / 4
    EXPECT_DOUBLE_EQ(o.flown.coverage, 0.2 * n + 0.08);
  }
  // The rates flown: cap k / 4, every one > 0 and <= the cap.
  for (const BandFormation& f : flown) {
    EXPECT_GT(f.theta_rate, 0.0);
    EXPECT_LE(f.theta_rate, a.theta_rate_cap);
  }
  EXPECT_DOUBLE_EQ(flown[0].theta_rate, 0.2);
  // The rejoin-at-once estimate of the same circle rides along: 2 UAVs cover (above).
  EXPECT_NEAR(a.options[0].kinematic_coverage, 2.0 / 3.0, 1e-9);
  EXPECT_DOUBLE_EQ(a.options[1].kinematic_coverage, 1.0);

  // A goal no N reaches: every N up to max_agents, n_for_goal 0.
  search.coverage_goal = 1.0;
  search.max_agents = 3;
  const FlownBandAdvice none = AdviseBandAsFlown(in, fly, search);
  EXPECT_EQ(none.options.size(), 3u);
  EXPECT_EQ(none.n_for_goal, 0);

  // Equal coverage and gap everywhere: the full spacing and the lowest Theta' win.
  const FlownBandAdvice flat = AdviseBandAsFlown(
      in,
      [](const BandFormation&) {
        return BandFlightTally{0.5, 1.0, 7.0, 13.0, 0};
      },
      search);
  EXPECT_FALSE(flat.options[1].formation.half_circle);
  EXPECT_DOUBLE_EQ(flat.options[1].formation.theta_rate, 0.2);

  EXPECT_THROW(AdviseBandAsFlown(in, fly, FlownBandSearch{0, 4, 0.99}), std::invalid_argument);
  in.v_target = 14.0;  // faster than V_max: nothing to fly
  const FlownBandAdvice too_fast = AdviseBandAsFlown(in, fly, search);
  EXPECT_TRUE(too_fast.options.empty());
  EXPECT_EQ(too_fast.flights, 0);
}

TEST(PlanSurveillance, TargetFasterThanVmaxIsRefused) {
  SurveillanceInputs in = Fig16();
  in.v_target = 14.0;
  const auto r = PlanSurveillance(in);
  EXPECT_EQ(r.surveillance_case, SurveillanceCase::kTooFast);
  EXPECT_FALSE(r.plan);
  EXPECT_TRUE(Contains(r.error, "exceeds V_max = 13")) << r.error;
  ASSERT_EQ(r.remedies.size(), 1u);
  EXPECT_TRUE(Contains(r.remedies[0], "raise V_max to at least v_t = 14"));
  EXPECT_TRUE(AdviseBand(in).options.empty());
}

TEST(PlanSurveillance, CaseEdgesBelongToTheCase) {
  SurveillanceInputs in = Fig16();
  in.v_target = 7.0;  // V_min: case I with Theta' = 0 only
  auto r = PlanSurveillance(in);
  ASSERT_TRUE(r.plan);
  EXPECT_EQ(r.surveillance_case, SurveillanceCase::kCaseI);
  EXPECT_EQ(r.plan->theta_rate_min, 0.0);
  EXPECT_EQ(r.plan->theta_rate_max, 0.0);
  in.v_target = 3.0;  // (V_max - V_min)/2: case II with Theta' d = 10 only
  r = PlanSurveillance(in);
  ASSERT_TRUE(r.plan);
  EXPECT_EQ(r.surveillance_case, SurveillanceCase::kCaseII);
  EXPECT_NEAR(r.plan->theta_rate_min, 1.0, 1e-15);
  EXPECT_NEAR(r.plan->theta_rate_max, 1.0, 1e-15);
  in.v_target = 13.0;
  EXPECT_EQ(PlanSurveillance(in).surveillance_case, SurveillanceCase::kCaseI);
  in.v_target = 0.0;
  EXPECT_EQ(PlanSurveillance(in).surveillance_case, SurveillanceCase::kCaseII);
}

// ---------------------------------------------------------------- validation

TEST(SurveillanceInputsValidation, DefaultsAreValid) {
  EXPECT_TRUE(ValidateSurveillanceInputs({}).empty());
}

TEST(SurveillanceInputsValidation, EachRuleNamesKeyValueAndRule) {
  auto only_error = [](const SurveillanceInputs& in) {
    const auto e = ValidateSurveillanceInputs(in);
    EXPECT_EQ(e.size(), 1u);
    return e.empty() ? std::string() : e.front();
  };
  const double nan = std::numeric_limits<double>::quiet_NaN();
  SurveillanceInputs in = Fig16();
  in.v_min = 0.0;
  EXPECT_TRUE(Contains(only_error(in), "surveillance.v_min = 0: must be finite and > 0"));
  in = Fig16();
  in.v_max = 7.0;
  EXPECT_EQ(only_error(in), "surveillance.v_max = 7: must be > v_min (7)");
  in = Fig16();
  in.v_max = nan;
  EXPECT_EQ(only_error(in), "surveillance.v_max = nan: must be finite");
  in = Fig16();
  in.gamma = 0.0;
  EXPECT_EQ(only_error(in), "surveillance.gamma = 0: must be in (0, 2 pi) rad");
  in.gamma = 7.0;
  EXPECT_EQ(only_error(in), "surveillance.gamma = 7: must be in (0, 2 pi) rad");
  in = Fig16();
  in.v_target = -1.0;
  EXPECT_EQ(only_error(in), "surveillance.v_target = -1: must be finite and >= 0");
  in = Fig16();
  in.l_min = -1.0;
  EXPECT_EQ(only_error(in), "surveillance.l_min = -1: must be finite and >= 0");
  in = Fig16();
  in.l_max = 8.0;
  EXPECT_EQ(only_error(in), "surveillance.l_max = 8: must be > l_min (8)");
  in = Fig16();
  in.radius = 13.0;
  EXPECT_TRUE(Contains(only_error(in), "surveillance.radius = 13: must lie in [l_min, l_max]"));
  in.radius = 0.0;
  EXPECT_EQ(only_error(in), "surveillance.radius = 0: must be finite and > 0");
  in = Fig16();
  in.l_min = 0.0;
  in.l_max = 0.0;
  EXPECT_FALSE(ValidateSurveillanceInputs(in).empty());
  in = Fig16();
  in.alpha_1 = nan;
  EXPECT_EQ(only_error(in), "surveillance.alpha_1 = nan: must be finite");
}

TEST(SurveillanceInputsValidation, PlannerThrowsWithEveryMessage) {
  SurveillanceInputs in = Fig16();
  in.v_min = -1.0;
  in.gamma = 0.0;
  try {
    PlanSurveillance(in);
    FAIL() << "no exception";
  } catch (const InvalidSurveillanceInputs& e) {
    EXPECT_EQ(e.errors().size(), 2u);
    EXPECT_TRUE(Contains(e.what(), "surveillance.v_min = -1"));
    EXPECT_TRUE(Contains(e.what(), "surveillance.gamma = 0"));
  }
  EXPECT_THROW(AdviseBand(in), InvalidSurveillanceInputs);
}

// ---------------------------------------------------------------- detection arcs

TEST(DetectionArcs, StillFormationSeesAGammaWideArcAboutMinusHalfPi) {
  // w = 0: th_i = th_t and beta = kappa + pi/2 (eq. 4.7), so the arc is
  // [-pi/2 - gamma/2, -pi/2 + gamma/2].
  const auto arcs = DetectionArcs(10.0, 0.0, kPi / 2);
  ASSERT_EQ(arcs.size(), 2u);  // one run of sin kappa, mirrored; the two halves touch
  double width = 0.0;
  for (const auto& a : arcs) width += a.hi - a.lo;
  EXPECT_NEAR(width, kPi / 2, 1e-12);
  EXPECT_NEAR(arcs[0].lo, -kPi / 2, 1e-12);
  EXPECT_NEAR(arcs[0].hi, -kPi / 4, 1e-12);
  EXPECT_NEAR(WrapAngle(arcs[1].lo), -3 * kPi / 4, 1e-12);
  EXPECT_NEAR(WrapAngle(arcs[1].hi), -kPi / 2, 1e-12);
  const auto cov = CoverageOverPhases(SurveillanceSlotAngles(SurveillanceCase::kCaseI, 4, 0.3),
                                      10.0, 0.0, kPi / 2);
  EXPECT_DOUBLE_EQ(cov.fraction, 1.0);  // ceil(2 pi/gamma) suffices when Theta' = 0
}

TEST(DetectionArcs, CaseIINearArcIsDelta2) {
  // math.md: the arc about kappa = pi/2 is Delta_2 = 2 asin((w/v_t) sin(gamma/2)) - gamma and
  // the one about -pi/2 is Delta_1 = 2 asin(.) + gamma. Fig. 17's worst pair: v_t = 3, w = 10.
  const double v_t = 3.0, w = 10.0, gamma = 0.4;
  const double x = std::asin(w / v_t * std::sin(gamma / 2));
  const auto arcs = DetectionArcs(v_t, w, gamma);
  ASSERT_EQ(arcs.size(), 4u);
  // Each run of sin kappa appears twice (mirror halves); sum per side.
  double near = 0.0, far = 0.0;
  for (const auto& a : arcs) {
    const double mid = 0.5 * (a.lo + a.hi);
    (std::sin(mid) > 0 ? near : far) += a.hi - a.lo;
  }
  EXPECT_NEAR(near, 2 * x - gamma, 1e-12);
  EXPECT_NEAR(far, 2 * x + gamma, 1e-12);
  // The thin margin of Fig. 17: Delta_2 exceeds pi/3 by 3.8e-4 rad, so 3 UAVs cover, 2 do not.
  EXPECT_NEAR(near - kPi / 3, 3.84e-4, 1e-5);
  const auto three = SurveillanceSlotAngles(SurveillanceCase::kCaseII, 3, 0.0);
  EXPECT_DOUBLE_EQ(CoverageOverPhases(three, v_t, w, gamma).fraction, 1.0);
  const auto two = SurveillanceSlotAngles(SurveillanceCase::kCaseII, 2, 0.0);
  EXPECT_LT(CoverageOverPhases(two, v_t, w, gamma).fraction, 1.0);
  // With Theta' < 0 (w < 0) in case II no slot ever sees the target (seed, end of ch. IV).
  EXPECT_TRUE(DetectionArcs(v_t, -w, gamma).empty());
}

TEST(DetectionArcs, AgreeWithTheSensorModelOnTheSlot) {
  // Membership in DetectionArcs must equal Detects() for a UAV flown by MotionOnSlot.
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> speed(0.5, 15.0), rate(-15.0, 15.0);
  const double radius = 10.0;
  for (double gamma : {0.4, kPi / 2, 2.5, 4.0}) {
    const SensorParams sensor{gamma, 8.0, 12.0, kPi / 2};
    for (int trial = 0; trial < 20; ++trial) {
      const double v_t = speed(rng), w = rate(rng);
      const auto arcs = DetectionArcs(v_t, w, gamma);
      const double th_t = 0.3;
      int checked = 0;
      for (int k = 0; k < 720; ++k) {
        const double kappa = -kPi + kTwoPi * k / 720.0 + 1e-4;
        bool in_arc = false, near_edge = false;
        for (const auto& a : arcs) {
          const double off = std::fmod(std::fmod(kappa - a.lo, kTwoPi) + kTwoPi, kTwoPi);
          in_arc = in_arc || off <= a.hi - a.lo;
          for (double edge : {a.lo, a.hi}) {
            near_edge = near_edge || std::abs(WrapAngle(kappa - edge)) < 1e-7;
          }
        }
        if (near_edge) continue;
        // kappa = Theta + alpha - th_t with alpha = 0.
        const SlotMotion m = MotionOnSlot({1, 2}, th_t, v_t, kappa + th_t, 0.0, radius, w / radius);
        EXPECT_EQ(Detects(m.position, m.heading, {1, 2}, sensor), in_arc)
            << "gamma " << gamma << " v_t " << v_t << " w " << w << " kappa " << kappa;
        ++checked;
      }
      EXPECT_GT(checked, 700);
    }
  }
}

TEST(MotionOnSlot, SpeedIsEquation49) {
  const double v_t = 10.0, radius = 10.0, rate = -0.3, th_t = 0.4;
  for (double kappa : {-2.0, -kPi / 2, 0.0, 1.0, kPi / 2}) {
    const double alpha = 0.5, theta = kappa + th_t - alpha;
    const SlotMotion m = MotionOnSlot({0, 0}, th_t, v_t, theta, alpha, radius, rate);
    const double w = rate * radius;
    EXPECT_NEAR(m.speed * m.speed, v_t * v_t + w * w - 2 * v_t * w * std::sin(kappa), 1e-10);
    EXPECT_NEAR((m.position - radius * Heading(theta + alpha)).norm(), 0.0, 1e-12);
  }
}

// ---------------------------------------------------------------- coverage and --verify

TEST(Coverage, Fig16NaiveFourFailsAndSixCovers) {
  const double w = -0.3 * 10.0;  // the paper's Theta' = -0.3 rad/s, d = 10
  const auto naive = CoverageOverPhases(SurveillanceSlotAngles(SurveillanceCase::kCaseI, 4, 0.0),
                                        10.0, w, kPi / 2);
  EXPECT_LT(naive.fraction, 1.0);
  EXPECT_GT(naive.longest_gap_rad, 0.1);
  const auto six = CoverageOverPhases(SurveillanceSlotAngles(SurveillanceCase::kCaseI, 6, 0.0),
                                      10.0, w, kPi / 2);
  EXPECT_DOUBLE_EQ(six.fraction, 1.0);
  EXPECT_EQ(six.longest_gap_rad, 0.0);
}

TEST(Coverage, Fig16FlownWithTheSensorModel) {
  // The scenario of Fig. 16: omega_t = 2 sin(2t/3), Theta' = -0.3, 60 s.
  const SensorParams sensor{kPi / 2, 8.0, 12.0, kPi / 2};
  const auto four = FlyFormation(SurveillanceSlotAngles(SurveillanceCase::kCaseI, 4, 0.0), 10.0,
                                 -0.3, 10.0, sensor, Fig16TurnRate, 60.0);
  EXPECT_LT(four.CoverageFraction(), 0.99);
  EXPECT_GT(four.LongestGapS(), 0.1);
  const auto plan = PlanSurveillance(Fig16());
  ASSERT_TRUE(plan.plan);
  const auto six =
      FlyFormation(plan.plan->slot_angles, 10.0, -0.3, 10.0, sensor, Fig16TurnRate, 60.0);
  EXPECT_DOUBLE_EQ(six.CoverageFraction(), 1.0);
  EXPECT_EQ(six.LongestGapS(), 0.0);
}

TEST(Coverage, Fig17FlownWithTheSensorModel) {
  // omega_t = 2 sin(t/2), Theta' = +1; and the failing sign Theta' = -1 sees nothing.
  const SensorParams sensor{0.4, 8.0, 12.0, kPi / 2};
  const auto plan = PlanSurveillance(Fig17());
  ASSERT_TRUE(plan.plan);
  const auto flown =
      FlyFormation(plan.plan->slot_angles, 2.5, 1.0, 10.0, sensor, Fig17TurnRate, 60.0);
  EXPECT_DOUBLE_EQ(flown.CoverageFraction(), 1.0);
  const auto reversed =
      FlyFormation(plan.plan->slot_angles, 2.5, -1.0, 10.0, sensor, Fig17TurnRate, 60.0);
  EXPECT_EQ(reversed.CoverageFraction(), 0.0);
}

TEST(Verify, Fig16NeedsSixAndNStarIsEnough) {
  const SurveillanceInputs in = Fig16();
  const auto r = PlanSurveillance(in);
  ASSERT_TRUE(r.plan);
  const auto v = VerifySurveillancePlan(in, *r.plan);
  // The clockwise end Theta' = -0.3 is the hard one: psi_1 = 0.5716 rad, pi/psi_1 = 5.50.
  EXPECT_EQ(v.n_at_target_speed, 6);
  EXPECT_NEAR(v.hardest_theta_rate, -0.3, 1e-12);
  EXPECT_LE(v.n_case_wide, r.plan->n_star);
  EXPECT_GE(v.n_case_wide, v.n_at_target_speed);
  EXPECT_DOUBLE_EQ(v.plan_worst_coverage, 1.0);
}

TEST(Verify, Fig17FindsNoMoreThanNStar) {
  const SurveillanceInputs in = Fig17();
  const auto r = PlanSurveillance(in);
  ASSERT_TRUE(r.plan);
  const auto v = VerifySurveillancePlan(in, *r.plan);
  EXPECT_GE(v.n_at_target_speed, 1);
  EXPECT_LE(v.n_at_target_speed, r.plan->n_star);
  // Case-wide, the paper's formula is exact for case II (the worst pair is a corner).
  EXPECT_EQ(v.n_case_wide, 3);
  EXPECT_NEAR(v.hardest_case_v_target, 3.0, 1e-12);
  EXPECT_NEAR(v.hardest_case_w, 10.0, 1e-12);
  EXPECT_DOUBLE_EQ(v.plan_worst_coverage, 1.0);
}

TEST(Verify, NStarIsConservativeAcrossInputs) {
  struct Case {
    double v_min, v_max, gamma, v_t;
  };
  for (const Case& c :
       {Case{7, 13, kPi / 2, 10}, Case{7, 13, kPi / 2, 12}, Case{5, 15, 1.0, 10},
        Case{7, 13, 0.4, 2.5}, Case{7, 13, 0.4, 0.5}, Case{4, 20, 0.8, 5}, Case{10, 12, 0.3, 11}}) {
    SurveillanceInputs in;
    in.v_min = c.v_min;
    in.v_max = c.v_max;
    in.gamma = c.gamma;
    in.v_target = c.v_t;
    const auto r = PlanSurveillance(in);
    ASSERT_TRUE(r.plan) << r.error;
    const auto v = VerifySurveillancePlan(in, *r.plan);
    SCOPED_TRACE(r.plan->explanation);
    EXPECT_GE(v.n_at_target_speed, 1);
    EXPECT_LE(v.n_at_target_speed, r.plan->n_star);
    EXPECT_GE(v.n_case_wide, 1);
    EXPECT_LE(v.n_case_wide, r.plan->n_star);
    EXPECT_DOUBLE_EQ(v.plan_worst_coverage, 1.0);
  }
}

}  // namespace
}  // namespace swarm

#pragma once
// Planning the circular surveillance formation of chapter IV (eq. 4.4-4.17), with the
// corrections of docs/math.md section 6.
//
// N UAVs hold slots r_i = r_t + d h(Theta + alpha_i) on a circle of radius d about the
// target (eq. 4.1), the frame turning at Theta'. With the formation errors at zero
// (eq. 4.3) each UAV flies
//   v_i h(th_i) = v_t h(th_t) + w hp(Theta + alpha_i),   w = Theta' d          (eq. 4.5)
// and, with kappa_i = Theta + alpha_i - th_t (the slot's phase relative to the target's
// heading),
//   v_i^2 = v_t^2 + w^2 - 2 v_t w sin kappa_i                                 (eq. 4.9)
//   v_i cos beta_i = w - v_t sin kappa_i,  v_i sin beta_i = v_t cos kappa_i   (eq. 4.7)
// where beta_i is the separation angle of the sensor (eq. 4.6, agent/control/sensor_footprint.h).
// The target is seen by UAV i when |beta_i| <= gamma/2 (d is kept inside [L_min, L_max]).
//
// Cases (eq. 4.10, 4.17 as corrected in math.md): speeds stay in [V_min, V_max] for every
// kappa exactly when
//   case I : |w| <= v_t - V_min and |w| <= V_max - v_t
//            (possible iff V_min <= v_t <= V_max; Theta' in +-min(v_t - V_min, V_max - v_t)/d)
//   case II: w - v_t >= V_min and w + v_t <= V_max, w > 0
//            (possible iff v_t <= (V_max - V_min)/2; Theta' in [(v_t + V_min)/d, (V_max - v_t)/d])
//   band   : (V_max - V_min)/2 < v_t < V_min: no constant Theta' keeps every speed in range.
//   too fast: v_t > V_max.
// When V_max >= 3 V_min the two cases overlap for V_min <= v_t <= (V_max - V_min)/2; the
// plan then takes the case with the smaller N* (case I on a tie) and says so.
//
// N* (the paper's; sized for the worst speed pair of the whole case, and for case I also
// bounding the arc by gamma / max dbeta/dkappa, hence conservative):
//   N_I*  = ceil(pi (V_max + V_min) / (gamma V_min)),  delta_alpha = 2 pi / N, full circle
//   N_II* = ceil(pi / (2 asin((V_max + V_min)/(V_max - V_min) sin(gamma/2)) - gamma)),
//           delta_alpha = pi / N on a half circle; N_II* = 1 when gamma/2 >= max|beta| =
//           atan((V_max - V_min) / (2 sqrt(V_max V_min)))                      (eq. 4.14-4.16)
// The quotient is taken in full double precision and passed to std::ceil unaltered: in
// Fig. 17 it is 2.99889 (Delta_2 exceeds pi/3 by only 3.8e-4 rad).
//
// Checking N* (--verify): cos beta depends on sin kappa only, so the phases at which a slot
// sees the target are arcs whose ends solve a quadratic in sin kappa (DetectionArcs);
// coverage of every formation phase is then a union of shifted arcs, computed exactly.
// Only Theta' (and, case-wide, v_t) is sampled.

#include <Eigen/Core>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "agent/control/geometry.h"

namespace swarm {

enum class SurveillanceCase { kCaseI, kCaseII, kBand, kTooFast };

/// "I", "II", "band", "too-fast".
const char* SurveillanceCaseName(SurveillanceCase c);

/// What the planner is told: the UAVs' speed band, the sensor and the target's speed.
struct SurveillanceInputs {
  double v_min = 7.0;            ///< V_min, m/s, > 0
  double v_max = 13.0;           ///< V_max, m/s, > V_min
  double gamma = kPi / 2;        ///< sensor opening angle, rad, in (0, 2 pi)
  double v_target = 10.0;        ///< v_t, m/s, >= 0
  double l_min = 8.0;            ///< L_min, m, >= 0
  double l_max = 12.0;           ///< L_max, m, > L_min
  std::optional<double> radius;  ///< d, m, in [L_min, L_max], > 0; default (L_min + L_max)/2
  /// First slot angle, rad; default 0 in case I and pi/4 in case II (Fig. 17).
  std::optional<double> alpha_1;
};

/// One message per violated rule, naming the key, the value and the rule
/// ("surveillance.v_max = 5: must be > v_min (7)"); empty when valid.
std::vector<std::string> ValidateSurveillanceInputs(const SurveillanceInputs& inputs,
                                                    const std::string& where = "surveillance");

/// Thrown by the planner for inputs that break ValidateSurveillanceInputs.
class InvalidSurveillanceInputs : public std::invalid_argument {
 public:
  explicit InvalidSurveillanceInputs(std::vector<std::string> errors);
  const std::vector<std::string>& errors() const { return errors_; }

 private:
  std::vector<std::string> errors_;
};

/// A feasible plan (case I or II).
struct SurveillancePlan {
  SurveillanceCase surveillance_case = SurveillanceCase::kCaseI;
  int n_star = 0;                   ///< N*
  double n_star_quotient = 0.0;     ///< the expression under the ceiling; NaN for N_II* = 1
  int n_naive = 0;                  ///< ceil(2 pi / gamma), right only for Theta' = 0
  double delta_alpha = 0.0;         ///< slot spacing, rad
  std::vector<double> slot_angles;  ///< alpha_i, wrapped to (-pi, pi]
  double radius = 0.0;              ///< d, m
  double theta_rate_min = 0.0;      ///< allowed Theta' range at v_t, rad/s
  double theta_rate_max = 0.0;
  double design_v_target = 0.0;  ///< the worst speed pair of the case that N* is sized for
  double design_w = 0.0;         ///< |Theta' d| of that pair, m/s
  /// Case II: max |beta| over the case (eq. 4.14); case I: NaN (beta sweeps all angles).
  double max_separation_angle = 0.0;
  std::string explanation;  ///< which rule chose the case and N*, with numbers
};

/// The planner's answer: a plan, or why there is none and what would make one possible.
struct SurveillancePlanResult {
  SurveillanceCase surveillance_case = SurveillanceCase::kCaseI;
  std::optional<SurveillancePlan> plan;  ///< set for case I and II
  std::string error;                     ///< why there is no plan (band, too fast)
  std::vector<std::string> remedies;     ///< parameter changes that give a plan
};

/// Chooses the case, N*, the slots and the Theta' range for the inputs (see the top of
/// this file). Throws InvalidSurveillanceInputs when the inputs break the rules.
SurveillancePlanResult PlanSurveillance(const SurveillanceInputs& inputs);

/// Slot angles of n UAVs: case I spaced 2 pi / n on the full circle, case II spaced
/// pi / n on a half circle (eq. 4.13, 4.16); the first at alpha_1. Wrapped to (-pi, pi].
std::vector<double> SurveillanceSlotAngles(SurveillanceCase c, int n, double alpha_1);

// ---------------------------------------------------------------- kinematic evaluation

/// A UAV exactly on its slot (E_i = 0, eq. 4.3): where it is, where it heads, how fast.
struct SlotMotion {
  Eigen::Vector2d position;
  double heading = 0.0;  ///< th_i; undefined (0) when speed == 0
  double speed = 0.0;    ///< v_i
};

/// eq. 4.4/4.5: the motion of the UAV on slot alpha of the circle of radius d about a
/// target at `target_position` moving at v_target along `target_heading`, the frame at
/// angle theta turning at theta_rate.
SlotMotion MotionOnSlot(const Eigen::Vector2d& target_position, double target_heading,
                        double v_target, double theta, double alpha, double radius,
                        double theta_rate);

/// A closed arc [lo, hi] of angles, hi >= lo, rad.
struct AngleArc {
  double lo = 0.0;
  double hi = 0.0;
};

/// The UAV speed band, for counting a UAV blind while its slot asks for a speed outside it.
struct SpeedBand {
  double v_min = 0.0;
  double v_max = 0.0;
};

/// The phases kappa over which a UAV on its slot sees the target: |beta(kappa)| <= gamma/2
/// with beta from eq. 4.7, for target speed v_target and tangential speed w = Theta' d.
/// Because cos beta depends on sin kappa only, the set is symmetric about kappa = +-pi/2.
/// With `band`, phases whose speed v_i (eq. 4.9) lies outside the band are left out.
std::vector<AngleArc> DetectionArcs(double v_target, double w, double gamma,
                                    const std::optional<SpeedBand>& band = std::nullopt);

/// How much of the circle of formation phases (Theta - th_t) is covered.
struct PhaseCoverage {
  double fraction = 0.0;         ///< covered measure / 2 pi
  double longest_gap_rad = 0.0;  ///< the longest uncovered arc of phases
};

/// Coverage over every phase of the formation relative to the target's heading: phase
/// phi is covered when some slot has phi + alpha_i in DetectionArcs. Exact (interval
/// arithmetic, no sampling); gaps narrower than 1e-12 rad count as rounding and close.
PhaseCoverage CoverageOverPhases(const std::vector<double>& slot_angles, double v_target, double w,
                                 double gamma, const std::optional<SpeedBand>& band = std::nullopt);

struct CoverageSearchOptions {
  int rate_samples = 81;   ///< Theta' values tried across the allowed range (ends included)
  int speed_samples = 41;  ///< v_t values tried across the case (ends included)
  int max_agents = 64;     ///< largest N tried
};

/// `plan-surveillance --verify`: the smallest N, with the case's uniform spacing, that
/// covers every phase (coverage 1) for every Theta' sampled in a range.
struct CoverageVerification {
  /// At the given v_t, over the plan's whole Theta' range; 0 if none <= max_agents.
  int n_at_target_speed = 0;
  /// The Theta' at which N - 1 UAVs leave the longest gap: the one that decides N.
  double hardest_theta_rate = 0.0;
  /// Over every (v_t, w) pair of the case, the setting N* is sized for.
  int n_case_wide = 0;
  /// The pair at which n_case_wide - 1 UAVs leave the longest gap.
  double hardest_case_v_target = 0.0;
  double hardest_case_w = 0.0;
  /// Worst coverage of the plan's own slots over the Theta' range at v_t (1 = no gap).
  double plan_worst_coverage = 0.0;
  double plan_worst_gap_rad = 0.0;
};

/// Searches as CoverageVerification describes, for the plan PlanSurveillance made of
/// `inputs` (the case, the Theta' range and the radius come from `plan`).
CoverageVerification VerifySurveillancePlan(const SurveillanceInputs& inputs,
                                            const SurveillancePlan& plan,
                                            const CoverageSearchOptions& options = {});

/// One formation for the band: N UAVs, a spacing, a constant Theta' with |Theta'| d <=
/// V_max - v_t (so no slot ever asks for more than V_max and every UAV can keep up), and
/// what it covers when each UAV counts as blind while its slot asks for less than V_min.
/// There the UAV cannot sit on the slot; it weaves about it at V_min (possible because the
/// slot moves slower than V_min) and rejoins. Turn rates are not modelled, and a weaving
/// UAV is counted blind although its sensor may sweep across the target. This is the
/// rejoin-at-once estimate: right for a target on a straight line, over-optimistic for a
/// turning one (math.md section 6.7); AdviseBandAsFlown flies the circles instead.
struct BandOption {
  int n = 0;
  bool half_circle = false;  ///< spacing pi/n (else 2 pi/n)
  double theta_rate = 0.0;   ///< rad/s
  double coverage = 0.0;     ///< fraction of phases covered
  /// Fraction of phases at which a slot's speed is >= V_min, i.e. of the time each UAV sits
  /// on its slot rather than weaving (for a target on a straight line).
  double on_slot_fraction = 0.0;
  double longest_gap_rad = 0.0;
  /// longest_gap_rad / |Theta'|: the longest blind time for a target on a straight line
  /// (its phase then advances at Theta').
  double longest_gap_s = 0.0;
};

/// What can be done in the band (or when too fast): for N = 1..max_band_agents, the best
/// constant Theta' (highest coverage, then shortest gap, then most time on the slot) over
/// 0 < |Theta'| d <= V_max - v_t (rate_samples values), trying both spacings. No options
/// when v_t >= V_max. Throws InvalidSurveillanceInputs like PlanSurveillance.
struct BandAdvice {
  std::vector<BandOption> options;
  /// (V_max - v_t)/d: the largest |Theta'| that keeps every slot's speed <= V_max. In the
  /// band only the floor V_min is broken below it. Negative when v_t > V_max.
  double theta_rate_cap = 0.0;
  double best_min_speed = 0.0;  ///< the highest min_kappa v_i reachable within that range
};

BandAdvice AdviseBand(const SurveillanceInputs& inputs, int max_band_agents = 12,
                      int rate_samples = 801);

// ---------------------------------------------------------------- the band as flown

/// A formation for the band, to be flown: N UAVs, their spacing, the constant Theta'.
struct BandFormation {
  int n = 0;
  bool half_circle = false;  ///< spacing pi/n (else 2 pi/n)
  double theta_rate = 0.0;   ///< rad/s
};

/// What a flight of a BandFormation measured, tick by tick, as a run's recorder tallies it
/// (sim/record/surveillance_tally.h): coverage = fraction of ticks at least one UAV saw the
/// target, the longest run of unseen ticks, and the speeds flown.
struct BandFlightTally {
  double coverage = 0.0;
  double longest_gap_s = 0.0;
  double min_speed = 0.0;  ///< m/s, over every UAV and tick
  double max_speed = 0.0;
  long speed_breach_ticks = 0;  ///< UAV-ticks outside [V_min, V_max]
};

/// Flies one formation and tallies it. The planner is layer 0 and knows no runner: the
/// caller passes the flight (sim/runner/surveillance_flight.h BandFlightOver: the
/// in-process Simulation of the agents' own control law, the target and the leader).
using BandFlight = std::function<BandFlightTally(const BandFormation&)>;

/// The best formation found for one N, as flown.
struct FlownBandOption {
  BandFormation formation;
  BandFlightTally flown;
  /// CoverageOverPhases of the same formation in the rejoin-at-once model (AdviseBand's),
  /// for comparison: what the kinematics alone promise.
  double kinematic_coverage = 0.0;
};

struct FlownBandSearch {
  int max_agents = 12;  ///< largest N flown
  /// Theta' values flown per N and spacing: cap k / rate_samples, k = 1..rate_samples (the
  /// cap (V_max - v_t)/d included; Theta' <= 0 is not flown, see AdviseBandAsFlown).
  int rate_samples = 8;
  /// The search stops at the first N whose best flight covers at least this.
  double coverage_goal = 0.99;
};

/// The band advice as flown (docs/math.md section 6.7).
struct FlownBandAdvice {
  /// Per N = 1, 2, ... the best flight (most coverage, then the shortest longest gap, then
  /// the full spacing, then the lower Theta'), up to the first N reaching the goal or
  /// max_agents.
  std::vector<FlownBandOption> options;
  double theta_rate_cap = 0.0;  ///< (V_max - v_t)/d, as BandAdvice
  double coverage_goal = 0.0;
  /// The smallest N whose best flight covers >= coverage_goal; 0 if none <= max_agents.
  int n_for_goal = 0;
  int flights = 0;  ///< formations flown
};

/// For the band (or any inputs with V_max > v_t): flies, for N = 1, 2, ..., every
/// spacing (one for N = 1) and the Theta' grid of `search` with `fly`, and keeps the best
/// flight per N. Only Theta' > 0 is flown: the sensor looks left, and with w = Theta' d < 0
/// a UAV on its slot sees the target only where sin kappa < -|w| / v_t (eq. 4.7: cos beta
/// > 0 needs w - v_t sin kappa > 0), less than half the phases and none for |w| >= v_t,
/// against more than half for +|w|. Empty when V_max <= v_t. Throws
/// InvalidSurveillanceInputs like PlanSurveillance, std::invalid_argument for a search
/// with max_agents or rate_samples < 1.
FlownBandAdvice AdviseBandAsFlown(const SurveillanceInputs& inputs, const BandFlight& fly,
                                  const FlownBandSearch& search = {});

}  // namespace swarm

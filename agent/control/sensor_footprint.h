#pragma once
// The UAV's ground-looking sensor of chapter IV (Fig. 12, eq. 4.6) and a coverage tally.
//
// The footprint is an annular sector fixed to the body: its axis points at q = pi/2 from
// the heading (to the left of the direction of flight, as in the paper), its half-angle is
// gamma/2 and it sees from range L_min to L_max. The separation angle of eq. 4.6,
//   beta_i = q - th_i + Theta + alpha_i,
// is the bearing of the target measured from the sensor axis: the target of the circular
// formation sits at angle Theta + alpha_i + pi seen from UAV i, and the axis points at
// th_i + q, so beta_i = (Theta + alpha_i + pi) - (th_i + q) with q = pi/2.
// A target is detected when |beta| <= gamma/2 and L_min <= range <= L_max.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "agent/control/geometry.h"

namespace swarm {

/// Sensor footprint of one UAV (eq. 4.6, Fig. 12).
struct SensorParams {
  double gamma = kPi / 2;        ///< full opening angle of the footprint, rad, in (0, 2 pi)
  double l_min = 8.0;            ///< L_min: nearest detectable range, m, >= 0
  double l_max = 12.0;           ///< L_max: farthest detectable range, m, > L_min
  double mount_angle = kPi / 2;  ///< q: sensor axis relative to the heading, rad
};

/// Checks the rules of SensorParams, one message per violation naming the key, the value
/// and the rule ("sensor.gamma = 7: must be in (0, 2 pi)"); empty when valid.
std::vector<std::string> ValidateSensorParams(const SensorParams& sensor,
                                              const std::string& where = "sensor");

/// The separation angle beta (eq. 4.6): the bearing of the target from the sensor axis of
/// an agent at `agent_position` with heading `agent_heading`, wrapped to (-pi, pi].
double SeparationAngle(const Eigen::Vector2d& agent_position, double agent_heading,
                       const Eigen::Vector2d& target_position, const SensorParams& sensor);

/// True when the target lies inside the footprint: |beta| <= gamma/2 and
/// L_min <= |target - agent| <= L_max (both edges count as inside). A target at the
/// agent's own position has no bearing and counts as seen only if L_min == 0.
bool Detects(const Eigen::Vector2d& agent_position, double agent_heading,
             const Eigen::Vector2d& target_position, const SensorParams& sensor);

/// The footprint outline for plotting, in world coordinates: the outer arc from
/// axis - gamma/2 to axis + gamma/2 at L_max, then the inner arc back at L_min (a single
/// point, the agent, when L_min == 0). `arc_points` >= 2 points per arc.
std::vector<Eigen::Vector2d> FootprintPolygon(const Eigen::Vector2d& agent_position,
                                              double agent_heading, const SensorParams& sensor,
                                              int arc_points = 16);

/// Tallies, tick by tick at a fixed step, whether at least one agent sees the target.
/// Each observed tick stands for `dt` seconds (sample and hold). Coverage is the fraction
/// of ticks seen; a gap is a maximal run of consecutive unseen ticks, its length the run's
/// tick count times dt.
class CoverageTracker {
 public:
  /// dt > 0 and finite, else std::invalid_argument.
  explicit CoverageTracker(double dt);

  /// One tick at time t (finite, later than the previous tick's, else
  /// std::invalid_argument): was the target seen by any agent?
  void Observe(double t, bool seen_by_any);

  /// Seen ticks / all ticks; 0 before the first tick.
  double CoverageFraction() const;
  /// The longest run of unseen ticks, in seconds (a run still open counts).
  double LongestGapS() const;
  /// Time of the first tick of the longest gap; NaN when there was no gap.
  double LongestGapStartS() const;
  /// Observed ticks times dt.
  double TotalTimeS() const;
  long Ticks() const { return ticks_; }

 private:
  double dt_;
  long ticks_ = 0;
  long seen_ticks_ = 0;
  long gap_ticks_ = 0;  // length of the current unseen run
  double gap_start_t_ = 0.0;
  long longest_gap_ticks_ = 0;
  double longest_gap_start_t_ = 0.0;
  double last_t_ = 0.0;
};

}  // namespace swarm

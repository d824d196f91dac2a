#pragma once
// The per-tick tally of a surveillance run (chapter IV): what the record of a run says
// about whether the target was kept in sight.

#include <vector>

#include "agent/control/sensor_footprint.h"
#include "config/scenario/surveillance.h"

namespace swarm {

/// Per-tick tally of a surveillance run: coverage (fraction of ticks at least one agent
/// sees the target), the longest gap, and breaches of the speed band. Agents of one tick
/// are reported between BeginTick and EndTick.
class SurveillanceTally {
 public:
  SurveillanceTally(const SurveillanceSetup& setup, int agent_count, double dt);
  void BeginTick(double t);
  void ObserveAgent(int id, double speed, bool detected);
  void EndTick();

  const CoverageTracker& coverage() const { return coverage_; }
  /// Ticks in which agent i (1-based index i-1) flew outside [v_min, v_max] (1e-9 slack).
  const std::vector<long>& speed_breach_ticks() const { return breach_ticks_; }
  double min_speed() const { return min_speed_; }
  double max_speed() const { return max_speed_; }
  /// Per agent: fraction of ticks it saw the target.
  std::vector<double> DetectionFractions() const;

 private:
  SurveillanceSetup setup_;
  CoverageTracker coverage_;
  std::vector<long> breach_ticks_;
  std::vector<long> detected_ticks_;
  long ticks_ = 0;
  double t_ = 0.0;
  bool any_ = false;
  bool open_ = false;
  double min_speed_;
  double max_speed_;
};

}  // namespace swarm

#pragma once
// The per-tick tally of a surveillance run (chapter IV): what the record of a run says
// about whether the target was kept in sight.

#include <optional>
#include <vector>

#include "agent/control/sensor_footprint.h"
#include "config/scenario/surveillance.h"

namespace swarm {

/// Per-tick tally of a surveillance run: coverage (fraction of ticks at least one agent
/// sees the target), the longest gap, and breaches of the speed band. Agents of one tick
/// are reported between BeginTick and EndTick.
///
/// Realtime recordings (`hold_s` set) do not share ticks: each agent's sensor reading
/// holds from its report until its next one, so a tick is seen when any agent's latest
/// reading, at most hold_s old, sees the target. A tick in which some or all agents
/// happened not to report (a process descheduled for a period) is then judged by what
/// their sensors last read, not counted as a gap; an agent silent for longer than hold_s
/// sees nothing.
class SurveillanceTally {
 public:
  SurveillanceTally(const SurveillanceSetup& setup, int agent_count, double dt,
                    std::optional<double> hold_s = std::nullopt);
  void BeginTick(double t);
  /// `t`: when the sample describes (used by the held readings only).
  void ObserveAgent(int id, double t, double speed, bool detected);
  void EndTick();

  const CoverageTracker& coverage() const { return coverage_; }
  /// Ticks in which agent i (1-based index i-1) flew outside [v_min, v_max] (1e-9 slack).
  const std::vector<long>& speed_breach_ticks() const { return breach_ticks_; }
  double min_speed() const { return min_speed_; }
  double max_speed() const { return max_speed_; }
  /// Per agent: fraction of ticks it saw the target.
  std::vector<double> DetectionFractions() const;

 private:
  struct HeldReading {  ///< before an agent's first report: sees nothing
    double t = 0.0;
    bool detected = false;
  };
  bool AnyHeldSees(double t) const;

  SurveillanceSetup setup_;
  std::optional<double> hold_s_;
  std::vector<HeldReading> held_;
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

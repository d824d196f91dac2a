#include "agent/control/sensor_footprint.h"

#include <cmath>
#include <limits>
#include <stdexcept>

#include "agent/control/number_text.h"

namespace swarm {

std::vector<std::string> ValidateSensorParams(const SensorParams& sensor,
                                              const std::string& where) {
  std::vector<std::string> errors;
  // A footprint of 2 pi or more is a full annulus: every bearing is seen and the angular
  // reasoning of eq. 4.6 (|beta| <= gamma/2 with beta in (-pi, pi]) no longer separates.
  if (!std::isfinite(sensor.gamma) || sensor.gamma <= 0.0 || sensor.gamma >= kTwoPi) {
    errors.push_back(where + ".gamma = " + NumberText(sensor.gamma) + ": must be in (0, 2 pi)");
  }
  if (!std::isfinite(sensor.l_min) || sensor.l_min < 0.0) {
    errors.push_back(where + ".l_min = " + NumberText(sensor.l_min) + ": must be finite and >= 0");
  }
  if (!std::isfinite(sensor.l_max) || sensor.l_max <= 0.0) {
    errors.push_back(where + ".l_max = " + NumberText(sensor.l_max) + ": must be finite and > 0");
  } else if (std::isfinite(sensor.l_min) && sensor.l_max <= sensor.l_min) {
    errors.push_back(where + ".l_max = " + NumberText(sensor.l_max) + ": must be > l_min (" +
                     NumberText(sensor.l_min) + ")");
  }
  if (!std::isfinite(sensor.mount_angle)) {
    errors.push_back(where + ".mount_angle = " + NumberText(sensor.mount_angle) +
                     ": must be finite");
  }
  return errors;
}

double SeparationAngle(const Eigen::Vector2d& agent_position, double agent_heading,
                       const Eigen::Vector2d& target_position, const SensorParams& sensor) {
  return WrapAngle(AngleOf(target_position - agent_position) - agent_heading - sensor.mount_angle);
}

bool Detects(const Eigen::Vector2d& agent_position, double agent_heading,
             const Eigen::Vector2d& target_position, const SensorParams& sensor) {
  const double range = (target_position - agent_position).norm();
  if (range < sensor.l_min || range > sensor.l_max) return false;
  if (range == 0.0) return true;  // only reachable with l_min == 0: inside the apex
  return std::abs(SeparationAngle(agent_position, agent_heading, target_position, sensor)) <=
         0.5 * sensor.gamma;
}

std::vector<Eigen::Vector2d> FootprintPolygon(const Eigen::Vector2d& agent_position,
                                              double agent_heading, const SensorParams& sensor,
                                              int arc_points) {
  if (arc_points < 2) throw std::invalid_argument("FootprintPolygon: arc_points must be >= 2");
  const double axis = agent_heading + sensor.mount_angle;
  const double half = 0.5 * sensor.gamma;
  std::vector<Eigen::Vector2d> outline;
  auto arc_angle = [&](int k) { return axis - half + sensor.gamma * k / (arc_points - 1); };
  for (int k = 0; k < arc_points; ++k) {
    outline.push_back(agent_position + sensor.l_max * Heading(arc_angle(k)));
  }
  if (sensor.l_min > 0.0) {
    for (int k = arc_points - 1; k >= 0; --k) {
      outline.push_back(agent_position + sensor.l_min * Heading(arc_angle(k)));
    }
  } else {
    outline.push_back(agent_position);
  }
  return outline;
}

CoverageTracker::CoverageTracker(double dt) : dt_(dt) {
  if (!std::isfinite(dt) || dt <= 0.0) {
    throw std::invalid_argument("CoverageTracker: dt = " + NumberText(dt) +
                                ": must be finite and > 0");
  }
}

void CoverageTracker::Observe(double t, bool seen_by_any) {
  if (!std::isfinite(t) || (ticks_ > 0 && t <= last_t_)) {
    throw std::invalid_argument("CoverageTracker::Observe: t = " + NumberText(t) +
                                ": must be finite and later than the previous tick (" +
                                NumberText(last_t_) + ")");
  }
  last_t_ = t;
  ++ticks_;
  if (seen_by_any) {
    ++seen_ticks_;
    gap_ticks_ = 0;
    return;
  }
  if (gap_ticks_ == 0) gap_start_t_ = t;
  ++gap_ticks_;
  if (gap_ticks_ > longest_gap_ticks_) {
    longest_gap_ticks_ = gap_ticks_;
    longest_gap_start_t_ = gap_start_t_;
  }
}

double CoverageTracker::CoverageFraction() const {
  return ticks_ == 0 ? 0.0 : static_cast<double>(seen_ticks_) / static_cast<double>(ticks_);
}

double CoverageTracker::LongestGapS() const {
  return static_cast<double>(longest_gap_ticks_) * dt_;
}

double CoverageTracker::LongestGapStartS() const {
  return longest_gap_ticks_ == 0 ? std::numeric_limits<double>::quiet_NaN() : longest_gap_start_t_;
}

double CoverageTracker::TotalTimeS() const { return static_cast<double>(ticks_) * dt_; }

}  // namespace swarm

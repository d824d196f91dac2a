#include "sim/record/run_samples.h"

#include <algorithm>
#include <limits>

namespace swarm {

SettleTracker::SettleTracker(int agent_count, double tolerance)
    : tolerance_(tolerance), overall_(static_cast<std::size_t>(agent_count), kNever) {}

void SettleTracker::BeginSegment(double t) {
  segments_.push_back(
      {t, t, std::vector<double>(overall_.size(), kNever),
       std::vector<double>(overall_.size(), std::numeric_limits<double>::quiet_NaN())});
}

void SettleTracker::Observe(int index, double t, double pos_err) {
  const auto i = static_cast<std::size_t>(index);
  const bool inside = pos_err < tolerance_;
  auto update = [&](double& candidate) {
    if (!inside) {
      candidate = kNever;
    } else if (candidate == kNever) {
      candidate = t;
    }
  };
  update(overall_[i]);
  if (segments_.empty()) return;
  Segment& segment = segments_.back();
  update(segment.settle_time[i]);
  segment.end_pos_err[i] = pos_err;
  segment.end = std::max(segment.end, t);
}

double SettleTracker::SettleTime(int index) const {
  return overall_[static_cast<std::size_t>(index)];
}

}  // namespace swarm

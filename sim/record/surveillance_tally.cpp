#include "sim/record/surveillance_tally.h"

#include <algorithm>
#include <limits>

namespace swarm {

SurveillanceTally::SurveillanceTally(const SurveillanceSetup& setup, int agent_count, double dt,
                                     std::optional<double> hold_s)
    : setup_(setup),
      hold_s_(hold_s),
      held_(static_cast<std::size_t>(agent_count)),
      coverage_(dt),
      breach_ticks_(static_cast<std::size_t>(agent_count), 0),
      detected_ticks_(static_cast<std::size_t>(agent_count), 0),
      min_speed_(std::numeric_limits<double>::infinity()),
      max_speed_(-std::numeric_limits<double>::infinity()) {}

void SurveillanceTally::BeginTick(double t) {
  t_ = t;
  any_ = false;
  open_ = true;
}

void SurveillanceTally::ObserveAgent(int id, double t, double speed, bool detected) {
  const auto i = static_cast<std::size_t>(id - 1);
  if (i >= breach_ticks_.size()) return;
  held_[i] = {t, detected};
  constexpr double kSlack = 1e-9;  // the limiter approaches the bound exponentially
  if (!(speed >= setup_.v_min - kSlack && speed <= setup_.v_max + kSlack)) ++breach_ticks_[i];
  min_speed_ = std::min(min_speed_, speed);
  max_speed_ = std::max(max_speed_, speed);
  if (detected) ++detected_ticks_[i];
  any_ = any_ || detected;
}

bool SurveillanceTally::AnyHeldSees(double t) const {
  return std::any_of(held_.begin(), held_.end(),
                     [&](const HeldReading& r) { return r.detected && t - r.t <= *hold_s_; });
}

void SurveillanceTally::EndTick() {
  if (!open_) return;
  coverage_.Observe(t_, any_ || (hold_s_ && AnyHeldSees(t_)));
  ++ticks_;
  open_ = false;
}

std::vector<double> SurveillanceTally::DetectionFractions() const {
  std::vector<double> f;
  for (long d : detected_ticks_) {
    f.push_back(ticks_ > 0 ? static_cast<double>(d) / static_cast<double>(ticks_) : 0.0);
  }
  return f;
}

}  // namespace swarm

#include "leader/structure/epoch_schedule.h"

#include <algorithm>

namespace swarm {

EpochSchedule::EpochSchedule(std::vector<std::int64_t> hold_ticks) : holds_(std::move(hold_ticks)) {
  std::sort(holds_.begin(), holds_.end());
}

std::optional<std::string> EpochSchedule::Request(std::uint32_t epoch, std::int64_t tick,
                                                  std::int64_t next_tick) {
  if (epoch != last_requested_ + 1) {
    return "epoch " + std::to_string(epoch) + " requested, expected " +
           std::to_string(last_requested_ + 1);
  }
  // "As soon as possible" comes after a switch still pending: two reshapes sent before
  // the leader's next tick (e.g. before the run has started) land on consecutive ticks.
  const std::int64_t at = tick < 0 ? std::max(next_tick, last_switch_tick_ + 1) : tick;
  if (at < next_tick) {
    return "tick " + std::to_string(at) + " has passed (next tick is " + std::to_string(next_tick) +
           ")";
  }
  if (at <= last_switch_tick_) {
    return "tick " + std::to_string(at) + " is not after the pending switch at tick " +
           std::to_string(last_switch_tick_);
  }
  switches_[at] = epoch;
  last_requested_ = epoch;
  last_switch_tick_ = at;
  return std::nullopt;
}

bool EpochSchedule::MustHold(std::int64_t k) const {
  return std::binary_search(holds_.begin(), holds_.end(), k) && switches_.count(k) == 0;
}

std::uint32_t EpochSchedule::EpochAt(std::int64_t k) {
  while (!switches_.empty() && switches_.begin()->first <= k) {
    current_ = switches_.begin()->second;
    switches_.erase(switches_.begin());
  }
  return current_;
}

}  // namespace swarm

#include "leader/structure/epoch_schedule.h"

#include <algorithm>
#include <stdexcept>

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

EpochScheduleState EpochSchedule::State() const {
  return {current_, last_requested_, last_switch_tick_, switches_, holds_};
}

std::optional<std::string> EpochSchedule::WhyInvalid(const EpochScheduleState& state) {
  if (state.in_force > state.last_requested) {
    return "the epoch in force (" + std::to_string(state.in_force) +
           ") is after the last requested (" + std::to_string(state.last_requested) + ")";
  }
  if (state.last_switch_tick < -1) return "last_switch_tick must be >= -1";
  if (state.last_requested > 0 && state.last_switch_tick < 0) {
    return "epochs were requested but no switch tick is recorded";
  }
  // Every request is the next epoch at a later tick: what is pending follows the epoch in
  // force one by one and ends with the last request.
  std::uint32_t expected = state.in_force + 1;
  for (const auto& [tick, epoch] : state.pending) {
    if (tick < 0) return "pending switch at tick " + std::to_string(tick) + ": ticks are >= 0";
    if (epoch != expected) {
      return "pending switch at tick " + std::to_string(tick) + " to epoch " +
             std::to_string(epoch) + ", expected epoch " + std::to_string(expected);
    }
    ++expected;
  }
  if (expected - 1 != state.last_requested) {
    return "the pending switches end at epoch " + std::to_string(expected - 1) +
           ", not at the last requested epoch " + std::to_string(state.last_requested);
  }
  if (!state.pending.empty() && state.pending.rbegin()->first != state.last_switch_tick) {
    return "the last pending switch is at tick " + std::to_string(state.pending.rbegin()->first) +
           ", not at last_switch_tick " + std::to_string(state.last_switch_tick);
  }
  return std::nullopt;
}

EpochSchedule EpochSchedule::FromState(const EpochScheduleState& state) {
  if (auto why = WhyInvalid(state)) throw std::invalid_argument("EpochSchedule: " + *why);
  EpochSchedule s(state.holds);
  s.switches_ = state.pending;
  s.current_ = state.in_force;
  s.last_requested_ = state.last_requested;
  s.last_switch_tick_ = state.last_switch_tick;
  return s;
}

}  // namespace swarm

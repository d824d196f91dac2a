#pragma once
// Which formation epoch is in force at each leader tick, and where a lockstep leader must
// hold. The coordinator requests "epoch E from tick k"; the leader publishes E from k on.
// A lockstep run holds at each of its scheduled reshape ticks until the epoch for that
// tick has been requested, so a reshape lands on the same tick as in swarm-sim however
// fast the swarm runs.

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace swarm {

/// Everything an EpochSchedule is, for the leader's checkpoint: the epoch in force, the
/// switches requested and not yet applied, the hold ticks.
struct EpochScheduleState {
  std::uint32_t in_force = 0;
  std::uint32_t last_requested = 0;
  std::int64_t last_switch_tick = -1;             ///< -1: none requested yet
  std::map<std::int64_t, std::uint32_t> pending;  ///< tick -> epoch, not yet applied
  std::vector<std::int64_t> holds;
};

class EpochSchedule {
 public:
  /// `hold_ticks`: ticks at which to wait for an epoch request (empty in realtime).
  explicit EpochSchedule(std::vector<std::int64_t> hold_ticks = {});

  /// Requests `epoch` from `tick` (tick < 0: the next tick to publish, or the tick after
  /// a switch still pending if that is later). Refused, with the
  /// reason, unless epoch is the last requested epoch + 1 and tick is not before
  /// `next_tick` nor before the last requested switch.
  std::optional<std::string> Request(std::uint32_t epoch, std::int64_t tick,
                                     std::int64_t next_tick);

  /// True if tick `k` is a hold tick with no switch requested at k.
  bool MustHold(std::int64_t k) const;

  /// The epoch in force at tick k (call with increasing k; applies due switches).
  std::uint32_t EpochAt(std::int64_t k);

  std::uint32_t last_requested() const { return last_requested_; }
  /// The epoch of the last tick EpochAt was asked for.
  std::uint32_t in_force() const { return current_; }

  /// The schedule as it stands, and one continued from such a state (it goes on exactly as
  /// the saved one would). `FromState` throws std::invalid_argument naming the rule a state
  /// breaks (WhyInvalid).
  EpochScheduleState State() const;
  static EpochSchedule FromState(const EpochScheduleState& state);
  /// Why `state` cannot be a schedule's, or nullopt: the epoch in force at most the last
  /// requested, pending switches at increasing ticks with consecutive epochs after the one
  /// in force, ending at the last requested epoch and tick.
  static std::optional<std::string> WhyInvalid(const EpochScheduleState& state);

 private:
  std::vector<std::int64_t> holds_;
  std::map<std::int64_t, std::uint32_t> switches_;  ///< tick -> epoch, not yet applied
  std::uint32_t current_ = 0;
  std::uint32_t last_requested_ = 0;
  std::int64_t last_switch_tick_ = -1;
};

}  // namespace swarm

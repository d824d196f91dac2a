#include "sim/record/realtime_recorder.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace swarm {

RealtimeRecorder::RealtimeRecorder(RunRecorder& out, double period_s, double window_s,
                                   int agent_count, double start_hold_s)
    : out_(out),
      period_s_(period_s),
      window_s_(window_s),
      start_hold_s_(start_hold_s),
      reported_(static_cast<std::size_t>(agent_count), false),
      unreported_(agent_count) {
  stats_.reorder_window_s = window_s;
}

void RealtimeRecorder::Observe(double t) {
  if (clock_) stats_.max_lag_s = std::max(stats_.max_lag_s, *clock_ - t);
  clock_ = clock_ ? std::max(*clock_, t) : t;
}

bool RealtimeRecorder::AddLeader(double t, std::uint32_t epoch, const LeaderSnapshot& snapshot,
                                 const Formation& formation, const std::vector<bool>& members) {
  epoch_formations_.try_emplace(epoch, formation);
  epoch_members_.try_emplace(epoch, members);
  Observe(t);
  if (written_ && t < *written_) {
    ++stats_.late_leader_samples;
    return false;
  }
  leaders_.emplace(t, Leader{epoch, snapshot});
  return true;
}

std::optional<double> RealtimeRecorder::AddAgent(double t, const AgentSample& sample) {
  Observe(t);
  const auto index = static_cast<std::size_t>(sample.id - 1);
  if (index < reported_.size() && !reported_[index]) {
    reported_[index] = true;
    --unreported_;
  }
  if (written_ && t < *written_) {
    ++stats_.late_agent_samples;
    out_.RecordLateAgent(t, sample);
    return *written_ - t;
  }
  agents_.emplace(std::make_pair(t, sample.id), sample);
  return std::nullopt;
}

void RealtimeRecorder::ResumeAfter(std::optional<std::uint32_t> epoch,
                                   std::optional<double> written_t) {
  current_epoch_ = epoch;
  written_ = written_t;
  std::fill(reported_.begin(), reported_.end(), true);
  unreported_ = 0;
}

void RealtimeRecorder::AdvanceTo(double t) { clock_ = clock_ ? std::max(*clock_, t) : t; }

void RealtimeRecorder::WriteFinal() {
  if (!clock_ || (unreported_ > 0 && *clock_ < start_hold_s_)) return;
  Write(*clock_ - window_s_, false);
}

void RealtimeRecorder::WriteAll() { Write(std::numeric_limits<double>::infinity(), true); }

void RealtimeRecorder::Write(double horizon, bool end_of_run) {
  while (true) {
    const auto a = agents_.begin();
    const auto l = leaders_.begin();
    const bool agent_final = a != agents_.end() && a->first.first < horizon;
    const bool leader_final = l != leaders_.end() && l->first < horizon;
    if (leader_final && (!agent_final || l->first <= a->first.first)) {
      if (end_of_run && a == agents_.end()) {
        leaders_.clear();  // later than every agent sample
        return;
      }
      const double t = l->first;
      if (!current_epoch_ || *current_epoch_ != l->second.epoch) {
        current_epoch_ = l->second.epoch;
        out_.BeginFormation(t, epoch_formations_.at(l->second.epoch),
                            epoch_members_.at(l->second.epoch));
        if (on_formation_) on_formation_(l->second.epoch, t);
      }
      out_.RecordLeaders(0, t, l->second.snapshot);
      written_ = t;
      if (!first_written_) first_written_ = t;
      leaders_.erase(l);
    } else if (agent_final) {
      const double t = a->first.first;
      // Realtime agents keep their own ticks: coverage is tallied per leader period.
      out_.RecordAgent(0, t, a->second, std::lround(std::floor(t / period_s_)));
      written_ = t;
      if (!first_written_) first_written_ = t;
      agents_.erase(a);
    } else {
      return;
    }
  }
}

}  // namespace swarm

#include "coordinator/process/dds_recorder.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>

namespace swarm {
namespace {
// Realtime: how long an agent's last sensor reading stands for it when it has not reported
// since (descheduled for a few periods). While its process runs, an agent steps on each
// leader sample, and on its own every 1.5 periods once samples stop, looking at most
// every 250 ms (agent_main.cpp's kIdleCheckNs): its reports are never further apart than
// 250 ms + 1.5 periods. A reading older than that, plus one period, is from a stalled or
// lost agent, and sees nothing.
double DetectionHoldS(double period_s) { return 0.25 + 2.5 * period_s; }

// Late samples are logged one by one up to here, then every kLateLogEvery-th.
constexpr long kLateLogFirst = 50;
constexpr long kLateLogEvery = 1000;
bool LogThisOne(long count) { return count <= kLateLogFirst || count % kLateLogEvery == 0; }

// An agent's first report (its initial state at t = 0) goes out once it has its slot, and
// its first step then flies from t = 0 for up to 10 s (agent_main.cpp's kMaxCatchUpNs):
// the recording waits that long at most for every agent's first report.
constexpr double kStartHoldS = 10.0;
}  // namespace

// A realtime agent's report describes the plant where its step starts and goes out when
// the step is done (agent_main.cpp, StepRealtime): it reaches the coordinator one step
// after the instant it describes. A step is one leader period while leader samples flow;
// after a wait (its process descheduled, or the leader's samples late or gone) it spans
// the wait, capped at max(5 periods, 2 x 250 ms) (agent_main.cpp's max_step_ns, 250 ms
// being its kIdleCheckNs). Loopback delivery takes well under a millisecond; 250 ms more
// covers the agent being descheduled between its step and its write, and the
// coordinator between two loops, on a loaded machine. At 20 Hz: 0.75 s.
double DdsRecorder::ReorderWindowS(double period_s) { return std::max(5.0 * period_s, 0.5) + 0.25; }

DdsRecorder::DdsRecorder(const std::string& dir, const Scenario& scenario,
                         const shell::RunTiming& timing, const RecordingResume* resume)
    : scenario_(scenario),
      lockstep_(timing.Lockstep()),
      period_(timing.dt),
      recorder_(dir, scenario_, timing.dt,
                timing.Lockstep() ? std::nullopt : std::optional<double>(DetectionHoldS(timing.dt)),
                resume) {
  if (!lockstep_) {
    realtime_.emplace(recorder_, period_, ReorderWindowS(period_),
                      static_cast<int>(scenario.AgentCount()), kStartHoldS);
    if (resume) {
      // No segment: nothing was written; the first leader sample begins one.
      std::optional<std::uint32_t> in_force;
      if (!resume->segments.empty()) in_force = resume->segments.back().epoch;
      realtime_->ResumeAfter(in_force, recorder_.resumed()->newest_t);
    }
  }
}

void DdsRecorder::OnFormation(std::function<void(std::uint32_t epoch, double t)> on_formation) {
  on_formation_ = on_formation;
  if (realtime_) realtime_->OnFormation(std::move(on_formation));
}

StreamedRecordingStats DdsRecorder::Counts() const {
  StreamedRecordingStats stats;
  if (realtime_) stats = realtime_->stats();
  stats.missing_agent_steps = missing_agent_steps_;
  return stats;
}

void DdsRecorder::AddLeader(const swarm_LeaderState& s, const Formation& formation,
                            const std::vector<bool>& members) {
  if (lockstep_) {
    if (epoch_formations_.count(s.epoch) == 0) {
      epoch_formations_[s.epoch] = formation;
      epoch_members_[s.epoch] = members;
    }
    leaders_[s.tick] = Leader{wire::SnapshotFromWire(s), s.epoch, s.t};
    WriteCompleteTicks();
    return;
  }
  if (!run_start_ns_) run_start_ns_ = s.stamp_ns - std::llround(s.t * 1e9);
  if (!realtime_->AddLeader(s.t, s.epoch, wire::SnapshotFromWire(s), formation, members)) {
    const long late = realtime_->stats().late_leader_samples;
    if (LogThisOne(late)) {
      spdlog::warn("late leader sample t={:.17g} left out of the recording ({} so far)", s.t, late);
    }
  }
}

void DdsRecorder::AddAgent(const wire::AgentObservation& o) {
  if (lockstep_) {
    auto& row = agents_[o.tick];
    if (row.empty()) row.resize(scenario_.AgentCount());
    row[static_cast<std::size_t>(o.report.id - 1)] = o;
    WriteCompleteTicks();
    return;
  }
  // Completeness: an agent process numbers its steps 0, 1, 2, ...; a gap is a sample
  // lost on the way (best effort), a number not above the last a new process of that id.
  auto& last = last_step_[o.report.id];
  if (last && o.tick > *last + 1) missing_agent_steps_ += static_cast<long>(o.tick - *last - 1);
  last = o.tick;
  if (const auto behind = realtime_->AddAgent(o.t, o.report)) {
    const long late = realtime_->stats().late_agent_samples;
    if (LogThisOne(late)) {
      spdlog::warn(
          "late agent sample: agent {} t={:.17g}, {:.3f} s before rows already written; "
          "recorded out of time order ({} so far)",
          o.report.id, o.t, *behind, late);
    }
  }
}

void DdsRecorder::Poll(std::int64_t now_ns) {
  if (realtime_) {
    // The wall clock moves the window on when no sample comes (every agent and the
    // leader silent): what is older than the window is written all the same.
    if (run_start_ns_) realtime_->AdvanceTo(static_cast<double>(now_ns - *run_start_ns_) * 1e-9);
    realtime_->WriteFinal();
  }
  if (!last_flush_ns_ || now_ns - *last_flush_ns_ >= kFlushPeriodNs) {
    recorder_.Flush();
    last_flush_ns_ = now_ns;
  }
}

RunSummary DdsRecorder::Finish(double wall_time, const StreamedRecordingStats& earlier) {
  if (!realtime_) return recorder_.Finish(wall_time);
  realtime_->WriteAll();
  StreamedRecordingStats stats = Counts();
  stats.late_agent_samples += earlier.late_agent_samples;
  stats.late_leader_samples += earlier.late_leader_samples;
  stats.missing_agent_steps += earlier.missing_agent_steps;
  stats.max_lag_s = std::max(stats.max_lag_s, earlier.max_lag_s);
  stats.gaps = earlier.gaps;
  stats.mcap_files = earlier.mcap_files;
  spdlog::info(
      "recording: reorder window {:.3f} s, largest lag {:.3f} s, {} late agent samples "
      "(recorded out of order), {} late leader samples (left out), {} agent steps missing",
      stats.reorder_window_s, stats.max_lag_s, stats.late_agent_samples, stats.late_leader_samples,
      stats.missing_agent_steps);
  return recorder_.Finish(wall_time, stats);
}

void DdsRecorder::BeginEpochIfChanged(std::uint32_t epoch, double t) {
  if (current_epoch_ && *current_epoch_ == epoch) return;
  current_epoch_ = epoch;
  recorder_.BeginFormation(t, epoch_formations_.at(epoch), epoch_members_.at(epoch));
  if (on_formation_) on_formation_(epoch, t);
}

void DdsRecorder::WriteCompleteTicks() {
  while (true) {
    const auto l = leaders_.find(next_tick_);
    const auto a = agents_.find(next_tick_);
    if (l == leaders_.end() || a == agents_.end()) return;
    for (const auto& o : a->second) {
      if (!o) return;
    }
    const auto tick = static_cast<long>(next_tick_);
    BeginEpochIfChanged(l->second.epoch, l->second.t);
    recorder_.RecordLeaders(tick, l->second.t, l->second.snapshot);
    for (const auto& o : a->second) recorder_.RecordAgent(tick, l->second.t, o->report);
    leaders_.erase(l);
    agents_.erase(a);
    ++next_tick_;
  }
}

}  // namespace swarm

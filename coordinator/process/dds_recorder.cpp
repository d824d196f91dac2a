#include "coordinator/process/dds_recorder.h"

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
}  // namespace

DdsRecorder::DdsRecorder(const std::string& dir, const Scenario& scenario,
                         const shell::RunTiming& timing)
    : scenario_(scenario),
      lockstep_(timing.Lockstep()),
      period_(timing.dt),
      recorder_(
          dir, scenario_, timing.dt,
          timing.Lockstep() ? std::nullopt : std::optional<double>(DetectionHoldS(timing.dt))) {}

void DdsRecorder::AddLeader(const swarm_LeaderState& s, const Formation& formation,
                            const std::vector<bool>& members) {
  Leader l{wire::SnapshotFromWire(s), s.epoch, s.t};
  if (epoch_formations_.count(s.epoch) == 0) {
    epoch_formations_[s.epoch] = formation;
    epoch_members_[s.epoch] = members;
  }
  if (lockstep_) {
    leaders_[s.tick] = l;
    Flush();
  } else {
    realtime_leaders_.push_back(l);
  }
}

void DdsRecorder::AddAgent(const wire::AgentObservation& o) {
  if (lockstep_) {
    auto& row = agents_[o.tick];
    if (row.empty()) row.resize(scenario_.AgentCount());
    row[static_cast<std::size_t>(o.report.id - 1)] = o;
    Flush();
  } else {
    realtime_agents_.push_back(o);
  }
}

RunSummary DdsRecorder::Finish(double wall_time) {
  if (!lockstep_) WriteRealtime();
  return recorder_.Finish(wall_time);
}

void DdsRecorder::BeginEpochIfChanged(std::uint32_t epoch, double t) {
  if (current_epoch_ && *current_epoch_ == epoch) return;
  current_epoch_ = epoch;
  recorder_.BeginFormation(t, epoch_formations_.at(epoch), epoch_members_.at(epoch));
}

void DdsRecorder::Flush() {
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
    for (const auto& o : a->second) Record(tick, l->second.t, *o);
    leaders_.erase(l);
    agents_.erase(a);
    ++next_tick_;
  }
}

void DdsRecorder::WriteRealtime() {
  std::sort(realtime_agents_.begin(), realtime_agents_.end(), [](const auto& a, const auto& b) {
    return a.t < b.t || (a.t == b.t && a.report.id < b.report.id);
  });
  std::size_t li = 0;
  for (const auto& o : realtime_agents_) {
    while (li < realtime_leaders_.size() && realtime_leaders_[li].t <= o.t) {
      const Leader& l = realtime_leaders_[li++];
      BeginEpochIfChanged(l.epoch, l.t);
      recorder_.RecordLeaders(0, l.t, l.snapshot);
    }
    // Realtime agents keep their own ticks: coverage is tallied per leader period.
    Record(0, o.t, o, std::lround(std::floor(o.t / period_)));
  }
}

void DdsRecorder::Record(long tick, double t, const wire::AgentObservation& o, long coverage_tick) {
  recorder_.RecordAgent(tick, t, o.report, coverage_tick);
}

}  // namespace swarm

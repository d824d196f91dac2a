#include "coordinator/plan/swarm_monitor.h"

#include <cstdio>
#include <stdexcept>

namespace swarm {

SwarmMonitor::SwarmMonitor(int agent_count, std::int64_t lease_ns)
    : lease_ns_(lease_ns), agents_(static_cast<std::size_t>(agent_count)) {
  for (int i = 0; i < agent_count; ++i) agents_[static_cast<std::size_t>(i)].id = i + 1;
}

AgentHealth& SwarmMonitor::Agent(int id) {
  if (id < 1 || id > static_cast<int>(agents_.size())) {
    throw std::out_of_range("SwarmMonitor: unknown agent id " + std::to_string(id));
  }
  return agents_[static_cast<std::size_t>(id - 1)];
}

void SwarmMonitor::Observe(int id, std::int64_t now_ns, std::uint64_t tick, std::uint32_t epoch,
                           double pos_err, double e_l, double e_theta, ControlMode mode) {
  AgentHealth& a = Agent(id);
  a.seen = true;
  a.last_seen_ns = now_ns;
  a.tick = tick;
  a.epoch = epoch;
  a.pos_err = pos_err;
  a.e_l = e_l;
  a.e_theta = e_theta;
  a.mode = mode;
}

void SwarmMonitor::Observe(int id, std::int64_t now_ns, std::uint64_t tick, std::uint32_t epoch,
                           double pos_err, double e_l, double e_theta, ControlMode3D mode) {
  Observe(id, now_ns, tick, epoch, pos_err, e_l, e_theta, ControlMode::kFeedbackLinearization);
  agents_[static_cast<std::size_t>(id - 1)].mode_3d = mode;
}

void SwarmMonitor::ObserveParticipants(int id, int participants) {
  Agent(id).participants = participants;
}

std::string AgentHealth::ModeName() const {
  return std::string(mode_3d ? ControlMode3DName(*mode_3d) : ControlModeName(mode));
}

bool SwarmMonitor::Alive(int id, std::int64_t now_ns) const {
  const AgentHealth& a = agents_.at(static_cast<std::size_t>(id - 1));
  return a.seen && now_ns - a.last_seen_ns <= lease_ns_;
}

int SwarmMonitor::AliveCount(std::int64_t now_ns) const {
  int n = 0;
  for (const auto& a : agents_) n += Alive(a.id, now_ns) ? 1 : 0;
  return n;
}

bool SwarmMonitor::AllReached(std::uint32_t epoch, const std::vector<bool>& among) const {
  for (const auto& a : agents_) {
    const auto i = static_cast<std::size_t>(a.id - 1);
    if (!among.empty() && (i >= among.size() || !among[i])) continue;
    if (!a.seen || a.epoch < epoch) return false;
  }
  return true;
}

bool SwarmMonitor::AllAtTick(std::uint64_t tick) const {
  for (const auto& a : agents_) {
    if (!a.seen || a.tick < tick) return false;
  }
  return true;
}

}  // namespace swarm

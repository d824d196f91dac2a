#include "coordinator/view/view_model.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace swarm::view {

LeaderView LeaderViewOf(std::uint64_t tick, std::uint32_t epoch, const LeaderSnapshot& s) {
  LeaderView l;
  l.tick = tick;
  l.t = s.vs.t;
  l.epoch = epoch;
  l.vl1 = s.leaders.vl1.p;
  l.vl2 = s.leaders.vl2.p;
  l.frame_angle = s.vs.frame_angle;
  l.path_heading = s.vs.path_heading;
  l.speed = s.vs.speed;
  const Eigen::Vector2d& v = s.leaders.vl1.v;
  const Eigen::Vector2d& a = s.leaders.vl1.a;
  const double v2 = v.squaredNorm();
  // VL1 moves along the path at v_VS: v1 x a1 = v_VS^2 psi'.
  l.turn_rate = v2 > 1e-12 ? (v.x() * a.y() - v.y() * a.x()) / v2 : 0.0;
  return l;
}

ViewModel::ViewModel(ViewSetup setup) : setup_(std::move(setup)) {
  if (setup_.agent_count < 1) throw std::invalid_argument("view: agent_count must be >= 1");
  if (!(setup_.dt > 0.0) || !std::isfinite(setup_.dt))
    throw std::invalid_argument("view: dt must be > 0");
  if (!(setup_.history_period > 0.0) || !std::isfinite(setup_.history_period))
    throw std::invalid_argument("view: history_period must be > 0");
  history_ticks_ = std::max<std::int64_t>(1, std::llround(setup_.history_period / setup_.dt));
  agents_.resize(static_cast<std::size_t>(setup_.agent_count));
  for (auto& a : agents_) a.ring.resize(setup_.lockstep ? kRingTicks : 0);
  leader_ring_.resize(kRingTicks);
}

void ViewModel::ObserveFormation(std::uint32_t epoch, const Formation& formation) {
  formations_[epoch] = formation;
}

void ViewModel::ObserveLeader(const LeaderView& leader) {
  leader_ring_[leader.tick % kRingTicks] = leader;
  if (!latest_leader_ || leader.tick >= latest_leader_->tick) latest_leader_ = leader;
}

void ViewModel::ObserveAgent(int id, const AgentView& sample, std::int64_t now_ns) {
  if (id < 1 || id > setup_.agent_count) return;
  AgentTrack& a = agents_[static_cast<std::size_t>(id - 1)];
  AgentView s = sample;
  s.heard = true;
  if (!a.ring.empty()) a.ring[s.tick % kRingTicks] = s;
  if (!a.latest.heard || s.tick >= a.latest.tick) a.latest = s;
  a.heard_ns = now_ns;
}

bool ViewModel::Alive(const AgentTrack& a, std::int64_t now_ns) const {
  if (!a.latest.heard) return false;
  if (now_ns - a.heard_ns <= setup_.lease_ns) return true;
  // A lockstep agent that answered the leader's newest tick has nothing to say until the
  // next one (a leader holding before a reshape tick): waiting, not lost.
  return setup_.lockstep && latest_leader_ && a.latest.tick >= latest_leader_->tick;
}

const AgentView& ViewModel::AgentAt(const AgentTrack& a, std::uint64_t tick) const {
  if (!a.ring.empty()) {
    const AgentView& s = a.ring[tick % kRingTicks];
    if (s.heard && s.tick == tick) return s;
  }
  return a.latest;
}

std::optional<std::uint64_t> ViewModel::CoherentTick(std::int64_t now_ns) const {
  if (!latest_leader_) return std::nullopt;
  std::uint64_t tick = latest_leader_->tick;
  if (!setup_.lockstep) return tick;
  // The newest tick every live agent has reported (a lost agent would hold the page at
  // its last tick forever; it is drawn as lost at its last state instead).
  for (const auto& a : agents_) {
    if (Alive(a, now_ns)) tick = std::min(tick, a.latest.tick);
  }
  return tick;
}

void ViewModel::Advance(std::int64_t now_ns) {
  const auto tick = CoherentTick(now_ns);
  if (!tick) return;
  const auto h = static_cast<std::uint64_t>(history_ticks_);
  std::uint64_t next = last_history_tick_ ? *last_history_tick_ + h : 0;
  next = (next + h - 1) / h * h;  // rows at multiples of h ticks
  // Rows the rings no longer hold (a long stall of the page's feed) are skipped.
  if (*tick >= kRingTicks && next < *tick - (kRingTicks - 1)) {
    next = (*tick - (kRingTicks - 1) + h - 1) / h * h;
  }
  for (std::uint64_t b = next; b <= *tick; b += h) {
    const auto& l = leader_ring_[b % kRingTicks];
    AppendHistory(b, l && l->tick == b ? l->t : static_cast<double>(b) * setup_.dt);
    last_history_tick_ = b;
  }
}

void ViewModel::AppendHistory(std::uint64_t tick, double t) {
  HistoryRow row;
  row.index = next_row_++;
  row.t = t;
  row.values.reserve(agents_.size() * 3);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (const auto& a : agents_) {
    const AgentView& s = setup_.lockstep ? AgentAt(a, tick) : a.latest;
    if (!s.heard) {
      row.values.insert(row.values.end(), {nan, nan, nan});
    } else {
      row.values.insert(row.values.end(), {static_cast<float>(s.x), static_cast<float>(s.y),
                                           static_cast<float>(s.pos_err)});
    }
  }
  history_.push_back(std::move(row));
  while (history_.size() > kMaxHistoryRows) history_.pop_front();
}

ViewFrame ViewModel::Frame(std::int64_t now_ns, double wall_s) const {
  ViewFrame f;
  f.wall_s = wall_s;
  const auto tick = CoherentTick(now_ns);
  if (tick) {
    const auto& at = leader_ring_[*tick % kRingTicks];
    f.leader = at && at->tick == *tick ? *at : *latest_leader_;
    f.tick = f.leader->tick;
    f.t = f.leader->t;
    f.epoch = f.leader->epoch;
  }
  if (const auto formation = formations_.find(f.epoch); formation != formations_.end()) {
    f.formation = formation->second.name;
    f.slots = formation->second.slots;
  }
  f.agents.reserve(agents_.size());
  for (const auto& a : agents_) {
    AgentView s = setup_.lockstep && tick ? AgentAt(a, *tick) : a.latest;
    s.alive = Alive(a, now_ns);
    f.agents.push_back(s);
  }
  return f;
}

std::vector<HistoryRow> ViewModel::HistorySince(std::uint64_t first) const {
  std::vector<HistoryRow> rows;
  for (const auto& r : history_) {
    if (r.index >= first) rows.push_back(r);
  }
  return rows;
}

}  // namespace swarm::view

#include "coordinator/plan/membership.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace swarm {
namespace {

constexpr double kTwoPi = 2.0 * 3.14159265358979323846;
// Slots equal to this (m, rad) are the same: far below any designed spacing
// (kMinSlotDistance is 1e-6) and far above the rounding of generated angles.
constexpr double kSame = 1e-9;

double WrapTwoPi(double a) {
  a = std::fmod(a, kTwoPi);
  return a < 0.0 ? a + kTwoPi : a;
}

// The slots of `f` evenly on one circle or arc about VL1: radius, altitude, the angle of
// the arc's first slot and the step. nullopt if they are not.
struct Circle {
  double d = 0.0;
  double z = 0.0;
  double phase = 0.0;
  double step = 0.0;
};

std::optional<Circle> EvenCircleOf(const Formation& f) {
  const std::size_t n = f.slots.size();
  if (n < 2) return std::nullopt;
  const Slot& first = f.slots.front();
  if (!(first.d > kSame)) return std::nullopt;
  std::vector<double> angles;
  for (const Slot& s : f.slots) {
    if (std::abs(s.d - first.d) > kSame * std::max(1.0, first.d) ||
        std::abs(s.z - first.z) > kSame) {
      return std::nullopt;
    }
    angles.push_back(WrapTwoPi(s.alpha - first.alpha));
  }
  std::sort(angles.begin(), angles.end());
  // The n gaps between neighbours round the circle; evenly spaced slots have n equal gaps
  // (the full circle) or n - 1 equal gaps and one larger (an arc, e.g. case II's half
  // circle), the arc starting after the large one.
  std::vector<double> gaps(n);
  for (std::size_t i = 0; i + 1 < n; ++i) gaps[i] = angles[i + 1] - angles[i];
  gaps[n - 1] = angles.front() + kTwoPi - angles.back();
  const std::size_t widest =
      static_cast<std::size_t>(std::max_element(gaps.begin(), gaps.end()) - gaps.begin());
  const double step = gaps[(widest + 1) % n];
  for (std::size_t i = 0; i < n; ++i) {
    if (i != widest && std::abs(gaps[i] - step) > kSame) return std::nullopt;
  }
  if (!(step > kSame)) return std::nullopt;
  Circle c;
  c.d = first.d;
  c.z = first.z;
  c.step = step;
  const bool full = std::abs(gaps[widest] - step) <= kSame;
  // The full circle keeps the first slot's angle; an arc starts after its wide gap.
  c.phase = full ? first.alpha : first.alpha + angles[(widest + 1) % n];
  return c;
}

bool SameSlots(const Formation& a, const Formation& b) {
  if (a.slots.size() != b.slots.size()) return false;
  for (std::size_t i = 0; i < a.slots.size(); ++i) {
    if ((SlotVector3D(a.slots[i]) - SlotVector3D(b.slots[i])).norm() > kSame) return false;
  }
  return true;
}

}  // namespace

const char* AgentLossPolicyName(AgentLossPolicy p) {
  return p == AgentLossPolicy::kKeep ? "keep" : "respace";
}

std::optional<AgentLossPolicy> AgentLossPolicyFromName(const std::string& name) {
  if (name == "keep") return AgentLossPolicy::kKeep;
  if (name == "respace") return AgentLossPolicy::kRespace;
  return std::nullopt;
}

const char* MemberStateName(MemberState s) {
  switch (s) {
    case MemberState::kMember:
      return "member";
    case MemberState::kLeaving:
      return "leaving";
    case MemberState::kLost:
      return "lost";
  }
  return "?";
}

const char* MembershipChangeName(MembershipChange::Kind k) {
  switch (k) {
    case MembershipChange::Kind::kLost:
      return "agent_lost";
    case MembershipChange::Kind::kRejoined:
      return "agent_joined";
    case MembershipChange::Kind::kLeaving:
      return "agent_leaving";
    case MembershipChange::Kind::kLeft:
      return "agent_left";
  }
  return "?";
}

Membership::Membership(int agent_count, std::int64_t loss_after_ns)
    : loss_after_ns_(loss_after_ns),
      states_(static_cast<std::size_t>(std::max(agent_count, 0)), MemberState::kMember) {}

MemberState Membership::State(int id) const {
  if (id < 1 || id > agent_count()) {
    throw std::out_of_range("Membership: unknown agent id " + std::to_string(id));
  }
  return states_[static_cast<std::size_t>(id - 1)];
}

std::vector<MembershipChange> Membership::Update(const SwarmMonitor& monitor, std::int64_t now_ns,
                                                 bool run_begun) {
  std::vector<MembershipChange> changes;
  for (const AgentHealth& a : monitor.agents()) {
    if (a.id < 1 || a.id > agent_count()) continue;
    MemberState& s = states_[static_cast<std::size_t>(a.id - 1)];
    const bool alive = a.seen && now_ns - a.last_seen_ns <= loss_after_ns_;
    if (!run_begun && s != MemberState::kLeaving) continue;
    // Restored: an agent not heard yet is given until the deadline; then it counts as
    // heard and silent (a member is lost, a leaving one has left).
    const bool overdue = !a.seen && heard_by_ns_ && now_ns > *heard_by_ns_;
    if (!a.seen && heard_by_ns_ && !overdue) continue;
    if (s == MemberState::kMember && (a.seen || overdue) && !alive) {
      s = MemberState::kLost;
      changes.push_back({MembershipChange::Kind::kLost, a.id});
    } else if (s == MemberState::kLost && alive) {
      s = MemberState::kMember;
      changes.push_back({MembershipChange::Kind::kRejoined, a.id});
    } else if (s == MemberState::kLeaving && !alive) {
      s = MemberState::kLost;
      changes.push_back({MembershipChange::Kind::kLeft, a.id});
    }
  }
  return changes;
}

void Membership::Restore(const std::vector<MemberState>& states, std::int64_t heard_by_ns) {
  if (states.size() != states_.size()) {
    throw std::invalid_argument("Membership::Restore: " + std::to_string(states.size()) +
                                " states for " + std::to_string(states_.size()) + " agents");
  }
  states_ = states;
  heard_by_ns_ = heard_by_ns;
}

bool Membership::Leave(int id) {
  if (!IsMember(id)) return false;
  states_[static_cast<std::size_t>(id - 1)] = MemberState::kLeaving;
  return true;
}

std::vector<bool> Membership::Mask() const {
  std::vector<bool> mask(states_.size());
  for (std::size_t i = 0; i < states_.size(); ++i) mask[i] = states_[i] == MemberState::kMember;
  return mask;
}

int Membership::MemberCount() const {
  return static_cast<int>(std::count(states_.begin(), states_.end(), MemberState::kMember));
}

const char* RespaceRuleName(RespaceRule r) {
  switch (r) {
    case RespaceRule::kAll:
      return "all";
    case RespaceRule::kCircle:
      return "circle";
    case RespaceRule::kBuiltin:
      return "builtin";
    case RespaceRule::kKept:
      return "kept";
  }
  return "?";
}

double LeastSlotDistance(const Formation& f) {
  double least = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < f.slots.size(); ++i) {
    for (std::size_t j = i + 1; j < f.slots.size(); ++j) {
      least = std::min(least, (SlotVector3D(f.slots[i]) - SlotVector3D(f.slots[j])).norm());
    }
  }
  return least;
}

RespacedFormation RespaceFormation(const Formation& design, const std::vector<bool>& members,
                                   AgentModel model, const Formation* current) {
  if (members.size() != design.slots.size()) {
    throw std::invalid_argument("RespaceFormation: " + std::to_string(members.size()) +
                                " membership flags for " + std::to_string(design.slots.size()) +
                                " slots");
  }
  const int n = static_cast<int>(design.slots.size());
  const int m = static_cast<int>(std::count(members.begin(), members.end(), true));
  RespacedFormation out{design, RespaceRule::kAll};
  if (m == n) return out;
  out.rule = RespaceRule::kKept;
  if (m == 0) return out;
  std::vector<Slot> fresh;
  if (const std::optional<Circle> c = EvenCircleOf(design)) {
    out.rule = RespaceRule::kCircle;
    const double step = c->step * n / m;
    const bool full = std::abs(c->step * n - kTwoPi) <= 1e-9;
    if (full && current && current->slots.size() == design.slots.size()) {
      // The members round the circle in the order of their current slots' angles u_j
      // (unwrapped from the first), the j-th taking phase + j step: the phase of least
      // sum (u_j - j step - phase)^2 is the mean of u_j - j step. Turning the slots as
      // little as that keeps the survivors of a surveillance circle where they are.
      std::vector<std::pair<double, int>> order;  // (angle from the first member, index)
      double base = 0.0;
      for (int i = 0; i < n; ++i) {
        if (!members[static_cast<std::size_t>(i)]) continue;
        const double a = current->slots[static_cast<std::size_t>(i)].alpha;
        if (order.empty()) base = a;
        order.emplace_back(WrapTwoPi(a - base), i);
      }
      std::sort(order.begin(), order.end());
      double phase = 0.0;
      for (int j = 0; j < m; ++j) phase += order[static_cast<std::size_t>(j)].first - j * step;
      phase = base + phase / m;
      for (int j = 0; j < m; ++j) {
        out.formation.slots[static_cast<std::size_t>(order[static_cast<std::size_t>(j)].second)] =
            Slot{c->d, phase + j * step, c->z};
      }
      return out;
    }
    for (int k = 0; k < m; ++k) fresh.push_back({c->d, c->phase + k * step, c->z});
  } else {
    const double spacing = LeastSlotDistance(design);
    std::string why;
    const std::optional<Formation> again = BuiltinFormation(design.name, n, model, &why, spacing);
    if (again && SameSlots(*again, design)) {
      if (const auto fewer = BuiltinFormation(design.name, m, model, &why, spacing)) {
        out.rule = RespaceRule::kBuiltin;
        fresh = fewer->slots;
      }
    }
  }
  if (out.rule == RespaceRule::kKept) return out;
  std::size_t k = 0;
  for (int i = 0; i < n; ++i) {
    if (members[static_cast<std::size_t>(i)])
      out.formation.slots[static_cast<std::size_t>(i)] = fresh[k++];
  }
  return out;
}

}  // namespace swarm

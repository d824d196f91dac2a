#pragma once
// Who is in the formation of a running (realtime) swarm, and the formation re-planned for
// its members. Middleware-free: the coordinator's daemon feeds it what the SwarmMonitor
// saw and publishes what it plans.
//
// An agent is a member (it has a slot in the formation), lost (it fell silent for longer
// than the monitor's lease, or it left and fell silent) or leaving (asked to leave with
// `remove`: out of the formation at once, lost once it has gone quiet). A lost agent that
// is heard again, restarted or only descheduled for a while, is a member again: the
// coordinator re-plans with it. A leaving one is not taken back while it still talks.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "agent/control/formation_errors.h"
#include "coordinator/plan/formation.h"
#include "coordinator/plan/swarm_monitor.h"

namespace swarm {

/// What the coordinator does when an agent is lost (the scenario's `on_agent_loss`).
enum class AgentLossPolicy {
  kKeep,     ///< nothing: the survivors keep their slots, the lost slot stays empty
  kRespace,  ///< re-plan the formation for the survivors (RespaceFormation)
};
const char* AgentLossPolicyName(AgentLossPolicy p);
std::optional<AgentLossPolicy> AgentLossPolicyFromName(const std::string& name);

enum class MemberState { kMember, kLeaving, kLost };
const char* MemberStateName(MemberState s);

/// One change of the membership.
struct MembershipChange {
  enum class Kind { kLost, kRejoined, kLeaving, kLeft };
  Kind kind;
  int id = 0;
};
const char* MembershipChangeName(MembershipChange::Kind k);

class Membership {
 public:
  /// Agents 1..agent_count, all members; one silent for longer than `loss_after_ns` is
  /// lost.
  Membership(int agent_count, std::int64_t loss_after_ns);

  /// Compares with what the monitor saw at now_ns: a member that has been seen and then
  /// silent for longer than loss_after_ns is lost; a lost agent heard since rejoins; a
  /// leaving agent gone quiet has left (it is then lost, and may come back as any lost
  /// agent). Agents never seen are members still coming up, never lost. Returns the
  /// changes, in id order. `run_begun` false (before the leader's first tick): only a
  /// leaving agent's departure counts, nobody is lost or rejoins yet.
  std::vector<MembershipChange> Update(const SwarmMonitor& monitor, std::int64_t now_ns,
                                       bool run_begun = true);
  /// Takes agent `id` out of the formation at once (`remove`); false if it is not a
  /// member (then nothing changes).
  bool Leave(int id);
  /// A restarted coordinator's membership: the states its predecessor left (one per
  /// agent, index id - 1; throws std::invalid_argument for another count), and the
  /// monotonic instant by which each agent must have been heard. Until then an agent not
  /// heard yet keeps its state (the new coordinator's reader is still being discovered);
  /// after it, a member never heard is lost and a leaving one has left, as if heard and
  /// then silent. A lost one stays lost until heard.
  void Restore(const std::vector<MemberState>& states, std::int64_t heard_by_ns);

  bool IsMember(int id) const { return State(id) == MemberState::kMember; }
  MemberState State(int id) const;
  /// One flag per agent (index id - 1): in the formation.
  std::vector<bool> Mask() const;
  int MemberCount() const;
  int agent_count() const { return static_cast<int>(states_.size()); }

 private:
  std::int64_t loss_after_ns_;
  std::vector<MemberState> states_;
  std::optional<std::int64_t> heard_by_ns_;  ///< Restore's deadline
};

/// How a re-planned formation was made from its design (for the events and the docs).
enum class RespaceRule {
  kAll,      ///< every agent is a member: the design itself
  kCircle,   ///< the slots on one circle (or arc) about VL1, spread evenly over the members
  kBuiltin,  ///< a built-in shape, generated again for the member count at its spacing
  kKept,     ///< any other formation: the members keep their designed slots
};
const char* RespaceRuleName(RespaceRule r);

struct RespacedFormation {
  Formation formation;  ///< one slot per agent; a non-member's entry is its design slot (unused)
  RespaceRule rule = RespaceRule::kAll;
};

/// The formation `design` (one slot per agent of the run) re-planned for the members of
/// `members` (a Membership::Mask):
///  - slots evenly on one circle about VL1 (equal d and z, angles phase + k step; a
///    polygon, a surveillance circle, also case II's half circle): the same circle, m
///    slots at step * n / m (the full circle: 2 pi / m). An arc keeps its phase (case II
///    places it for the sensor). The full circle, given the members' `current` slots,
///    keeps their order round it and turns to the phase of least total squared travel
///    from them (without `current`: the design's phase);
///  - a built-in shape (BuiltinFormation of its name reproduces it at its least slot
///    distance): that shape for m agents at the same spacing;
///  - any other: the members keep their slots.
/// Otherwise the m new slots go to the members in id order (agent assignment is the
/// caller's).
/// `model`: 3D formations are respaced the same way in frame B's xy-plane.
RespacedFormation RespaceFormation(const Formation& design, const std::vector<bool>& members,
                                   AgentModel model, const Formation* current = nullptr);

/// The least distance between two slots of `f` in frame B (infinity for one slot).
double LeastSlotDistance(const Formation& f);

}  // namespace swarm

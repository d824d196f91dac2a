#pragma once
// Which agent takes which slot of a new formation (issue #12): fixed by id (agent i takes
// slots[i-1], the paper's rule), or the assignment of least total squared travel in frame
// B, a linear assignment problem solved exactly (docs/math.md section 1.7).
//
// Travel is measured from the agents' current *slots*, not their live positions: a pure
// function of the two formations, so swarm-sim and the coordinator process (which never
// reads positions to plan) make the identical choice, and a lockstep distributed run stays
// byte-identical to swarm-sim. A settled agent is at its slot, so for a formation at rest
// the two measures agree.

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "coordinator/plan/formation.h"

namespace swarm {

/// For each `from` index i the `to` index it is assigned, minimizing the total squared
/// distance sum_i |from[i] - to[a_i]|^2 over all injective a (rectangular: from.size() <=
/// to.size(), some `to` stay unused). Shortest augmenting paths with dual potentials
/// (Hungarian / Jonker-Volgenant), O(n^2 m) time, O(n m) memory; exact up to rounding.
/// Deterministic: a pure function of its inputs (no randomness, no unordered containers,
/// the same arithmetic in every caller); of equally short search steps one ending at a free
/// `to` wins, then the first in a scan order fixed by the inputs; and when the identity
/// a_i = i is as short as the solver's answer (within 1e-12 relative) the identity is
/// returned, so an agent never changes slot for nothing. Throws std::invalid_argument if
/// from.size() > to.size() or a coordinate is not finite (finite ones of any size are
/// fine: beyond 1e100 they are scaled by a power of two).
std::vector<int> MinSquaredTravelAssignment(const std::vector<Eigen::Vector3d>& from,
                                            const std::vector<Eigen::Vector3d>& to);

/// sum_i |from[i] - to[assignment[i]]|^2 (m^2), summed in index order.
double TotalSquaredTravel(const std::vector<Eigen::Vector3d>& from,
                          const std::vector<Eigen::Vector3d>& to,
                          const std::vector<int>& assignment);

/// The slots' points in frame B: SlotVector3D (2D slots have z = 0, so this is their
/// planar point d (cos alpha, sin alpha) with a zero third coordinate).
std::vector<Eigen::Vector3d> SlotPoints(const std::vector<Slot>& slots);

/// How a reshape's slots go to the agents. The scenario key `assignment` and the CLI's
/// `reshape --assign` name them.
enum class AssignmentPolicy {
  kFixed,      ///< "fixed": agent i takes the new formation's slots[i-1] (the paper)
  kMinTravel,  ///< "min_travel": MinSquaredTravelAssignment from the current slots
};

/// "fixed" or "min_travel".
const char* AssignmentPolicyName(AssignmentPolicy policy);
/// The policy named `name`, or nullopt.
std::optional<AssignmentPolicy> ParseAssignmentPolicy(const std::string& name);
/// Every policy's name, in enum order (for messages).
std::vector<std::string> AssignmentPolicyNames();

/// The formation `next` as the agents will hold it after `current` (agent i holds
/// current.slots[i-1]): kFixed returns `next` unchanged; kMinTravel returns `next` with
/// its slots permuted so that agent i gets the slot MinSquaredTravelAssignment gives
/// current.slots[i-1] (SlotPoints of both). The name stays next's. Throws
/// std::invalid_argument if the slot counts differ.
Formation AssignFormation(const Formation& current, const Formation& next, AssignmentPolicy policy);
/// The same among the agents flagged in `members` (index i - 1) only: they take the
/// members' slots of `next` by least total squared travel from their current slots; the
/// others keep next's entries (a re-plan for a swarm that lost agents).
Formation AssignFormation(const Formation& current, const Formation& next, AssignmentPolicy policy,
                          const std::vector<bool>& members);

}  // namespace swarm

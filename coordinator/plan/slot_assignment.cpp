#include "coordinator/plan/slot_assignment.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

namespace swarm {
namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();

bool AllFinite(const std::vector<Eigen::Vector3d>& points) {
  for (const Eigen::Vector3d& p : points) {
    if (!p.allFinite()) return false;
  }
  return true;
}

}  // namespace

// Shortest augmenting paths (Jonker and Volgenant 1987, in the rectangular form of Crouse,
// "On implementing 2D rectangular assignment algorithms", IEEE TAES 52(4), 2016, as SciPy's
// linear_sum_assignment implements it): rows are added one at a time; each is connected to
// a free column by a Dijkstra search over the reduced costs c(i, j) - u_i - v_j >= 0, and
// the dual potentials (u, v) are then updated so that every matched edge has reduced cost
// 0 and every free column v_j = 0. At the end (u, v) is a feasible dual whose value is the
// matching's cost, so the matching is optimal (LP duality). A search keeps, per column,
// the shortest path length to it (`path_cost`) and the row it was reached from (`via`),
// and scans only the columns not yet reached (`remaining`): O(n m) per row at worst.
std::vector<int> MinSquaredTravelAssignment(const std::vector<Eigen::Vector3d>& from,
                                            const std::vector<Eigen::Vector3d>& to) {
  const std::size_t n = from.size(), m = to.size();
  if (n > m) {
    throw std::invalid_argument("MinSquaredTravelAssignment: " + std::to_string(n) +
                                " points to assign to only " + std::to_string(m));
  }
  if (!AllFinite(from) || !AllFinite(to)) {
    throw std::invalid_argument("MinSquaredTravelAssignment: a point is not finite");
  }
  if (n == 0) return {};

  // The cost matrix, row-major: a search step walks one row. Points beyond 1e100 m (no
  // formation, but the wire only promises finite numbers) are scaled by a power of two
  // first, exactly, so that no squared distance overflows: the costs keep their order.
  double largest = 0.0;
  for (const auto* points : {&from, &to}) {
    for (const Eigen::Vector3d& p : *points) largest = std::max(largest, p.cwiseAbs().maxCoeff());
  }
  int exponent = 0;
  if (largest > 1e100) std::frexp(largest, &exponent);
  const double scale = std::ldexp(1.0, -exponent);
  std::vector<double> cost(n * m);
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = 0; j < m; ++j) {
      cost[i * m + j] = (scale * from[i] - scale * to[j]).squaredNorm();
    }
  }

  constexpr std::size_t kNone = std::numeric_limits<std::size_t>::max();
  std::vector<double> u(n, 0.0), v(m, 0.0), path_cost(m);
  std::vector<std::size_t> col_of(n, kNone), row_of(m, kNone), via(m, kNone), remaining(m);
  std::vector<char> row_reached(n), col_reached(m);
  // A start that is optimal for its duals: u_i = min_j c(i, j) (with v = 0, every reduced
  // cost stays >= 0 and free columns keep v_j = 0, as the searches need), and each row
  // whose nearest column (the lowest index of equals) is still free takes it at once. The
  // searches below then connect only the rows left, and most rows of a reshape are left
  // none.
  for (std::size_t i = 0; i < n; ++i) {
    const double* c = &cost[i * m];
    const std::size_t nearest = static_cast<std::size_t>(std::min_element(c, c + m) - c);
    u[i] = c[nearest];
    if (row_of[nearest] == kNone) {
      row_of[nearest] = i;
      col_of[i] = nearest;
    }
  }
  for (std::size_t start = 0; start < n; ++start) {
    if (col_of[start] != kNone) continue;
    std::fill(path_cost.begin(), path_cost.end(), kInfinity);
    std::fill(row_reached.begin(), row_reached.end(), 0);
    std::fill(col_reached.begin(), col_reached.end(), 0);
    for (std::size_t k = 0; k < m; ++k) remaining[k] = m - 1 - k;
    std::size_t left = m;   // remaining[0, left) are not reached yet
    double shortest = 0.0;  // the length of the path to the column reached last
    std::size_t i = start, sink = kNone;
    while (sink == kNone) {
      row_reached[i] = 1;
      const double* c = &cost[i * m];
      std::size_t best = 0;
      double lowest = kInfinity;
      for (std::size_t k = 0; k < left; ++k) {
        const std::size_t j = remaining[k];
        const double r = shortest + c[j] - u[i] - v[j];
        if (r < path_cost[j]) {
          via[j] = i;
          path_cost[j] = r;
        }
        // Of equally short paths, one that ends at a free column (the search ends there);
        // then the first in `remaining`'s order, which depends on the inputs only.
        if (path_cost[j] < lowest || (path_cost[j] == lowest && row_of[j] == kNone)) {
          lowest = path_cost[j];
          best = k;
        }
      }
      shortest = lowest;
      const std::size_t j = remaining[best];
      col_reached[j] = 1;
      remaining[best] = remaining[--left];
      if (row_of[j] == kNone) {
        sink = j;
      } else {
        i = row_of[j];
      }
    }
    // The potentials, lazily: what the search would have added at every step.
    u[start] += shortest;
    for (std::size_t r = 0; r < n; ++r) {
      if (row_reached[r] && r != start) u[r] += shortest - path_cost[col_of[r]];
    }
    for (std::size_t j = 0; j < m; ++j) {
      if (col_reached[j]) v[j] -= shortest - path_cost[j];
    }
    // Flip the augmenting path: each row on it takes the column it reached.
    for (std::size_t j = sink;;) {
      const std::size_t r = via[j];
      row_of[j] = r;
      std::swap(col_of[r], j);
      if (r == start) break;
    }
  }

  std::vector<int> assignment(n);
  for (std::size_t r = 0; r < n; ++r) assignment[r] = static_cast<int>(col_of[r]);
  // Keep everyone where they are when that is as short: among optimal assignments the
  // identity moves no agent to another slot for nothing (e.g. a reshape to a formation
  // that is symmetric under a permutation of its slots).
  std::vector<int> identity(n);
  for (std::size_t i = 0; i < n; ++i) identity[i] = static_cast<int>(i);
  double best = 0.0, kept = 0.0;  // in the scaled costs
  for (std::size_t r = 0; r < n; ++r) {
    best += cost[r * m + col_of[r]];
    kept += cost[r * m + r];
  }
  if (kept <= best + 1e-12 * best) return identity;
  return assignment;
}

double TotalSquaredTravel(const std::vector<Eigen::Vector3d>& from,
                          const std::vector<Eigen::Vector3d>& to,
                          const std::vector<int>& assignment) {
  double total = 0.0;
  for (std::size_t i = 0; i < assignment.size(); ++i) {
    total += (from[i] - to[static_cast<std::size_t>(assignment[i])]).squaredNorm();
  }
  return total;
}

std::vector<Eigen::Vector3d> SlotPoints(const std::vector<Slot>& slots) {
  std::vector<Eigen::Vector3d> points;
  points.reserve(slots.size());
  for (const Slot& s : slots) points.push_back(SlotVector3D(s));
  return points;
}

const char* AssignmentPolicyName(AssignmentPolicy policy) {
  return policy == AssignmentPolicy::kMinTravel ? "min_travel" : "fixed";
}

std::optional<AssignmentPolicy> ParseAssignmentPolicy(const std::string& name) {
  if (name == "fixed") return AssignmentPolicy::kFixed;
  if (name == "min_travel") return AssignmentPolicy::kMinTravel;
  return std::nullopt;
}

std::vector<std::string> AssignmentPolicyNames() { return {"fixed", "min_travel"}; }

Formation AssignFormation(const Formation& current, const Formation& next,
                          AssignmentPolicy policy) {
  if (current.slots.size() != next.slots.size()) {
    throw std::invalid_argument("AssignFormation: " + std::to_string(current.slots.size()) +
                                " agents for " + std::to_string(next.slots.size()) + " slots");
  }
  return AssignFormation(current, next, policy, std::vector<bool>(next.slots.size(), true));
}

Formation AssignFormation(const Formation& current, const Formation& next, AssignmentPolicy policy,
                          const std::vector<bool>& members) {
  if (current.slots.size() != next.slots.size() || members.size() != next.slots.size()) {
    throw std::invalid_argument("AssignFormation: " + std::to_string(current.slots.size()) +
                                " agents and " + std::to_string(members.size()) +
                                " membership flags for " + std::to_string(next.slots.size()) +
                                " slots");
  }
  if (policy == AssignmentPolicy::kFixed) return next;
  std::vector<std::size_t> index;
  std::vector<Slot> from, to;
  for (std::size_t i = 0; i < members.size(); ++i) {
    if (!members[i]) continue;
    index.push_back(i);
    from.push_back(current.slots[i]);
    to.push_back(next.slots[i]);
  }
  const std::vector<int> a = MinSquaredTravelAssignment(SlotPoints(from), SlotPoints(to));
  Formation assigned = next;
  for (std::size_t k = 0; k < index.size(); ++k) {
    assigned.slots[index[k]] = to[static_cast<std::size_t>(a[k])];
  }
  return assigned;
}

}  // namespace swarm

#include "coordinator/plan/slot_assignment.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "agent/control/geometry.h"

namespace swarm {
namespace {

using Points = std::vector<Eigen::Vector3d>;

// `count` points uniform in [-scale, scale]^3 (z = 0 when `planar`), or on the integer
// lattice of that box when `lattice` (many equal distances: ties between assignments).
Points RandomPoints(std::mt19937_64& rng, std::size_t count, double scale, bool planar,
                    bool lattice) {
  std::uniform_real_distribution<double> uniform(-scale, scale);
  Points points;
  for (std::size_t k = 0; k < count; ++k) {
    Eigen::Vector3d p(uniform(rng), uniform(rng), planar ? 0.0 : uniform(rng));
    if (lattice) p = p.array().round().matrix();
    points.push_back(p);
  }
  return points;
}

// Every injective map of from.size() rows into to.size() columns (the first n entries of
// each permutation of the columns): the least total and how many maps attain it within
// `tie` (relative).
struct BruteForce {
  double best = std::numeric_limits<double>::infinity();
  std::vector<int> argmin;
  int optimal_maps = 0;  // distinct maps within `tie` of best
};

BruteForce SolveByBruteForce(const Points& from, const Points& to, double tie) {
  const std::size_t n = from.size();
  std::vector<int> columns(to.size());
  std::iota(columns.begin(), columns.end(), 0);
  std::vector<std::vector<int>> optimal;
  BruteForce b;
  do {
    const std::vector<int> map(columns.begin(), columns.begin() + static_cast<long>(n));
    const double total = TotalSquaredTravel(from, to, map);
    if (total < b.best - tie * std::max(1.0, b.best)) {
      b.best = total;
      b.argmin = map;
      optimal = {map};
    } else if (total <= b.best + tie * std::max(1.0, b.best) &&
               std::find(optimal.begin(), optimal.end(), map) == optimal.end()) {
      optimal.push_back(map);
      if (total < b.best) {
        b.best = total;
        b.argmin = map;
      }
    }
  } while (std::next_permutation(columns.begin(), columns.end()));
  b.optimal_maps = static_cast<int>(optimal.size());
  return b;
}

bool IsInjective(const std::vector<int>& a, std::size_t columns) {
  std::vector<bool> used(columns, false);
  for (int j : a) {
    if (j < 0 || static_cast<std::size_t>(j) >= columns || used[static_cast<std::size_t>(j)]) {
      return false;
    }
    used[static_cast<std::size_t>(j)] = true;
  }
  return true;
}

// Checks the solver against brute force on `instances` random problems of n rows and m
// columns; returns how many had a unique optimum (where the maps must agree exactly).
int CheckAgainstBruteForce(std::size_t n, std::size_t m, int instances, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  int unique = 0;
  for (int k = 0; k < instances; ++k) {
    SCOPED_TRACE("n = " + std::to_string(n) + ", m = " + std::to_string(m) + ", instance " +
                 std::to_string(k));
    const bool planar = k % 2 == 0;
    const bool lattice = k % 3 == 0;
    const Points from = RandomPoints(rng, n, 20.0, planar, lattice);
    const Points to = RandomPoints(rng, m, lattice ? 3.0 : 20.0, planar, lattice);
    const std::vector<int> a = MinSquaredTravelAssignment(from, to);
    EXPECT_EQ(a.size(), n);
    EXPECT_TRUE(IsInjective(a, m));
    const BruteForce b = SolveByBruteForce(from, to, 1e-12);
    EXPECT_NEAR(TotalSquaredTravel(from, to, a), b.best, 1e-9 * std::max(1.0, b.best));
    if (b.optimal_maps == 1) {
      ++unique;
      EXPECT_EQ(a, b.argmin);
    }
  }
  return unique;
}

// ---------------------------------------------------------------- the solver

TEST(MinSquaredTravelAssignment, MatchesBruteForceForSquareProblemsUpToEight) {
  for (std::size_t n = 1; n <= 8; ++n) {
    const int instances = n <= 6 ? 200 : 60;
    const int unique = CheckAgainstBruteForce(n, n, instances, 1000 + n);
    // The lattice instances have ties; the others almost surely not.
    if (n >= 2) {
      EXPECT_GT(unique, instances / 2) << "n = " << n;
    }
  }
}

TEST(MinSquaredTravelAssignment, MatchesBruteForceForRectangularProblems) {
  for (std::size_t m = 2; m <= 8; ++m) {
    for (std::size_t n = 1; n < m; ++n) {
      CheckAgainstBruteForce(n, m, m <= 6 ? 40 : 10, 7000 + 10 * m + n);
    }
  }
}

TEST(MinSquaredTravelAssignment, EdgeCases) {
  EXPECT_TRUE(MinSquaredTravelAssignment({}, {}).empty());
  EXPECT_TRUE(MinSquaredTravelAssignment({}, {Eigen::Vector3d(1, 2, 3)}).empty());
  EXPECT_EQ(MinSquaredTravelAssignment({Eigen::Vector3d::Zero()},
                                       {Eigen::Vector3d(5, 0, 0), Eigen::Vector3d(1, 0, 0)}),
            std::vector<int>{1});
  // More rows than columns, or a point that is not one.
  EXPECT_THROW(MinSquaredTravelAssignment({Eigen::Vector3d::Zero(), Eigen::Vector3d::Ones()},
                                          {Eigen::Vector3d::Zero()}),
               std::invalid_argument);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(MinSquaredTravelAssignment({Eigen::Vector3d(nan, 0, 0)}, {Eigen::Vector3d::Zero()}),
               std::invalid_argument);
  EXPECT_THROW(
      MinSquaredTravelAssignment({Eigen::Vector3d::Zero()},
                                 {Eigen::Vector3d(std::numeric_limits<double>::infinity(), 0, 0)}),
      std::invalid_argument);
}

// Coordinates whose squares would overflow (finite, as the wire promises, but no
// formation) are assigned as the same points scaled down.
TEST(MinSquaredTravelAssignment, HugeCoordinatesDoNotOverflow) {
  std::mt19937_64 rng(3);
  const Points from = RandomPoints(rng, 7, 1.0, false, false);
  const Points to = RandomPoints(rng, 9, 1.0, false, false);
  Points huge_from, huge_to;
  for (const auto& p : from) huge_from.push_back(1e300 * p);
  for (const auto& p : to) huge_to.push_back(1e300 * p);
  const std::vector<int> a = MinSquaredTravelAssignment(huge_from, huge_to);
  EXPECT_TRUE(IsInjective(a, to.size()));
  EXPECT_EQ(a, MinSquaredTravelAssignment(from, to));
}

// Points on a regular polygon and the same polygon turned by half a step: turning every
// agent one way or the other is equally short (a tie of 2 maps).
Points Polygon(int n, double radius, double phase) {
  Points p;
  for (int k = 0; k < n; ++k) {
    const double a = phase + kTwoPi * k / n;
    p.emplace_back(radius * std::cos(a), radius * std::sin(a), 0.0);
  }
  return p;
}

TEST(MinSquaredTravelAssignment, TiesAreBrokenDeterministically) {
  const Points from = Polygon(6, 10.0, 0.0);
  const Points to = Polygon(6, 10.0, kPi / 6);
  const BruteForce b = SolveByBruteForce(from, to, 1e-12);
  ASSERT_EQ(b.optimal_maps, 2);  // everyone a half step counterclockwise, or clockwise
  const std::vector<int> a = MinSquaredTravelAssignment(from, to);
  EXPECT_NEAR(TotalSquaredTravel(from, to, a), b.best, 1e-9);
  // The same inputs give the same answer, however often and from whatever copy.
  for (int k = 0; k < 20; ++k) {
    const Points from_copy = from, to_copy = to;
    EXPECT_EQ(MinSquaredTravelAssignment(from_copy, to_copy), a);
  }
  // Here the identity is one of the two optima (slot k of `to` is a half step
  // counterclockwise of slot k of `from`): it is the one kept, nobody changes index.
  std::vector<int> identity(6);
  std::iota(identity.begin(), identity.end(), 0);
  EXPECT_EQ(a, identity);
  // With `to` listed from another start the identity is no optimum, and the solver
  // picks one of the two turns, always the same one.
  Points shifted(to.begin() + 2, to.end());
  shifted.insert(shifted.end(), to.begin(), to.begin() + 2);
  const std::vector<int> s = MinSquaredTravelAssignment(from, shifted);
  EXPECT_NEAR(TotalSquaredTravel(from, shifted, s), b.best, 1e-9);
  EXPECT_EQ(MinSquaredTravelAssignment(from, shifted), s);
}

TEST(MinSquaredTravelAssignment, IdenticalPointSetsMapToThemselves) {
  std::mt19937_64 rng(42);
  const Points p = RandomPoints(rng, 50, 30.0, false, false);
  std::vector<int> identity(p.size());
  std::iota(identity.begin(), identity.end(), 0);
  EXPECT_EQ(MinSquaredTravelAssignment(p, p), identity);
  // And a shuffled copy is unshuffled.
  std::vector<int> order = identity;
  std::shuffle(order.begin(), order.end(), rng);
  Points shuffled;
  for (int j : order) shuffled.push_back(p[static_cast<std::size_t>(j)]);
  const std::vector<int> a = MinSquaredTravelAssignment(p, shuffled);
  for (std::size_t i = 0; i < p.size(); ++i) {
    EXPECT_EQ(order[static_cast<std::size_t>(a[i])], static_cast<int>(i));
  }
}

// Beyond brute force: an optimal assignment admits no improving exchange of two agents'
// targets (a necessary condition), checked on a 120-agent problem.
TEST(MinSquaredTravelAssignment, LargeProblemHasNoImprovingSwap) {
  std::mt19937_64 rng(7);
  const Points from = RandomPoints(rng, 120, 50.0, true, false);
  const Points to = RandomPoints(rng, 130, 50.0, true, false);
  const std::vector<int> a = MinSquaredTravelAssignment(from, to);
  ASSERT_TRUE(IsInjective(a, to.size()));
  const auto c = [&](std::size_t i, int j) {
    return (from[i] - to[static_cast<std::size_t>(j)]).squaredNorm();
  };
  std::vector<bool> used(to.size(), false);
  for (int j : a) used[static_cast<std::size_t>(j)] = true;
  for (std::size_t i = 0; i < from.size(); ++i) {
    for (std::size_t k = i + 1; k < from.size(); ++k) {
      EXPECT_LE(c(i, a[i]) + c(k, a[k]), c(i, a[k]) + c(k, a[i]) + 1e-9) << i << ", " << k;
    }
    // Nor moving one agent to a free column.
    for (std::size_t j = 0; j < to.size(); ++j) {
      if (!used[j]) {
        EXPECT_LE(c(i, a[i]), c(i, static_cast<int>(j)) + 1e-9);
      }
    }
  }
}

// ---------------------------------------------------------------- policies and formations

TEST(AssignmentPolicy, NamesRoundTrip) {
  for (const std::string& name : AssignmentPolicyNames()) {
    const auto p = ParseAssignmentPolicy(name);
    ASSERT_TRUE(p) << name;
    EXPECT_EQ(AssignmentPolicyName(*p), name);
  }
  EXPECT_EQ(ParseAssignmentPolicy("fixed"), AssignmentPolicy::kFixed);
  EXPECT_EQ(ParseAssignmentPolicy("min_travel"), AssignmentPolicy::kMinTravel);
  EXPECT_FALSE(ParseAssignmentPolicy("Fixed"));
  EXPECT_FALSE(ParseAssignmentPolicy(""));
}

void ExpectSameSlots(const Formation& a, const Formation& b) {
  EXPECT_EQ(a.name, b.name);
  ASSERT_EQ(a.slots.size(), b.slots.size());
  for (std::size_t i = 0; i < a.slots.size(); ++i) {
    EXPECT_EQ(a.slots[i].d, b.slots[i].d) << i;
    EXPECT_EQ(a.slots[i].alpha, b.slots[i].alpha) << i;
    EXPECT_EQ(a.slots[i].z, b.slots[i].z) << i;
  }
}

TEST(AssignFormation, FixedIsTheNewFormationUnchanged) {
  ExpectSameSlots(AssignFormation(HexagonFormation(), LineFormation(), AssignmentPolicy::kFixed),
                  LineFormation());
  ExpectSameSlots(
      AssignFormation(OctahedronFormation(), TwoRingFormation(6), AssignmentPolicy::kFixed),
      TwoRingFormation(6));
}

TEST(AssignFormation, MinTravelToTheSameFormationKeepsEverySlot) {
  for (const Formation& f : {HexagonFormation(), LineFormation(), TriangleFormation(),
                             GridFormation(9), HexagonFormation(30)}) {
    ExpectSameSlots(AssignFormation(f, f, AssignmentPolicy::kMinTravel), f);
  }
}

// Table III/IV (docs/math.md section 7.3): from the hexagon to the line, the fixed rule
// sends agents 3 and 6 across the formation (24 m); the least-travel one keeps each agent
// on its side of the line's axis.
TEST(AssignFormation, HexagonToLineIsShorterWithMinTravel) {
  const Formation hexagon = HexagonFormation(), line = LineFormation();
  const Formation assigned = AssignFormation(hexagon, line, AssignmentPolicy::kMinTravel);
  EXPECT_EQ(assigned.name, "line");
  const Points from = SlotPoints(hexagon.slots);
  std::vector<int> fixed(6);
  std::iota(fixed.begin(), fixed.end(), 0);
  const double fixed_travel = TotalSquaredTravel(from, SlotPoints(line.slots), fixed);
  const double assigned_travel = TotalSquaredTravel(from, SlotPoints(assigned.slots), fixed);
  EXPECT_LT(assigned_travel, 0.5 * fixed_travel);
  // The line's slots, each exactly once.
  const std::vector<int> a = MinSquaredTravelAssignment(from, SlotPoints(line.slots));
  ASSERT_TRUE(IsInjective(a, 6));
  for (std::size_t i = 0; i < 6; ++i) {
    EXPECT_EQ(assigned.slots[i].d, line.slots[static_cast<std::size_t>(a[i])].d);
    EXPECT_EQ(assigned.slots[i].alpha, line.slots[static_cast<std::size_t>(a[i])].alpha);
  }
  // Agents 1 and 6 (x > 0) go ahead of VL1, agents 3 and 4 (x < 0) behind.
  for (int agent : {1, 6})
    EXPECT_EQ(assigned.slots[static_cast<std::size_t>(agent - 1)].alpha, 0.0);
  for (int agent : {3, 4})
    EXPECT_EQ(assigned.slots[static_cast<std::size_t>(agent - 1)].alpha, kPi);
}

TEST(AssignFormation, MinTravelUsesTheAltitudeIn3D) {
  // Octahedron -> two rings of radius 10 at z = -5 and +5: the +z vertex (agent 5) must
  // take a slot of the upper ring and the -z vertex (agent 6) one of the lower.
  const Formation assigned =
      AssignFormation(OctahedronFormation(), TwoRingFormation(6), AssignmentPolicy::kMinTravel);
  EXPECT_GT(assigned.slots[4].z, 0.0);
  EXPECT_LT(assigned.slots[5].z, 0.0);
}

TEST(AssignFormation, RefusesDifferentCounts) {
  EXPECT_THROW(
      AssignFormation(HexagonFormation(6), HexagonFormation(7), AssignmentPolicy::kMinTravel),
      std::invalid_argument);
  EXPECT_THROW(AssignFormation(HexagonFormation(6), HexagonFormation(7), AssignmentPolicy::kFixed),
               std::invalid_argument);
}

}  // namespace
}  // namespace swarm

namespace swarm {
namespace {

TEST(AssignFormationMembersTest, OnlyMembersTradeSlots) {
  // Agents 1 and 3 hold each other's next slots; agent 2 is out and keeps next's entry.
  const Formation current{"a", {{10.0, 0.0, 0.0}, {10.0, 2.0, 0.0}, {10.0, 3.0, 0.0}}};
  const Formation next{"b", {{10.0, 3.0, 0.0}, {10.0, 0.5, 0.0}, {10.0, 0.0, 0.0}}};
  const Formation f =
      AssignFormation(current, next, AssignmentPolicy::kMinTravel, {true, false, true});
  EXPECT_DOUBLE_EQ(f.slots[0].alpha, 0.0);
  EXPECT_DOUBLE_EQ(f.slots[1].alpha, 0.5);  // a non-member: untouched
  EXPECT_DOUBLE_EQ(f.slots[2].alpha, 3.0);
  const Formation fixed =
      AssignFormation(current, next, AssignmentPolicy::kFixed, {true, false, true});
  EXPECT_DOUBLE_EQ(fixed.slots[0].alpha, 3.0);
  // All members: the same as the full assignment.
  const Formation all =
      AssignFormation(current, next, AssignmentPolicy::kMinTravel, {true, true, true});
  const Formation full = AssignFormation(current, next, AssignmentPolicy::kMinTravel);
  for (std::size_t i = 0; i < 3; ++i) EXPECT_DOUBLE_EQ(all.slots[i].alpha, full.slots[i].alpha);
  EXPECT_THROW(AssignFormation(current, next, AssignmentPolicy::kMinTravel, {true}),
               std::invalid_argument);
}

}  // namespace
}  // namespace swarm

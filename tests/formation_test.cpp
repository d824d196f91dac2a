#include "coordinator/plan/formation.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "agent/control/geometry.h"
#include "agent/control/number_text.h"

namespace swarm {
namespace {

constexpr double kTol = 1e-12;

// Slot position in frame B (Theta_B = 0, VL1 at the origin): d h(alpha).
Eigen::Vector2d PointOf(const Slot& s) { return s.d * Heading(s.alpha); }

void ExpectSlots(const Formation& f, const std::vector<double>& d,
                 const std::vector<double>& alpha) {
  ASSERT_EQ(f.slots.size(), d.size());
  ASSERT_EQ(f.slots.size(), alpha.size());
  for (std::size_t i = 0; i < d.size(); ++i) {
    SCOPED_TRACE("slot " + std::to_string(i));
    EXPECT_NEAR(f.slots[i].d, d[i], kTol);
    EXPECT_NEAR(f.slots[i].alpha, alpha[i], kTol);
  }
}

// ---------------------------------------------------------------- built-in shapes

TEST(FormationShapes, HexagonIsTableII) {
  const Formation f = HexagonFormation();
  EXPECT_EQ(f.name, "hexagon");
  ExpectSlots(f, {10, 10, 10, 10, 10, 10},
              {kPi / 6, kPi / 2, 5 * kPi / 6, -5 * kPi / 6, -kPi / 2, -kPi / 6});
}

TEST(FormationShapes, HexagonIsRegularWithSideEqualToRadius) {
  for (double d : {10.0, 2.5}) {
    const Formation f = HexagonFormation(6, d);
    ASSERT_EQ(f.slots.size(), 6u);
    for (std::size_t i = 0; i < 6; ++i) {
      EXPECT_DOUBLE_EQ(f.slots[i].d, d);
      const double side = (PointOf(f.slots[i]) - PointOf(f.slots[(i + 1) % 6])).norm();
      EXPECT_NEAR(side, d, 1e-12 * d) << "side " << i;
    }
  }
}

TEST(FormationShapes, LineIsTableIV) {
  const Formation f = LineFormation();
  EXPECT_EQ(f.name, "line");
  ExpectSlots(f, {3, 9, 15, 3, 9, 15}, {0, 0, 0, kPi, kPi, kPi});
  // All six points lie on the x axis of frame B, three on each side of VL1.
  for (const Slot& s : f.slots) EXPECT_NEAR(PointOf(s).y(), 0.0, 1e-12);
}

TEST(FormationShapes, TriangleIsTableIV) {
  const Formation f = TriangleFormation();
  EXPECT_EQ(f.name, "triangle");
  ExpectSlots(f, {15, 7.5, 15, 7.5, 15, 7.5},
              {0, kPi / 3, 2 * kPi / 3, kPi, -2 * kPi / 3, -kPi / 3});
}

TEST(FormationShapes, TriangleVerticesAreEquilateralWithMidpointsOnEdges) {
  const Formation f = TriangleFormation();
  ASSERT_EQ(f.slots.size(), 6u);
  // Vertices are slots 0, 2, 4; slot 2k+1 lies between vertex 2k and vertex 2k+2.
  const Eigen::Vector2d v[3] = {PointOf(f.slots[0]), PointOf(f.slots[2]), PointOf(f.slots[4])};
  const double side = 15.0 * std::sqrt(3.0);
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector2d& a = v[k];
    const Eigen::Vector2d& b = v[(k + 1) % 3];
    EXPECT_NEAR((a - b).norm(), side, 1e-12) << "edge " << k;
    const Eigen::Vector2d m = PointOf(f.slots[static_cast<std::size_t>(2 * k + 1)]);
    EXPECT_NEAR((m - 0.5 * (a + b)).norm(), 0.0, 1e-12) << "midpoint of edge " << k;
    // On the edge: collinear with a, b and between them.
    EXPECT_NEAR(Cross(b - a, m - a), 0.0, 1e-10);
    EXPECT_NEAR((m - a).norm() + (b - m).norm(), (b - a).norm(), 1e-12);
  }
}

TEST(FormationShapes, RegularPolygonSpacing) {
  for (int n : {1, 3, 5, 8}) {
    SCOPED_TRACE("n = " + std::to_string(n));
    const double radius = 7.0;
    const double phase = 0.3;
    const Formation f = RegularPolygonFormation(n, radius, phase);
    EXPECT_EQ(f.name, "polygon");
    ASSERT_EQ(f.slots.size(), static_cast<std::size_t>(n));
    for (int k = 0; k < n; ++k) {
      const Slot& s = f.slots[static_cast<std::size_t>(k)];
      EXPECT_DOUBLE_EQ(s.d, radius);
      EXPECT_NEAR(s.alpha, WrapAngle(phase + kTwoPi * k / n), kTol);
      EXPECT_GT(s.alpha, -kPi);
      EXPECT_LE(s.alpha, kPi);
      if (n > 1) {
        const Slot& next = f.slots[static_cast<std::size_t>((k + 1) % n)];
        const double chord = (PointOf(s) - PointOf(next)).norm();
        EXPECT_NEAR(chord, 2.0 * radius * std::sin(kPi / n), 1e-12);
        EXPECT_NEAR(WrapAngle(next.alpha - s.alpha), kTwoPi / n, 1e-12);
      }
    }
    EXPECT_TRUE(ValidateFormation(f, n).empty());
  }
}

TEST(FormationShapes, RegularPolygonDefaultPhaseStartsAtZero) {
  const Formation f = RegularPolygonFormation(4, 2.0);
  ExpectSlots(f, {2, 2, 2, 2}, {0, kPi / 2, kPi, -kPi / 2});
}

// ---------------------------------------------------------------- BuiltinFormation

TEST(BuiltinFormation, KnownNames) {
  const auto hex = BuiltinFormation("hexagon", 6);
  ASSERT_TRUE(hex.has_value());
  EXPECT_EQ(hex->name, "hexagon");
  ExpectSlots(*hex, {10, 10, 10, 10, 10, 10},
              {kPi / 6, kPi / 2, 5 * kPi / 6, -5 * kPi / 6, -kPi / 2, -kPi / 6});

  const auto line = BuiltinFormation("line", 6);
  ASSERT_TRUE(line.has_value());
  EXPECT_EQ(line->name, "line");
  EXPECT_EQ(line->slots.size(), 6u);

  const auto tri = BuiltinFormation("triangle", 6);
  ASSERT_TRUE(tri.has_value());
  EXPECT_EQ(tri->name, "triangle");
  EXPECT_EQ(tri->slots.size(), 6u);

  const auto poly = BuiltinFormation("polygon", 4);
  ASSERT_TRUE(poly.has_value());
  EXPECT_EQ(poly->name, "polygon");
  ExpectSlots(*poly, {10, 10, 10, 10}, {0, kPi / 2, kPi, -kPi / 2});
}

TEST(BuiltinFormation, UnknownNameIsNullopt) {
  EXPECT_FALSE(BuiltinFormation("square", 6).has_value());
  EXPECT_FALSE(BuiltinFormation("", 6).has_value());
  EXPECT_FALSE(BuiltinFormation("hexagon ", 6).has_value());
  // polygon needs a positive agent count.
  EXPECT_FALSE(BuiltinFormation("polygon", 0).has_value());
  EXPECT_FALSE(BuiltinFormation("polygon", -3).has_value());
}

TEST(BuiltinFormation, NamesListsEveryBuiltin) {
  const std::vector<std::string> names = BuiltinFormationNames();
  EXPECT_EQ(names,
            (std::vector<std::string>{"hexagon", "line", "triangle", "polygon", "grid", "wedge"}));
  EXPECT_EQ(names, SpacedFormationNames());
  for (const auto& n : names) EXPECT_TRUE(BuiltinFormation(n, 6).has_value()) << n;
}

// ---------------------------------------------------------------- shapes for any N

double MinPairwiseDistance(const Formation& f) {
  double least = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < f.slots.size(); ++i) {
    for (std::size_t j = i + 1; j < f.slots.size(); ++j) {
      least = std::min(least, (SlotVector3D(f.slots[i]) - SlotVector3D(f.slots[j])).norm());
    }
  }
  return least;
}

// Bit for bit: the scenarios and the lockstep runs of today keep their slots.
void ExpectExactSlots(const Formation& f, const std::vector<Slot>& expected) {
  ASSERT_EQ(f.slots.size(), expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) {
    EXPECT_EQ(f.slots[i].d, expected[i].d) << f.name << " slot " << i;
    EXPECT_EQ(f.slots[i].alpha, expected[i].alpha) << f.name << " slot " << i;
    EXPECT_EQ(f.slots[i].z, 0.0) << f.name << " slot " << i;
  }
}

TEST(ShapesForAnyN, SixAgentShapesAreThePapersBitForBit) {
  const std::vector<Slot> hexagon = {{10, kPi / 6},      {10, kPi / 2},  {10, 5 * kPi / 6},
                                     {10, -5 * kPi / 6}, {10, -kPi / 2}, {10, -kPi / 6}};
  const std::vector<Slot> line = {{3, 0}, {9, 0}, {15, 0}, {3, kPi}, {9, kPi}, {15, kPi}};
  const double mid = 15.0 * std::sin(kPi / 6);
  const std::vector<Slot> triangle = {{15, 0},    {mid, kPi / 3},     {15, 2 * kPi / 3},
                                      {mid, kPi}, {15, -2 * kPi / 3}, {mid, -kPi / 3}};
  for (AgentModel model : {AgentModel::k2D, AgentModel::k3D}) {
    ExpectExactSlots(*BuiltinFormation("hexagon", 6, model), hexagon);
    ExpectExactSlots(*BuiltinFormation("line", 6, model), line);
    ExpectExactSlots(*BuiltinFormation("triangle", 6, model), triangle);
    ExpectExactSlots(*BuiltinFormation("polygon", 6, model),
                     RegularPolygonFormation(6, 10.0).slots);
  }
  ExpectExactSlots(HexagonFormation(), hexagon);
  ExpectExactSlots(LineFormation(), line);
  ExpectExactSlots(TriangleFormation(), triangle);
  // The defaults are the spacings the paper's shapes have.
  EXPECT_NEAR(MinPairwiseDistance(HexagonFormation()), kHexagonSpacing, 1e-12);
  EXPECT_NEAR(MinPairwiseDistance(LineFormation()), kLineSpacing, 1e-12);
  EXPECT_NEAR(MinPairwiseDistance(TriangleFormation()), 15.0 * std::sqrt(3.0) / 2, 1e-12);
}

TEST(ShapesForAnyN, EveryShapeHasNDistinctSlotsAtLeastTheSpacingApart) {
  for (AgentModel model : {AgentModel::k2D, AgentModel::k3D}) {
    for (const std::string& shape : SpacedFormationNames()) {
      for (int n : {1, 2, 3, 4, 5, 6, 7, 8, 30, 500}) {
        for (std::optional<double> spacing :
             {std::optional<double>(), std::optional<double>(2.0)}) {
          SCOPED_TRACE(shape + " n = " + std::to_string(n) + " spacing " +
                       (spacing ? std::to_string(*spacing) : "default") +
                       (model == AgentModel::k3D ? " 3d" : " 2d"));
          std::string why;
          const auto f = BuiltinFormation(shape, n, model, &why, spacing);
          ASSERT_TRUE(f.has_value()) << why;
          EXPECT_EQ(f->name, shape);
          ASSERT_EQ(f->slots.size(), static_cast<std::size_t>(n));
          // Valid for the run: d > 0 in 2D, distinct (ValidateFormation's kMinSlotDistance).
          EXPECT_EQ(ValidateFormation(*f, n, "formation", model), std::vector<std::string>{});
          if (n == 1) continue;
          double rule = 0.0;  // the least distance the shape promises
          if (spacing) {
            rule = *spacing;
          } else if (shape == "polygon") {
            rule = 2.0 * 10.0 * std::sin(kPi / n);
          } else if (shape == "triangle") {
            rule = 15.0 * std::sqrt(3.0) / 2;
          } else {
            rule = shape == "hexagon" ? kHexagonSpacing : kLineSpacing;  // line, grid, wedge: 6
          }
          EXPECT_GE(MinPairwiseDistance(*f), rule * (1 - 1e-12));
          // Neighbours are at the spacing (not merely further), but for a polygon's
          // default radius and a thinned last ring or triangle outline.
          if (spacing && !(shape == "hexagon" || shape == "triangle")) {
            EXPECT_NEAR(MinPairwiseDistance(*f), rule, 1e-9 * rule);
          }
        }
      }
    }
  }
}

TEST(ShapesForAnyN, LineIsOnTheAxisSpacedAlternatingAhead) {
  const Formation f = LineFormation(30, 2.0);
  ASSERT_EQ(f.slots.size(), 30u);
  for (std::size_t i = 0; i < 30; ++i) {
    EXPECT_NEAR(PointOf(f.slots[i]).y(), 0.0, 1e-12);
    EXPECT_DOUBLE_EQ(f.slots[i].d, 1.0 + 2.0 * static_cast<double>(i % 15));
    EXPECT_EQ(f.slots[i].alpha, i < 15 ? 0.0 : kPi);
  }
  const Formation odd = LineFormation(7, 2.0);  // one more ahead than behind
  EXPECT_EQ(odd.slots[3].alpha, 0.0);
  EXPECT_EQ(odd.slots[4].alpha, kPi);
}

TEST(ShapesForAnyN, HexagonFillsRingsFromTheInside) {
  const Formation f = HexagonFormation(18, 3.0);  // rings 1 and 2 exactly
  ASSERT_EQ(f.slots.size(), 18u);
  for (std::size_t i = 0; i < 6; ++i) EXPECT_DOUBLE_EQ(f.slots[i].d, 3.0);
  for (std::size_t i = 6; i < 18; ++i) {
    // Ring 2: vertices at 2 s, edge midpoints at 2 s cos(pi/6).
    const double expected = (i - 6) % 2 == 0 ? 6.0 : 6.0 * std::cos(kPi / 6);
    EXPECT_NEAR(f.slots[i].d, expected, 1e-12) << i;
  }
  const Formation partial = HexagonFormation(9, 3.0);  // 3 of ring 2's 12, spread out
  EXPECT_NEAR(partial.slots[6].alpha, kPi / 6, 1e-12);
  EXPECT_NEAR(partial.slots[7].alpha, 5 * kPi / 6, 1e-12);
  EXPECT_NEAR(partial.slots[8].alpha, -kPi / 2, 1e-12);
}

TEST(ShapesForAnyN, TriangleIsAnOutlineWithAVertexAhead) {
  const Formation f = TriangleFormation(9, 2.0);  // three steps per edge
  ASSERT_EQ(f.slots.size(), 9u);
  const double radius = 3 * 2.0 / std::sqrt(3.0);
  for (std::size_t v : {0u, 3u, 6u}) EXPECT_NEAR(f.slots[v].d, radius, 1e-12);
  EXPECT_EQ(f.slots[0].alpha, 0.0);
  // Every slot on an edge: at distance inradius from VL1 along the edge's normal.
  for (std::size_t i = 0; i < 9; ++i) {
    const double normal = kPi / 3 + 2 * kPi / 3 * static_cast<double>(i / 3);
    EXPECT_NEAR(PointOf(f.slots[i]).dot(Heading(normal)), radius / 2, 1e-12) << i;
  }
}

TEST(ShapesForAnyN, GridAvoidsVL1AndWedgeTrails) {
  const Formation grid = GridFormation(9, 2.0);  // 3 x 3: its centre would be VL1
  for (const Slot& s : grid.slots) EXPECT_GT(s.d, 0.5);
  EXPECT_NEAR(MinPairwiseDistance(grid), 2.0, 1e-12);
  const Formation wedge = WedgeFormation(5, 2.0);
  for (const Slot& s : wedge.slots) EXPECT_LT(PointOf(s).x(), 0.0);  // behind VL1
  EXPECT_NEAR(wedge.slots[4].d, 6.0, 1e-12);
}

TEST(ShapesForAnyN, PolygonSpacingIsTheChord) {
  const auto f = BuiltinFormation("polygon", 30, AgentModel::k2D, nullptr, 2.0);
  ASSERT_TRUE(f.has_value());
  EXPECT_NEAR(f->slots[0].d, PolygonRadiusForSpacing(30, 2.0), 1e-12);
  EXPECT_NEAR((PointOf(f->slots[0]) - PointOf(f->slots[1])).norm(), 2.0, 1e-12);
}

TEST(ShapesForAnyN, SpacingBelowTheMinimumIsRefused) {
  for (const std::string& shape : SpacedFormationNames()) {
    std::string why;
    EXPECT_FALSE(BuiltinFormation(shape, 30, AgentModel::k2D, &why, 1e-9).has_value()) << shape;
    EXPECT_EQ(why, "spacing = " + NumberText(1e-9) +
                       ": must be finite and >= 1e-6 m (slots closer than that are one point)");
    EXPECT_FALSE(
        BuiltinFormation(shape, 30, AgentModel::k2D, &why, std::numeric_limits<double>::quiet_NaN())
            .has_value());
    EXPECT_FALSE(BuiltinFormation(shape, 30, AgentModel::k2D, &why, -1.0).has_value());
  }
  EXPECT_TRUE(BuiltinFormation("line", 30, AgentModel::k2D, nullptr, kMinSlotDistance));
  std::string why;
  EXPECT_FALSE(BuiltinFormation("two_ring", 8, AgentModel::k3D, &why, 2.0).has_value());
  EXPECT_EQ(why, "takes no spacing (its size is its radius)");
}

// ---------------------------------------------------------------- ValidateFormation

TEST(ValidateFormation, ValidBuiltinsGiveNoErrors) {
  EXPECT_TRUE(ValidateFormation(HexagonFormation(), 6).empty());
  EXPECT_TRUE(ValidateFormation(HexagonFormation(6, 0.5), 6).empty());
  EXPECT_TRUE(ValidateFormation(LineFormation(), 6).empty());
  EXPECT_TRUE(ValidateFormation(TriangleFormation(), 6).empty());
  for (int n = 1; n <= 12; ++n) {
    EXPECT_TRUE(ValidateFormation(*BuiltinFormation("polygon", n), n).empty()) << n;
  }
}

TEST(ValidateFormation, DMustBeFinite) {
  Formation f{"f", {{1, 0}, {std::numeric_limits<double>::quiet_NaN(), kPi / 2}, {1, kPi}}};
  EXPECT_EQ(ValidateFormation(f, 3),
            (std::vector<std::string>{"formation.slots[1].d = nan: must be finite and > 0"}));
  f.slots[1].d = std::numeric_limits<double>::infinity();
  EXPECT_EQ(ValidateFormation(f, 3),
            (std::vector<std::string>{"formation.slots[1].d = inf: must be finite and > 0"}));
}

TEST(ValidateFormation, DMustBePositive) {
  Formation f{"f", {{1, 0}, {2, kPi / 2}, {-1.5, kPi}}};
  EXPECT_EQ(ValidateFormation(f, 3),
            (std::vector<std::string>{"formation.slots[2].d = -1.5: must be finite and > 0"}));
  f.slots[2].d = 0.0;
  EXPECT_EQ(ValidateFormation(f, 3),
            (std::vector<std::string>{"formation.slots[2].d = 0: must be finite and > 0"}));
}

TEST(ValidateFormation, AlphaMustBeFinite) {
  Formation f{"f", {{1, std::numeric_limits<double>::infinity()}, {2, 0}}};
  EXPECT_EQ(ValidateFormation(f, 2),
            (std::vector<std::string>{"formation.slots[0].alpha = inf: must be finite"}));
  f.slots[0].alpha = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(ValidateFormation(f, 2),
            (std::vector<std::string>{"formation.slots[0].alpha = nan: must be finite"}));
}

TEST(ValidateFormation, BadDAndAlphaOfOneSlotGiveTwoMessages) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const Formation f{"f", {{nan, nan}}};
  EXPECT_EQ(ValidateFormation(f, 1),
            (std::vector<std::string>{"formation.slots[0].d = nan: must be finite and > 0",
                                      "formation.slots[0].alpha = nan: must be finite"}));
}

TEST(ValidateFormation, CoincidentSlotsAreRejected) {
  const Formation f{"f", {{5, 0.25}, {3, 1}, {5, 0.25}}};
  EXPECT_EQ(ValidateFormation(f, 3),
            (std::vector<std::string>{"formation.slots[0] and slots[2]: are at the same point "
                                      "(0 m apart); slots must be distinct"}));
}

TEST(ValidateFormation, CoincidentSlotsWithAlphaDifferingByTwoPi) {
  // Same point written two ways: alpha and alpha + 2 pi (and -pi vs pi).
  const Formation f{"f", {{4, kPi / 3}, {4, kPi / 3 + kTwoPi}, {2, -kPi}, {2, kPi}}};
  const std::vector<std::string> errors = ValidateFormation(f, 4);
  ASSERT_EQ(errors.size(), 2u);
  const std::string prefix01 = "formation.slots[0] and slots[1]: are at the same point (";
  const std::string prefix23 = "formation.slots[2] and slots[3]: are at the same point (";
  const std::string suffix = " m apart); slots must be distinct";
  for (std::size_t i = 0; i < 2; ++i) {
    const std::string& e = errors[i];
    const std::string& prefix = i == 0 ? prefix01 : prefix23;
    ASSERT_EQ(e.rfind(prefix, 0), 0u) << e;
    ASSERT_GE(e.size(), prefix.size() + suffix.size()) << e;
    EXPECT_EQ(e.substr(e.size() - suffix.size()), suffix) << e;
    const std::string dist = e.substr(prefix.size(), e.size() - prefix.size() - suffix.size());
    EXPECT_LT(std::stod(dist), 1e-6) << e;
  }
}

TEST(ValidateFormation, SlotsFartherThanThresholdAreDistinct) {
  // 1e-5 m apart: above the 1e-6 m threshold.
  const Formation f{"f", {{1, 0}, {1 + 1e-5, 0}}};
  EXPECT_TRUE(ValidateFormation(f, 2).empty());
}

TEST(ValidateFormation, CoincidenceIsNotCheckedForInvalidSlots) {
  // The NaN slot is reported once, not also as coincident with anything.
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const Formation f{"f", {{nan, 0}, {nan, 0}}};
  EXPECT_EQ(ValidateFormation(f, 2),
            (std::vector<std::string>{"formation.slots[0].d = nan: must be finite and > 0",
                                      "formation.slots[1].d = nan: must be finite and > 0"}));
}

TEST(ValidateFormation, SlotCountMustEqualAgentCount) {
  EXPECT_EQ(ValidateFormation(HexagonFormation(), 5),
            (std::vector<std::string>{"formation.slots: has 6 slots for 5 agents; the slot "
                                      "count must equal the agent count"}));
  EXPECT_EQ(ValidateFormation(LineFormation(), 7),
            (std::vector<std::string>{"formation.slots: has 6 slots for 7 agents; the slot "
                                      "count must equal the agent count"}));
}

TEST(ValidateFormation, EmptySlotListIsRejected) {
  const Formation f{"empty", {}};
  EXPECT_EQ(ValidateFormation(f, 0),
            (std::vector<std::string>{"formation.slots: must hold at least one slot"}));
  // With agents the count rule fires as well.
  EXPECT_EQ(ValidateFormation(f, 3),
            (std::vector<std::string>{"formation.slots: must hold at least one slot",
                                      "formation.slots: has 0 slots for 3 agents; the slot "
                                      "count must equal the agent count"}));
}

TEST(ValidateFormation, WherePrefixesEveryMessage) {
  const Formation f{"f", {{-2, 0}, {1, 1}, {1, 1}}};
  EXPECT_EQ(ValidateFormation(f, 3, "reshapes[1].formation"),
            (std::vector<std::string>{
                "reshapes[1].formation.slots[0].d = -2: must be finite and > 0",
                "reshapes[1].formation.slots[1] and slots[2]: are at the same point (0 m "
                "apart); slots must be distinct"}));
  // The pairwise rule waits for the right count (it is quadratic in the slots, and a
  // request from the wire may carry any number of them).
  EXPECT_EQ(ValidateFormation(f, 4, "reshapes[1].formation"),
            (std::vector<std::string>{
                "reshapes[1].formation.slots[0].d = -2: must be finite and > 0",
                "reshapes[1].formation.slots: has 3 slots for 4 agents; the slot count must "
                "equal the agent count"}));
}

TEST(ValidateFormation, TheNameFitsTheWire) {
  Formation f{std::string(kMaxFormationName, 'n'), {{1, 0}}};
  EXPECT_TRUE(ValidateFormation(f, 1).empty());
  f.name += "x";
  const std::vector<std::string> errors = ValidateFormation(f, 1);
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_NE(errors[0].find("must be at most 32 characters"), std::string::npos) << errors[0];
}

// ---------------------------------------------------------------- 3D formations

TEST(Formation3D, SlotVectorIsThe2DPointWithAltitude) {
  const Slot s{10, kPi / 3, 2};
  const Eigen::Vector3d b = SlotVector3D(s);
  EXPECT_NEAR(b.x(), PointOf(s).x(), kTol);
  EXPECT_NEAR(b.y(), PointOf(s).y(), kTol);
  EXPECT_EQ(b.z(), 2);
}

TEST(Formation3D, OctahedronIsSixVerticesAtTheRadius) {
  const Formation f = OctahedronFormation(7);
  ASSERT_EQ(f.slots.size(), 6u);
  const std::vector<Eigen::Vector3d> expected = {{7, 0, 0},  {0, 7, 0}, {-7, 0, 0},
                                                 {0, -7, 0}, {0, 0, 7}, {0, 0, -7}};
  for (std::size_t i = 0; i < 6; ++i) {
    EXPECT_LT((SlotVector3D(f.slots[i]) - expected[i]).norm(), 1e-12) << "slot " << i;
  }
  // Every edge of a regular octahedron is r sqrt(2); opposite vertices are 2r apart.
  for (std::size_t i = 0; i < 6; ++i) {
    for (std::size_t j = i + 1; j < 6; ++j) {
      const double dist = (SlotVector3D(f.slots[i]) - SlotVector3D(f.slots[j])).norm();
      const bool opposite = (i < 4 && j < 4 && j - i == 2) || (i == 4 && j == 5);
      EXPECT_NEAR(dist, opposite ? 14.0 : 7.0 * std::sqrt(2.0), 1e-12) << i << "-" << j;
    }
  }
  EXPECT_TRUE(ValidateFormation(f, 6, "formation", AgentModel::k3D).empty());
}

TEST(Formation3D, TwoRingHasTwoStaggeredRings) {
  const Formation f = TwoRingFormation(8, 10, 3);
  ASSERT_EQ(f.slots.size(), 8u);
  for (std::size_t i = 0; i < 8; ++i) {
    EXPECT_EQ(f.slots[i].d, 10);
    EXPECT_EQ(f.slots[i].z, i < 4 ? -3.0 : 3.0);
  }
  EXPECT_NEAR(f.slots[1].alpha - f.slots[0].alpha, kPi / 2, kTol);
  EXPECT_NEAR(f.slots[4].alpha - f.slots[0].alpha, kPi / 4, kTol);  // half a spacing
  EXPECT_TRUE(ValidateFormation(f, 8, "formation", AgentModel::k3D).empty());
}

TEST(Formation3D, BuiltinsByModelAndCount) {
  std::string why;
  EXPECT_TRUE(BuiltinFormation("octahedron", 6, AgentModel::k3D, &why).has_value());
  EXPECT_EQ(BuiltinFormation("two_ring", 10, AgentModel::k3D, &why)->slots.size(), 10u);
  EXPECT_FALSE(BuiltinFormation("two_ring", 5, AgentModel::k3D, &why).has_value());
  EXPECT_EQ(why, "needs an even agent count >= 4 (the run has 5)");
  EXPECT_FALSE(BuiltinFormation("octahedron", 6, AgentModel::k2D, &why).has_value());
  EXPECT_EQ(why, "a 3D formation: only for model 3d");
  EXPECT_FALSE(BuiltinFormation("pentagram", 6, AgentModel::k3D, &why).has_value());
  EXPECT_EQ(why, "");
  EXPECT_TRUE(BuiltinFormation("hexagon", 6, AgentModel::k3D).has_value());  // flat is fine
  const auto names = BuiltinFormationNames(AgentModel::k3D);
  EXPECT_NE(std::find(names.begin(), names.end(), "two_ring"), names.end());
  const auto names_2d = BuiltinFormationNames();
  EXPECT_EQ(std::find(names_2d.begin(), names_2d.end(), "two_ring"), names_2d.end());
}

TEST(Formation3D, Rules) {
  // 2D: an altitude offset is refused; 3D: d = 0 is fine, coincident points are not.
  const Formation flat_with_z{"f", {{10, 0, 1}}};
  EXPECT_EQ(ValidateFormation(flat_with_z, 1),
            (std::vector<std::string>{
                "formation.slots[0].z = 1: must be 0 in a 2D run (altitude offsets need model: "
                "3d)"}));
  EXPECT_TRUE(ValidateFormation(flat_with_z, 1, "formation", AgentModel::k3D).empty());
  const Formation above{"f", {{0, 0, 5}, {0, 2, 5}}};
  const auto errors = ValidateFormation(above, 2, "formation", AgentModel::k3D);
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_NE(errors[0].find("slots[0] and slots[1]: are at the same point"), std::string::npos);
  const Formation bad{"f", {{-1, 0, 0}, {1, 0, std::numeric_limits<double>::quiet_NaN()}}};
  EXPECT_EQ(ValidateFormation(bad, 2, "formation", AgentModel::k3D),
            (std::vector<std::string>{"formation.slots[0].d = -1: must be finite and >= 0",
                                      "formation.slots[1].z = nan: must be finite"}));
}

}  // namespace
}  // namespace swarm

#include "coordinator/plan/formation.h"

#include <algorithm>
#include <cmath>

#include "agent/control/geometry.h"
#include "agent/control/number_text.h"

namespace swarm {
namespace {

// Table II's hexagon vertices and Table IV's triangle vertices and edge midpoints, as the
// paper's angles (literal, so the six-agent shapes are bit for bit the paper's).
constexpr double kHexagonVertexAlpha[6] = {kPi / 6,      kPi / 2,  5 * kPi / 6,
                                           -5 * kPi / 6, -kPi / 2, -kPi / 6};
constexpr double kTriangleVertexAlpha[3] = {0.0, 2 * kPi / 3, -2 * kPi / 3};
constexpr double kTriangleMidpointAlpha[3] = {kPi / 3, kPi, -kPi / 3};

// The slot at a point of frame B.
Slot SlotAt(const Eigen::Vector2d& p) { return {p.norm(), std::atan2(p.y(), p.x())}; }

// `count` of the `places` (in order) taken evenly: place floor(i places / count).
std::vector<Slot> TakeEvenly(const std::vector<Slot>& places, int count) {
  std::vector<Slot> out;
  const auto total = static_cast<long>(places.size());
  for (long i = 0; i < count; ++i)
    out.push_back(places[static_cast<std::size_t>(i * total / count)]);
  return out;
}

// A point on the edge of a regular polygon in polar form about its centre, `u` m from the
// edge's midpoint (counterclockwise positive): exact at the midpoint (u = 0), where the
// paper's triangle has its midpoint slots.
Slot EdgePoint(double inradius, double midpoint_alpha, double u) {
  if (u == 0.0) return {inradius, midpoint_alpha};
  return {std::hypot(inradius, u), WrapAngle(midpoint_alpha + std::atan2(u, inradius))};
}

}  // namespace

std::optional<std::string> CheckSpacing(double spacing) {
  static_assert(kMinSlotDistance == 1e-6, "the message below names the minimum");
  if (std::isfinite(spacing) && spacing >= kMinSlotDistance) return std::nullopt;
  return "spacing = " + NumberText(spacing) +
         ": must be finite and >= 1e-6 m (slots closer than that are one point)";
}

Formation HexagonFormation(int n, double spacing) {
  Formation f{"hexagon", {}};
  for (int ring = 1; static_cast<int>(f.slots.size()) < n; ++ring) {
    const double radius = ring * spacing;
    std::vector<Slot> places;
    for (int j = 0; j < 6; ++j) {
      places.push_back({radius, kHexagonVertexAlpha[j]});
      const Eigen::Vector2d a = radius * Heading(kHexagonVertexAlpha[j]);
      const Eigen::Vector2d b = radius * Heading(kHexagonVertexAlpha[(j + 1) % 6]);
      for (int k = 1; k < ring; ++k)
        places.push_back(SlotAt(a + (b - a) * (static_cast<double>(k) / ring)));
    }
    const int left = n - static_cast<int>(f.slots.size());
    for (const Slot& s : TakeEvenly(places, std::min(left, 6 * ring))) f.slots.push_back(s);
  }
  return f;
}

Formation LineFormation(int n, double spacing) {
  Formation f{"line", {}};
  const int ahead = (n + 1) / 2;
  for (int k = 0; k < ahead; ++k) f.slots.push_back({spacing * (0.5 + k), 0.0});
  for (int k = 0; k < n - ahead; ++k) f.slots.push_back({spacing * (0.5 + k), kPi});
  return f;
}

Formation TriangleFormation(int n, std::optional<double> spacing) {
  Formation f{"triangle", {}};
  const int steps = std::max(1, (n + 2) / 3);  // per edge
  // The circumradius R = steps * spacing / sqrt(3); the inradius R sin(pi/6), as Table IV
  // writes the midpoints' d.
  const double per_step = spacing ? *spacing / std::sqrt(3.0) : kTriangleCircumradiusPerStep;
  const double radius = steps * per_step;
  const double inradius = radius * std::sin(kPi / 6);
  const double step = spacing ? *spacing : per_step * std::sqrt(3.0);
  std::vector<Slot> places;
  for (int e = 0; e < 3; ++e) {
    places.push_back({radius, kTriangleVertexAlpha[e]});
    for (int k = 1; k < steps; ++k) {
      places.push_back(EdgePoint(inradius, kTriangleMidpointAlpha[e], (k - 0.5 * steps) * step));
    }
  }
  f.slots = TakeEvenly(places, n);
  return f;
}

Formation RegularPolygonFormation(int n, double radius, double phase) {
  Formation f{"polygon", {}};
  for (int k = 0; k < n; ++k) {
    f.slots.push_back({radius, WrapAngle(phase + kTwoPi * k / n)});
  }
  return f;
}

double PolygonRadiusForSpacing(int n, double spacing) {
  if (n <= 1) return spacing;
  return spacing / (2.0 * std::sin(kPi / n));
}

Formation GridFormation(int n, double spacing) {
  Formation f{"grid", {}};
  const int columns = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(n))));
  const int rows = (n + columns - 1) / columns;
  const double shift = columns % 2 == 1 && rows % 2 == 1 ? 0.5 : 0.0;
  for (int i = 0; i < n; ++i) {
    const int row = i / columns, column = i % columns;
    const Eigen::Vector2d p((column - 0.5 * (columns - 1) + shift) * spacing,
                            (0.5 * (rows - 1) - row) * spacing);
    f.slots.push_back(SlotAt(p));
  }
  return f;
}

Formation WedgeFormation(int n, double spacing) {
  Formation f{"wedge", {}};
  for (int i = 0; i < n; ++i) {
    const double arm = i % 2 == 0 ? 1.0 : -1.0;  // left (y > 0), right
    f.slots.push_back({(i / 2 + 1) * spacing, arm * (kPi - kPi / 6)});
  }
  return f;
}

Formation OctahedronFormation(double r) {
  return {"octahedron",
          {{r, 0.0, 0.0},
           {r, kPi / 2, 0.0},
           {r, kPi, 0.0},
           {r, -kPi / 2, 0.0},
           {0.0, 0.0, r},
           {0.0, 0.0, -r}}};
}

Formation TwoRingFormation(int n, double r, double h, double phase) {
  Formation f{"two_ring", {}};
  const int per_ring = n / 2;
  for (int ring = 0; ring < 2; ++ring) {
    const double offset = ring == 0 ? 0.0 : kPi / per_ring;
    for (int k = 0; k < per_ring; ++k) {
      f.slots.push_back({r, WrapAngle(phase + offset + kTwoPi * k / per_ring), ring == 0 ? -h : h});
    }
  }
  return f;
}

std::vector<std::string> SpacedFormationNames() {
  return {"hexagon", "line", "triangle", "polygon", "grid", "wedge"};
}

std::vector<std::string> BuiltinFormationNames(AgentModel model) {
  std::vector<std::string> names = SpacedFormationNames();
  if (model == AgentModel::k3D) {
    names.push_back("octahedron");
    names.push_back("two_ring");
  }
  return names;
}

std::optional<Formation> BuiltinFormation(const std::string& name, int agent_count,
                                          AgentModel model, std::string* why,
                                          std::optional<double> spacing) {
  if (why) why->clear();
  const auto fail = [&](std::string text) -> std::optional<Formation> {
    if (why) *why = std::move(text);
    return std::nullopt;
  };
  const std::vector<std::string> spaced = SpacedFormationNames();
  if (std::find(spaced.begin(), spaced.end(), name) != spaced.end()) {
    if (agent_count < 1) {
      return fail("needs an agent count >= 1 (the run has " + std::to_string(agent_count) + ")");
    }
    if (spacing) {
      if (auto bad = CheckSpacing(*spacing)) return fail(*bad);
    }
    const int n = agent_count;
    if (name == "hexagon") return HexagonFormation(n, spacing.value_or(kHexagonSpacing));
    if (name == "line") return LineFormation(n, spacing.value_or(kLineSpacing));
    if (name == "triangle") return TriangleFormation(n, spacing);
    if (name == "grid") return GridFormation(n, spacing.value_or(kGridSpacing));
    if (name == "wedge") return WedgeFormation(n, spacing.value_or(kWedgeSpacing));
    return RegularPolygonFormation(n, spacing ? PolygonRadiusForSpacing(n, *spacing) : 10.0);
  }
  if (name == "octahedron" || name == "two_ring") {
    if (model != AgentModel::k3D) return fail("a 3D formation: only for model 3d");
    if (spacing) return fail("takes no spacing (its size is its radius)");
    if (name == "octahedron") return OctahedronFormation();
    if (agent_count < 4 || agent_count % 2 != 0) {
      return fail("needs an even agent count >= 4 (the run has " + std::to_string(agent_count) +
                  ")");
    }
    return TwoRingFormation(agent_count);
  }
  return std::nullopt;
}

std::vector<std::string> ValidateFormation(const Formation& formation, int agent_count,
                                           const std::string& where, AgentModel model) {
  const bool three_d = model == AgentModel::k3D;
  std::vector<std::string> errors;
  const auto& slots = formation.slots;
  if (formation.name.size() > kMaxFormationName) {
    errors.push_back(where + ".name = " + formation.name + ": must be at most " +
                     std::to_string(kMaxFormationName) + " characters");
  }
  if (slots.empty()) errors.push_back(where + ".slots: must hold at least one slot");
  std::vector<bool> usable(slots.size(), false);
  for (std::size_t i = 0; i < slots.size(); ++i) {
    const std::string key = where + ".slots[" + std::to_string(i) + "]";
    const Slot& s = slots[i];
    bool ok = true;
    if (three_d && (!std::isfinite(s.d) || s.d < 0.0)) {
      errors.push_back(key + ".d = " + NumberText(s.d) + ": must be finite and >= 0");
      ok = false;
    } else if (!three_d && (!std::isfinite(s.d) || s.d <= 0.0)) {
      errors.push_back(key + ".d = " + NumberText(s.d) + ": must be finite and > 0");
      ok = false;
    }
    if (!std::isfinite(s.alpha)) {
      errors.push_back(key + ".alpha = " + NumberText(s.alpha) + ": must be finite");
      ok = false;
    }
    if (three_d && !std::isfinite(s.z)) {
      errors.push_back(key + ".z = " + NumberText(s.z) + ": must be finite");
      ok = false;
    } else if (!three_d && s.z != 0.0) {
      errors.push_back(key + ".z = " + NumberText(s.z) +
                       ": must be 0 in a 2D run (altitude offsets need model: 3d)");
      ok = false;
    }
    usable[i] = ok;
  }
  // Pairwise, so only for the right count: a request with far too many slots must not
  // cost the coordinator minutes before it is refused.
  const bool count_ok = static_cast<int>(slots.size()) == agent_count;
  for (std::size_t i = 0; count_ok && i < slots.size(); ++i) {
    for (std::size_t j = i + 1; j < slots.size(); ++j) {
      if (!usable[i] || !usable[j]) continue;
      const double dist = (SlotVector3D(slots[i]) - SlotVector3D(slots[j])).norm();
      if (dist < kMinSlotDistance) {
        errors.push_back(where + ".slots[" + std::to_string(i) + "] and slots[" +
                         std::to_string(j) + "]: are at the same point (" + NumberText(dist) +
                         " m apart); slots must be distinct");
      }
    }
  }
  if (!count_ok) {
    errors.push_back(where + ".slots: has " + std::to_string(slots.size()) + " slots for " +
                     std::to_string(agent_count) +
                     " agents; the slot count must equal the agent count");
  }
  return errors;
}

}  // namespace swarm

#include "coordinator/plan/formation.h"

#include <cmath>

#include "agent/control/geometry.h"
#include "agent/control/number_text.h"

namespace swarm {
namespace {

constexpr double kCoincidentSlotDistance = 1e-6;  // m

}  // namespace

Formation HexagonFormation(double d) {
  Formation f{"hexagon", {}};
  for (double alpha : {kPi / 6, kPi / 2, 5 * kPi / 6, -5 * kPi / 6, -kPi / 2, -kPi / 6}) {
    f.slots.push_back({d, alpha});
  }
  return f;
}

Formation LineFormation() {
  return {"line", {{3, 0}, {9, 0}, {15, 0}, {3, kPi}, {9, kPi}, {15, kPi}}};
}

Formation TriangleFormation() {
  const double mid = 15.0 * std::sin(kPi / 6);
  return {"triangle",
          {{15, 0},
           {mid, kPi / 3},
           {15, 2 * kPi / 3},
           {mid, kPi},
           {15, -2 * kPi / 3},
           {mid, -kPi / 3}}};
}

Formation RegularPolygonFormation(int n, double radius, double phase) {
  Formation f{"polygon", {}};
  for (int k = 0; k < n; ++k) {
    f.slots.push_back({radius, WrapAngle(phase + kTwoPi * k / n)});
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

std::vector<std::string> BuiltinFormationNames(AgentModel model) {
  if (model == AgentModel::k3D) {
    return {"hexagon", "line", "triangle", "polygon", "octahedron", "two_ring"};
  }
  return {"hexagon", "line", "triangle", "polygon"};
}

std::optional<Formation> BuiltinFormation(const std::string& name, int agent_count,
                                          AgentModel model, std::string* why) {
  if (why) why->clear();
  if (name == "hexagon") return HexagonFormation();
  if (name == "line") return LineFormation();
  if (name == "triangle") return TriangleFormation();
  if (name == "polygon" && agent_count > 0) return RegularPolygonFormation(agent_count, 10.0);
  if (name == "octahedron" || name == "two_ring") {
    if (model != AgentModel::k3D) {
      if (why) *why = "a 3D formation: only for model 3d";
      return std::nullopt;
    }
    if (name == "octahedron") return OctahedronFormation();
    if (agent_count < 4 || agent_count % 2 != 0) {
      if (why) {
        *why = "needs an even agent count >= 4 (the run has " + std::to_string(agent_count) + ")";
      }
      return std::nullopt;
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
      if (dist < kCoincidentSlotDistance) {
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

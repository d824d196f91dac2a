#pragma once
// Formation shapes as slot lists (d_i, alpha_i) relative to the virtual leaders
// (eq. 2.3): r_i* = r_v1 + d_i h(Theta_B + alpha_i). Agent i (1-based) takes slots[i-1].

#include <optional>
#include <string>
#include <vector>

#include "agent/formation_errors.h"

namespace swarm {

struct Formation {
  std::string name;
  std::vector<Slot> slots;
};

/// Table II: six slots at d on a regular hexagon, alpha = pi/6 + k pi/3 in the paper's
/// order (pi/6, pi/2, 5pi/6, -5pi/6, -pi/2, -pi/6).
Formation HexagonFormation(double d = 10.0);
/// Table IV, line: d = [3, 9, 15, 3, 9, 15], alpha = [0, 0, 0, pi, pi, pi].
Formation LineFormation();
/// Table IV, triangle: vertices at d = 15 (alpha = 0, 2pi/3, -2pi/3) and edge midpoints
/// at 15 sin(pi/6) (alpha = pi/3, pi, -pi/3), in the paper's order.
Formation TriangleFormation();
/// n slots on a circle of the given radius, slot k at alpha = phase + 2 pi k / n.
Formation RegularPolygonFormation(int n, double radius, double phase = 0.0);

/// The built-in formations by name for `agent_count` agents: "hexagon", "line",
/// "triangle" (6 agents), "polygon" (any count, radius 10). nullopt for an unknown name.
std::optional<Formation> BuiltinFormation(const std::string& name, int agent_count);
/// Names accepted by BuiltinFormation, for messages.
std::vector<std::string> BuiltinFormationNames();

/// Checks a formation against the rules: at least one slot, every d finite and > 0, every
/// alpha finite, no two slots closer than 1e-6 m in frame B, slot count == agent_count.
/// Returns one message per violation, each naming the slot ("slots[3].d = -1: must be
/// > 0"); empty when valid. `where` prefixes each message (a key path).
std::vector<std::string> ValidateFormation(const Formation& formation, int agent_count,
                                           const std::string& where = "formation");

}  // namespace swarm

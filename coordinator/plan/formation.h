#pragma once
// Formation shapes as slot lists (d_i, alpha_i) relative to the virtual leaders
// (eq. 2.3): r_i* = r_v1 + d_i h(Theta_B + alpha_i). Agent i (1-based) takes slots[i-1].

#include <optional>
#include <string>
#include <vector>

#include "agent/control/formation_errors.h"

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

/// 3D: the six vertices of a regular octahedron of circumradius r around VL1, in the
/// order +x, +y, -x, -y (alpha = 0, pi/2, pi, -pi/2 at d = r), then +z, -z (d = 0).
Formation OctahedronFormation(double r = 10.0);
/// 3D: n (even, >= 4) slots on two horizontal rings of radius r, n/2 at z = -h with
/// alpha = phase + 2 pi k / (n/2), then n/2 at z = +h rotated by half a spacing.
Formation TwoRingFormation(int n, double r = 10.0, double h = 5.0, double phase = 0.0);

/// The built-in formations by name for `agent_count` agents: "hexagon", "line",
/// "triangle" (6 agents), "polygon" (any count, radius 10); in 3D runs also
/// "octahedron" (6 agents, r = 10) and "two_ring" (even count >= 4, r = 10, h = 5).
/// nullopt for an unknown name, or a name that does not apply to the model or count; then
/// `why` (if given) says which, or stays empty for a name that is not built in at all.
std::optional<Formation> BuiltinFormation(const std::string& name, int agent_count,
                                          AgentModel model = AgentModel::k2D,
                                          std::string* why = nullptr);
/// Names accepted by BuiltinFormation for the model, for messages.
std::vector<std::string> BuiltinFormationNames(AgentModel model = AgentModel::k2D);

/// Longest formation name: what the wire carries (swarm.idl's string<32>), so a scenario,
/// a formation file and a CLI request are held to the same rule.
inline constexpr std::size_t kMaxFormationName = 32;

/// Checks a formation against the rules: a name of at most kMaxFormationName characters,
/// at least one slot, slot count == agent_count, no two slots closer than 1e-6 m in frame
/// B (checked only when the count is right: it is quadratic in the slots), and per slot
///  - 2D: d finite and > 0, alpha finite, z == 0 (a 2D agent has no altitude);
///  - 3D: d finite and >= 0 (d = 0: straight above or below VL1), alpha and z finite.
/// Returns one message per violation, each naming the slot ("slots[3].d = -1: must be
/// > 0"); empty when valid. `where` prefixes each message (a key path).
std::vector<std::string> ValidateFormation(const Formation& formation, int agent_count,
                                           const std::string& where = "formation",
                                           AgentModel model = AgentModel::k2D);

}  // namespace swarm

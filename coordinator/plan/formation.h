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

/// The least distance between two slots, m: closer ones are one point (ValidateFormation
/// refuses them), so a shape's spacing below it is refused too (CheckSpacing).
inline constexpr double kMinSlotDistance = 1e-6;

/// The shapes below are generated for any agent count n >= 1 with a spacing: the least
/// distance between two of their slots, attained between neighbours. The defaults put the
/// six-agent shapes exactly where the paper has them (docs/math.md section 7.3):
inline constexpr double kHexagonSpacing = 10.0;  ///< Table II: d = 10
inline constexpr double kLineSpacing = 6.0;      ///< Table IV line: d = 3, 9, 15
inline constexpr double kGridSpacing = 6.0;      ///< as the line
inline constexpr double kWedgeSpacing = 6.0;     ///< as the line
/// Table IV triangle: circumradius 15 for six agents, so 15 sqrt(3) / 2 = 12.99 m between
/// neighbours. The default is this scale itself (TriangleFormation), not the rounded number.
inline constexpr double kTriangleCircumradiusPerStep = 7.5;

/// Hexagonal rings around VL1 (a hexagonal lattice without its centre, which is VL1):
/// ring k has 6k slots on the hexagon of circumradius k * spacing, its vertices at
/// alpha = pi/6 + j pi/3 (Table II's order, counterclockwise) and k - 1 slots evenly on each
/// edge. Rings fill from the inside; a partial last ring takes every (6k/m)-th place. n = 6,
/// spacing 10: Table II.
Formation HexagonFormation(int n = 6, double spacing = kHexagonSpacing);
/// A line along the frame's axis through VL1, slots alternating sides outward from VL1:
/// ceil(n/2) at d = spacing (1/2 + k) ahead (alpha = 0), then floor(n/2) behind (alpha =
/// pi). n = 6, spacing 6: Table IV's d = [3, 9, 15, 3, 9, 15], alpha = [0, 0, 0, pi, pi, pi].
Formation LineFormation(int n = 6, double spacing = kLineSpacing);
/// The outline of an equilateral triangle centred on VL1 with a vertex at alpha = 0:
/// m = ceil(n/3) steps of `spacing` per edge, the 3m lattice points of the outline walked
/// counterclockwise from that vertex, of which n are taken evenly. Without a spacing the
/// Table IV scale: circumradius 7.5 m per step (n = 6: vertices at d = 15, alpha = 0,
/// 2pi/3, -2pi/3, and edge midpoints at 15 sin(pi/6), alpha = pi/3, pi, -pi/3, in the
/// paper's order).
Formation TriangleFormation(int n = 6, std::optional<double> spacing = std::nullopt);
/// n slots on a circle of the given radius, slot k at alpha = phase + 2 pi k / n.
Formation RegularPolygonFormation(int n, double radius, double phase = 0.0);
/// The radius at which RegularPolygonFormation's neighbours are `spacing` apart:
/// spacing / (2 sin(pi/n)); n = 1: spacing; n = 2: spacing / 2.
double PolygonRadiusForSpacing(int n, double spacing);
/// A square grid centred on VL1: ceil(sqrt(n)) columns along the frame's axis, rows filled
/// from the frame's left (the alpha = pi/2 side, +y) first, `spacing` apart. When the grid's centre
/// is a grid point (odd columns and odd rows) the grid is shifted half a spacing ahead, since that
/// point would be VL1 itself (d = 0, refused in 2D).
Formation GridFormation(int n, double spacing = kGridSpacing);
/// A V behind VL1 (VL1 at its apex): two arms at +-30 degrees from the backward axis (a
/// 60 degree V), slot 2k on the left arm and 2k+1 on the right, both at d = (k+1) spacing.
/// Any two slots are at least `spacing` apart (on an arm: by d; across: the arms are
/// 60 degrees apart, so the distance is spacing sqrt(i^2 + j^2 - ij) >= spacing).
Formation WedgeFormation(int n, double spacing = kWedgeSpacing);

/// Why `spacing` cannot space a shape's slots: not finite, or below kMinSlotDistance
/// ("spacing = 1e-09: must be finite and >= 1e-06 m (slots closer than that are one
/// point)"); nullopt when it can.
std::optional<std::string> CheckSpacing(double spacing);

/// 3D: the six vertices of a regular octahedron of circumradius r around VL1, in the
/// order +x, +y, -x, -y (alpha = 0, pi/2, pi, -pi/2 at d = r), then +z, -z (d = 0).
Formation OctahedronFormation(double r = 10.0);
/// 3D: n (even, >= 4) slots on two horizontal rings of radius r, n/2 at z = -h with
/// alpha = phase + 2 pi k / (n/2), then n/2 at z = +h rotated by half a spacing.
Formation TwoRingFormation(int n, double r = 10.0, double h = 5.0, double phase = 0.0);

/// The built-in formations by name for `agent_count` agents, each for any count >= 1:
/// "hexagon", "line", "triangle", "grid", "wedge" (with `spacing`, default the shape's
/// above), "polygon" (radius 10, or PolygonRadiusForSpacing with a spacing); in 3D runs the
/// same, flat at VL1's altitude, and also "octahedron" (6 agents, r = 10) and "two_ring"
/// (even count >= 4, r = 10, h = 5), which take no spacing. nullopt for an unknown name, a
/// name that does not apply to the model or count, or a spacing CheckSpacing refuses; then
/// `why` (if given) says which, or stays empty for a name that is not built in at all.
std::optional<Formation> BuiltinFormation(const std::string& name, int agent_count,
                                          AgentModel model = AgentModel::k2D,
                                          std::string* why = nullptr,
                                          std::optional<double> spacing = std::nullopt);
/// Names accepted by BuiltinFormation for the model, for messages.
std::vector<std::string> BuiltinFormationNames(AgentModel model = AgentModel::k2D);
/// The names that take a spacing (BuiltinFormation's generated shapes).
std::vector<std::string> SpacedFormationNames();

/// Longest formation name: what the wire carries (swarm.idl's string<32>), so a scenario,
/// a formation file and a CLI request are held to the same rule.
inline constexpr std::size_t kMaxFormationName = 32;

/// Checks a formation against the rules: a name of at most kMaxFormationName characters,
/// at least one slot, slot count == agent_count, no two slots closer than kMinSlotDistance
/// in frame B (checked only when the count is right: it is quadratic in the slots), and per slot
///  - 2D: d finite and > 0, alpha finite, z == 0 (a 2D agent has no altitude);
///  - 3D: d finite and >= 0 (d = 0: straight above or below VL1), alpha and z finite.
/// Returns one message per violation, each naming the slot ("slots[3].d = -1: must be
/// > 0"); empty when valid. `where` prefixes each message (a key path).
std::vector<std::string> ValidateFormation(const Formation& formation, int agent_count,
                                           const std::string& where = "formation",
                                           AgentModel model = AgentModel::k2D);

}  // namespace swarm

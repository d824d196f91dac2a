#pragma once
// The rules a scenario must satisfy beyond its values one by one: guidance the agents can
// follow, a robust term that bounds its disturbance, and a surveillance run derived from
// the planner (chapter IV). No YAML here: the loader reads the values, these rules judge
// them, and the loader points each violation at the line of the key it names.

#include <optional>
#include <string>
#include <vector>

#include "config/scenario/scenario.h"

namespace swarm {

/// One broken rule. `key` is the key path it is about (e.g. "controller.limits.v_max");
/// when `names_value` the loader writes "KEY = VALUE: RULE" with the value as the file
/// gives it, otherwise `rule` is the whole message.
struct RuleViolation {
  std::string key;
  std::string rule;
  bool names_value = true;
};

/// The robust redesign's guarantee (V' <= -chi^T Q chi outside the layer, eq. 3.12) holds only
/// if rho bounds the disturbance (the model's channels: [omega, u] in 2D, [omega, tau, u] in
/// 3D): a smaller rho is a configuration error.
std::optional<RuleViolation> CheckRobustBound(const Scenario& scenario);

/// Guidance the agents cannot follow under their speed limit: a slot at distance d moves
/// at up to |v_VS| + d |Omega| (+ the climb in 3D), math.md section 2.
std::optional<RuleViolation> CheckGuidanceFeasible(const Scenario& scenario);

/// What a surveillance section says, read value by value (the rest of
/// Scenario::surveillance: target, uav band, sensor, frame_rate).
struct SurveillanceRequest {
  std::optional<double> radius;   ///< surveillance.radius; default (l_min + l_max) / 2
  std::optional<double> alpha_1;  ///< first slot angle
  std::optional<int> count;       ///< an explicit UAV count; nullopt: the planner's N*
  int spares = 0;                 ///< `plan+K`: the planner's N* and K spares
  std::optional<bool> half;       ///< spacing pi / N (case II) instead of 2 pi / N
  double frame_angle = 0.0;
  std::optional<int> agent_count;  ///< a process's -n
  bool agents_listed = false;      ///< the file lists the agents' initial states itself
};

/// Plans the run (eq. 4.10-4.17) and derives from it the leaders, the formation, the speed
/// band as input limits and, unless listed, the agents' initial states on their slots.
/// `scenario->surveillance` holds the values read; on violations nothing else is set.
std::vector<RuleViolation> DeriveSurveillance(const SurveillanceRequest& request,
                                              Scenario* scenario);

}  // namespace swarm

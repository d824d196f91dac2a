#include "config/scenario/scenario_rules.h"

#include <algorithm>
#include <cmath>

#include "agent/control/geometry.h"
#include "agent/control/number_text.h"
#include "coordinator/plan/surveillance_planner.h"

namespace swarm {

std::optional<RuleViolation> CheckRobustBound(const Scenario& sc) {
  const bool three_d = sc.model == AgentModel::k3D;
  const bool enabled = three_d ? sc.controller_3d.robust.enabled : sc.controller.robust.enabled;
  const double rho = three_d ? sc.controller_3d.robust.rho : sc.controller.robust.rho;
  if (!enabled || rho >= sc.disturbance.NormBound()) return std::nullopt;
  return RuleViolation{"controller.robust.rho",
                       "must be >= the disturbance bound " +
                           NumberText(sc.disturbance.NormBound()) +
                           (three_d ? " (|[delta_omega, delta_tau, delta_u]| <= sqrt(omega bound^2 "
                                      "+ tau bound^2 + u bound^2))"
                                    : " (|[delta_omega, delta_u]| <= sqrt(omega bound^2 + u "
                                      "bound^2))")};
}

std::optional<RuleViolation> CheckGuidanceFeasible(const Scenario& sc) {
  const double v_max =
      sc.model == AgentModel::k3D ? sc.controller_3d.limits.v_max : sc.controller.limits.v_max;
  if (!std::isfinite(v_max) || sc.formation.slots.empty()) return std::nullopt;
  double d_max = 0.0;
  for (const Slot& s : sc.formation.slots) d_max = std::max(d_max, s.d);
  for (const auto& r : sc.reshapes) {
    for (const Slot& s : r.formation.slots) d_max = std::max(d_max, s.d);
  }
  const VirtualStructureParams& p = sc.leader;
  double omega_max = 0.0;
  if (p.frame_mode == FrameMode::kRate) {
    omega_max = std::abs(p.frame_rate.offset) + std::abs(p.frame_rate.amplitude);
  } else if (p.frame_mode == FrameMode::kFollowPath) {
    omega_max = std::abs(p.path_rate.offset) + std::abs(p.path_rate.amplitude);
  } else {
    omega_max = (std::abs(sc.leader_initial.speed) + p.vl2_speed) / p.vl2_distance;
  }
  // |v_VS(t)| <= |v_VS(0)| + |offset| T + (2 |amplitude| / frequency, or |amplitude| T).
  const Sinusoid& a = p.speed_rate;
  const double swing = a.frequency != 0.0 ? 2.0 * std::abs(a.amplitude) / std::abs(a.frequency)
                                          : std::abs(a.amplitude) * sc.duration;
  const double speed_max =
      std::abs(sc.leader_initial.speed) + std::abs(a.offset) * sc.duration + swing;
  // 3D: the climb adds at most |offset| + |amplitude| (an upper bound of the norm).
  const double climb_max = std::abs(p.climb_rate.offset) + std::abs(p.climb_rate.amplitude);
  const double needed = speed_max + d_max * omega_max + climb_max;
  if (needed <= v_max) return std::nullopt;
  return RuleViolation{
      "controller.limits.v_max",
      "infeasible guidance: the slots need up to " + std::to_string(needed) + " m/s (|v_VS| " +
          std::to_string(speed_max) + " + d " + std::to_string(d_max) + " m x |Omega| " +
          std::to_string(omega_max) + " rad/s" +
          (climb_max > 0.0 ? " + |climb| " + std::to_string(climb_max) + " m/s" : std::string()) +
          ")"};
}

std::vector<RuleViolation> DeriveSurveillance(const SurveillanceRequest& rq, Scenario* sc) {
  SurveillanceSetup& s = sc->surveillance;
  // The setup's inputs with the requested circle (the setup's own is derived below).
  SurveillanceInputs in = SurveillanceInputsOf(s);
  in.radius = rq.radius;
  in.alpha_1 = rq.alpha_1;
  std::vector<RuleViolation> broken;
  for (const std::string& e : ValidateSurveillanceInputs(in, "surveillance")) {
    broken.push_back({"surveillance", e, false});
  }
  if (!broken.empty()) return broken;
  const SurveillancePlanResult result = PlanSurveillance(in);
  s.planned_case = result.surveillance_case;
  s.radius = rq.radius.value_or((s.sensor.l_min + s.sensor.l_max) / 2.0);
  if (result.plan) {
    s.n_star = result.plan->n_star;
    s.n_naive = result.plan->n_naive;
    s.theta_rate_min = result.plan->theta_rate_min;
    s.theta_rate_max = result.plan->theta_rate_max;
    s.radius = result.plan->radius;
  }
  if (!rq.count && !result.plan) {
    std::string why = "surveillance.count = plan: no plan for these inputs: " + result.error;
    for (const std::string& r : result.remedies) why += "; " + r;
    return {{"surveillance.count",
             why + " (or give an explicit count and spacing to run with gaps)", false}};
  }
  s.alpha_1 = rq.alpha_1;
  s.frame_angle = rq.frame_angle;
  s.count_from_plan = !rq.count;
  s.spares = rq.count ? 0 : rq.spares;
  const int n = rq.count.value_or(s.n_star + s.spares);
  s.half_circle =
      rq.half.value_or(result.plan && result.plan->surveillance_case == SurveillanceCase::kCaseII);
  if (rq.agent_count && *rq.agent_count != n) {
    return {{"surveillance",
             "surveillance: the run has " + std::to_string(n) + " UAVs (" +
                 (rq.count   ? "surveillance.count"
                  : s.spares ? "the planner's N* and spares"
                             : "the planner's N*") +
                 "), but " + std::to_string(*rq.agent_count) + " were asked for (-n)",
             false}};
  }
  // A planned formation flies the plan's Theta' range: outside it the speeds may still
  // fit, but N* no longer covers (case II with Theta' < 0 sees nothing, Fig. 17). An
  // explicit count is the way to fly a counter-example on purpose.
  if (!rq.count &&
      (s.frame_rate < s.theta_rate_min - 1e-12 || s.frame_rate > s.theta_rate_max + 1e-12)) {
    return {{"surveillance.frame_rate",
             "must lie in the plan's range [" + NumberText(s.theta_rate_min) + ", " +
                 NumberText(s.theta_rate_max) + "] rad/s (case " +
                 SurveillanceCaseName(s.planned_case) + ", N* = " + std::to_string(s.n_star) +
                 "), or give an explicit count"}};
  }
  // Every slot's speed, |v_t h(th_t) + w hp(.)| in [|v_t - |w||, v_t + |w|] (eq. 4.9),
  // must be flyable: this is the infeasible-guidance rule of the planar runs.
  const double w = std::abs(s.frame_rate) * s.radius;
  const double need_lo = std::abs(s.target.speed - w);
  const double need_hi = s.target.speed + w;
  // In the band no constant Theta' keeps every slot above V_min (that is what the band
  // is); an explicit count there flies it anyway (the beyond-the-paper option: slots
  // slower than V_min are left and rejoined, with gaps), so only V_max is a hard rule.
  const bool band_run = result.surveillance_case == SurveillanceCase::kBand && rq.count;
  if ((!band_run && need_lo < s.v_min - 1e-12) || need_hi > s.v_max + 1e-12) {
    return {{"surveillance.frame_rate", "infeasible: the slots need speeds in [" +
                                            NumberText(need_lo) + ", " + NumberText(need_hi) +
                                            "] m/s, outside the UAVs' [" + NumberText(s.v_min) +
                                            ", " + NumberText(s.v_max) + "]"}};
  }
  // The UAVs' band is the controller's speed limit (UAVs cannot stop or reverse).
  InputLimits& lim = sc->controller.limits;
  if (std::isfinite(lim.v_min) || std::isfinite(lim.v_max)) {
    return {{"controller.limits",
             "controller.limits.v_min/v_max: not allowed in a surveillance scenario "
             "(surveillance.uav sets them)",
             false}};
  }

  sc->leader = SurveillanceLeaderParams(s);
  sc->leader_initial = SurveillanceLeaderStart(s, rq.frame_angle);
  const SurveillanceCase spacing_case =
      s.half_circle ? SurveillanceCase::kCaseII : SurveillanceCase::kCaseI;
  const double first = rq.alpha_1.value_or(s.half_circle ? kPi / 4.0 : 0.0);
  sc->formation.name = "surveillance" + std::to_string(n);
  sc->formation.slots.clear();
  for (double a : SurveillanceSlotAngles(spacing_case, n, first)) {
    sc->formation.slots.push_back(Slot{s.radius, a});
  }
  lim.v_min = s.v_min;
  lim.v_max = s.v_max;
  if (!rq.agents_listed) {
    for (const Slot& slot : sc->formation.slots) {
      const SlotMotion mo = MotionOnSlot(s.target.position, s.target.heading, s.target.speed,
                                         rq.frame_angle, slot.alpha, s.radius, s.frame_rate);
      // In the band a slot may ask for less than V_min: the UAV starts there at V_min.
      sc->agents.push_back(UnicycleState{mo.position.x(), mo.position.y(), mo.heading,
                                         std::clamp(mo.speed, s.v_min, s.v_max)});
    }
  }
  return {};
}

}  // namespace swarm

#include "sim/runner/surveillance_flight.h"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "config/scenario/scenario_rules.h"
#include "sim/record/surveillance_tally.h"
#include "sim/runner/simulation.h"

namespace swarm {

BandFlightTally FlySurveillance(const Scenario& scenario) {
  if (!scenario.surveillance.enabled) {
    throw std::invalid_argument("FlySurveillance: " + scenario.name +
                                " is not a surveillance scenario");
  }
  Simulation sim(scenario);
  // The recorder's tally of a lockstep run (RunRecorder: one coverage tick per step, no
  // detection hold), fed what it is fed: each agent's speed and detection per tick.
  SurveillanceTally tally(scenario.surveillance, static_cast<int>(scenario.AgentCount()),
                          scenario.dt);
  Simulation::TickObserver observer;
  observer.on_agent = [&](const AgentSample& a) {
    tally.ObserveAgent(a.id, sim.time(), a.state.v, a.detected);
  };
  while (!sim.done()) {
    tally.BeginTick(sim.time());
    sim.Tick(observer);
    tally.EndTick();
  }
  BandFlightTally flown;
  flown.coverage = tally.coverage().CoverageFraction();
  flown.longest_gap_s = tally.coverage().LongestGapS();
  flown.min_speed = tally.min_speed();
  flown.max_speed = tally.max_speed();
  for (long ticks : tally.speed_breach_ticks()) flown.speed_breach_ticks += ticks;
  return flown;
}

Scenario WithBandFormation(const Scenario& scenario, const BandFormation& formation) {
  if (!scenario.surveillance.enabled) {
    throw std::invalid_argument("WithBandFormation: " + scenario.name +
                                " is not a surveillance scenario");
  }
  Scenario sc = scenario;
  // What DeriveSurveillance sets from the surveillance section, cleared to be set again.
  sc.agents.clear();
  sc.formation = Formation{};
  sc.controller.limits.v_min = -std::numeric_limits<double>::infinity();
  sc.controller.limits.v_max = std::numeric_limits<double>::infinity();
  sc.surveillance.frame_rate = formation.theta_rate;
  SurveillanceRequest request;
  request.radius = scenario.surveillance.radius;
  request.alpha_1 = scenario.surveillance.alpha_1;
  request.count = formation.n;
  request.half = formation.half_circle;
  request.frame_angle = scenario.surveillance.frame_angle;
  const std::vector<RuleViolation> broken = DeriveSurveillance(request, &sc);
  if (!broken.empty()) {
    std::string why;
    for (const RuleViolation& v : broken) why += (why.empty() ? "" : "; ") + v.rule;
    throw std::invalid_argument("WithBandFormation: " + why);
  }
  return sc;
}

BandFlight BandFlightOver(const Scenario& scenario) {
  return [scenario](const BandFormation& formation) {
    return FlySurveillance(WithBandFormation(scenario, formation));
  };
}

Scenario SurveillanceScenarioOf(const SurveillanceInputs& inputs,
                                const FlightConditions& conditions) {
  const auto errors = ValidateSurveillanceInputs(inputs);
  if (!errors.empty()) throw InvalidSurveillanceInputs(errors);
  for (double value : {conditions.dt, conditions.duration}) {
    if (!std::isfinite(value) || value <= 0.0) {
      throw std::invalid_argument("SurveillanceScenarioOf: dt and duration must be finite and > 0");
    }
  }
  Scenario sc;
  sc.name = "surveillance-flight";
  sc.dt = conditions.dt;
  sc.duration = conditions.duration;
  SurveillanceSetup& s = sc.surveillance;
  s.enabled = true;
  s.target.speed = inputs.v_target;
  s.target.turn_rate = conditions.target_turn_rate;
  s.sensor.gamma = inputs.gamma;
  s.sensor.l_min = inputs.l_min;
  s.sensor.l_max = inputs.l_max;
  s.v_min = inputs.v_min;
  s.v_max = inputs.v_max;
  s.radius = inputs.radius.value_or(0.5 * (inputs.l_min + inputs.l_max));
  s.alpha_1 = inputs.alpha_1;
  return WithBandFormation(sc,
                           BandFormation{1, false, (inputs.v_max - inputs.v_target) / s.radius});
}

}  // namespace swarm

#pragma once
// Surveillance runs flown in process for the planner: the band advice as flown
// (coordinator/plan/surveillance_planner.h AdviseBandAsFlown, docs/math.md section 6.7).
//
// A flight is the in-process Simulation of a surveillance scenario (the agents' own
// AgentCore and control law, the leader's virtual structure on the target), tallied tick
// by tick by the recorder's SurveillanceTally: what swarm-sim writes into summary.json as
// "surveillance", without any file. Another count, spacing or Theta' is the same scenario
// derived again by the loader's rules (DeriveSurveillance), so a flight of a BandFormation
// is what the scenario file with that count, spacing and frame_rate flies.

#include "config/scenario/scenario.h"
#include "coordinator/plan/surveillance_planner.h"

namespace swarm {

/// Runs the whole of a surveillance scenario in process and tallies it (coverage at dt
/// per tick, longest gap, speeds; the recorder's rules for a lockstep run). Throws
/// std::invalid_argument when the scenario is not a surveillance one.
BandFlightTally FlySurveillance(const Scenario& scenario);

/// `scenario` (a surveillance scenario) with `formation`'s count, spacing and Theta',
/// derived again as the loader does (DeriveSurveillance): target, UAVs, sensor, radius,
/// alpha_1, frame angle, controller, dt and duration kept; the agents start on their new
/// slots. Throws std::invalid_argument with the rule's message when the rules refuse it
/// (e.g. a Theta' whose slots would need more than V_max).
Scenario WithBandFormation(const Scenario& scenario, const BandFormation& formation);

/// The planner's flight over `scenario`: FlySurveillance(WithBandFormation(scenario, f)).
/// Keeps a copy of the scenario.
BandFlight BandFlightOver(const Scenario& scenario);

/// How a flight for bare planner inputs flies: the target's turn rate, the step and the
/// run's length. The defaults are the chapter IV runs' dt and duration with a target on a
/// straight line.
struct FlightConditions {
  Sinusoid target_turn_rate;  ///< omega_t(t), rad/s
  double dt = 0.01;           ///< s
  double duration = 60.0;     ///< s
};

/// A surveillance scenario for planner inputs alone (to derive formations from with
/// WithBandFormation): the target at the origin heading along x at v_t, turning as
/// `conditions` say, the default controller, frame angle 0; its formation is one UAV at
/// the largest Theta' under V_max, (V_max - v_t)/d. Throws InvalidSurveillanceInputs for
/// inputs the planner refuses, std::invalid_argument for a dt or duration that is not
/// finite and > 0 or inputs for which the rules refuse that formation (v_t >= V_max).
Scenario SurveillanceScenarioOf(const SurveillanceInputs& inputs,
                                const FlightConditions& conditions = {});

}  // namespace swarm

#pragma once
// swarm-coordinator plan-surveillance: chapter IV's planner from the command line. Parses
// the options as numbers (each bad one named), validates them, plans, and prints the case,
// N*, the slots and the Theta' range (or, with no plan, why and what would make one, and
// for the band what can be done), as text or JSON; --verify adds the exact coverage
// search. For the band, what can be done is flown: each candidate formation is run in
// process with the agents' own control law (sim/runner/surveillance_flight.h), for a
// target on a straight line or, with --scenario, as the scenario file flies it. No DDS:
// computed locally.

#include <ostream>
#include <string>

namespace swarm {

/// The options as given (text, so a non-number is reported naming its option).
struct PlanSurveillanceArgs {
  std::string v_min, v_max, gamma, v_target, range, radius, alpha_1;
  /// A surveillance scenario file: the inputs from its surveillance section (instead of
  /// the options above), and the band flown with its target, controller, dt and duration.
  std::string scenario;
  /// The coverage the band advice searches an N for (in (0, 1]; default 0.99).
  std::string coverage_goal;
  bool json = false;
  bool verify = false;
};

/// Runs the command: the report on `out`, errors on `err`. Returns the exit status: 0 a
/// plan, 1 no plan (infeasible inputs; the remedies on `err`), 2 bad arguments.
int PlanSurveillanceCommand(const PlanSurveillanceArgs& args, std::ostream& out, std::ostream& err);

}  // namespace swarm

#pragma once
// A surveillance run (chapter IV): the formation's VL1 is a moving ground target, the
// agents are UAVs on a circle about it with a sensor each, and what counts is whether the
// target is seen. This is the scenario-level description (built by the loader from the
// planner, coordinator/plan/surveillance_planner.h); the per-tick tally of a run is
// sim/record/surveillance_tally.h.

#include <optional>
#include <string>
#include <vector>

#include "agent/control/sensor_footprint.h"
#include "coordinator/plan/surveillance_planner.h"
#include "leader/structure/virtual_structure.h"

namespace swarm {

/// The ground target: a unicycle at constant speed with a scripted turn rate.
struct GroundTarget {
  Eigen::Vector2d position = Eigen::Vector2d::Zero();  ///< m
  double heading = 0.0;                                ///< th_t(0), rad
  double speed = 0.0;                                  ///< v_t, m/s, >= 0
  Sinusoid turn_rate;                                  ///< omega_t(t), rad/s
};

struct SurveillanceSetup {
  bool enabled = false;
  GroundTarget target;
  SensorParams sensor;
  double v_min = 0.0;  ///< the UAVs' speed band, m/s
  double v_max = 0.0;
  double radius = 0.0;      ///< d of every slot, m
  double frame_rate = 0.0;  ///< Theta', rad/s
  /// What the planner said for these inputs (case, N*, Theta' range), for the record.
  SurveillanceCase planned_case = SurveillanceCase::kCaseI;
  int n_star = 0;
  int n_naive = 0;
  double theta_rate_min = 0.0;
  double theta_rate_max = 0.0;
  bool count_from_plan = true;  ///< the agent count is the planner's N* (+ spares)
  int spares = 0;               ///< `count: plan+K`: K UAVs beyond N*
  bool half_circle = false;     ///< slots spaced pi/N (case II), else 2 pi/N
  /// As given (surveillance.alpha_1, .frame_angle), so that the run can be derived again
  /// with another count, spacing or Theta' (sim/runner/surveillance_flight.h).
  std::optional<double> alpha_1;  ///< first slot angle; nullopt: the spacing's default
  double frame_angle = 0.0;       ///< Theta at t = 0, rad
};

/// The virtual structure that carries VL1 along the target's track: path = the target's
/// unicycle (psi' = omega_t), speed v_t, frame turning at Theta' (math.md section 2,
/// decoupled form), VL2 at the circle's radius. The leader process and swarm-target
/// integrate exactly this, so a lockstep run reproduces swarm-sim.
VirtualStructureParams SurveillanceLeaderParams(const SurveillanceSetup& s);
/// What the planner is told about a surveillance scenario: its speed band, sensor,
/// target speed, radius and alpha_1.
SurveillanceInputs SurveillanceInputsOf(const SurveillanceSetup& setup);
VirtualStructureState SurveillanceLeaderStart(const SurveillanceSetup& s, double frame_angle);

}  // namespace swarm

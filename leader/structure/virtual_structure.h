#pragma once
// The virtual structure (VS) that carries the formation frame B, and the two virtual
// leaders it defines (eq. 3.13-3.17, decoupled form of docs/math.md section 2):
//
//   r_VS' = v_VS h(psi)      psi' = path rate      v_VS' = speed rate
//   Theta_B' = Omega         (frame angle, independent of the path heading psi)
//   VL1 = r_VS,  VL2 = r_VS + d_v h(Theta_B)
//   r_v1'' = v_VS' h(psi) + v_VS psi' hp(psi)
//   r_v2'  = r_v1' + d_v Omega hp(Theta_B)
//   r_v2'' = r_v1'' + d_v Omega' hp(Theta_B) - d_v Omega^2 h(Theta_B)
//
// Three ways to drive the frame angle:
//  - kFollowPath: Theta_B = psi (the paper's eq. 3.14, where Omega = 0 means a line);
//  - kRate: Omega is a given function of time (Fig. 8 with 0, Fig. 9 with 0.1 rad/s);
//  - kVl2Speed: VL2 keeps a constant speed at distance d_v from VL1 (the chapter II run,
//    eq. 2.17), which fixes Omega = (-v1 s + sqrt(v1^2 s^2 + v2^2 - v1^2))/d_v,
//    s = sin(psi - Theta_B).
//
// 3D runs (docs/math.md section 3, z up): the VS also has an altitude z_VS with
// z_VS' = climb rate (a function of time). Both leaders fly at z_VS, so frame B only yaws
// and the horizontal motion above is unchanged; VL1 = (r_VS, z_VS), VL2 = (r_VS + d_v
// h(Theta_B), z_VS). In 2D runs the altitude stays 0.

#include <Eigen/Core>
#include <optional>

#include "agent/control/formation_controller3d.h"
#include "agent/control/virtual_leaders.h"

namespace swarm {

/// f(t) = offset + amplitude sin(frequency t + phase); a constant has amplitude 0.
struct Sinusoid {
  double offset = 0.0;
  double amplitude = 0.0;
  double frequency = 0.0;  ///< rad/s
  double phase = 0.0;      ///< rad

  double Value(double t) const;
  double Derivative(double t) const;
  double SecondDerivative(double t) const;
  static Sinusoid Constant(double value) { return {value, 0.0, 0.0, 0.0}; }
};

enum class FrameMode { kFollowPath, kRate, kVl2Speed };

struct VirtualStructureParams {
  double vl2_distance = 10.0;  ///< d_v, m (> 0)
  Sinusoid path_rate;          ///< psi'(t), rad/s
  Sinusoid speed_rate;         ///< v_VS'(t), m/s^2
  FrameMode frame_mode = FrameMode::kFollowPath;
  Sinusoid frame_rate;     ///< Omega(t) for kRate, rad/s
  double vl2_speed = 0.0;  ///< for kVl2Speed, m/s (> |v_VS| at all times)
  Sinusoid climb_rate;     ///< z_VS'(t), m/s (3D runs; 0 in 2D)
};

/// The integrated part of the VS: position, path heading, speed, frame angle, time.
struct VirtualStructureState {
  double t = 0.0;
  Eigen::Vector2d position = Eigen::Vector2d::Zero();  ///< r_VS = VL1, m
  double path_heading = 0.0;                           ///< psi, rad
  double speed = 0.0;                                  ///< v_VS, m/s
  double frame_angle = 0.0;                            ///< Theta_B, rad
  double altitude = 0.0;                               ///< z_VS, m (both leaders)
};

/// Everything a VirtualStructure is: its parameters (which SetGuidance replaces), its
/// integrated state and the instants its input profiles are measured from. A structure made
/// from the FullState of another continues bit for bit as that one would (the leader's
/// checkpoint, leader/checkpoint/).
struct VirtualStructureFullState {
  VirtualStructureParams params;
  VirtualStructureState state;
  double profile_origin = 0.0;  ///< s: path, speed and frame rate profiles start here
  double climb_origin = 0.0;    ///< s: the climb profile starts here (never re-based)
};

/// The leaders' common vertical motion: z_VS and its first two derivatives.
struct VerticalKinematics {
  double z = 0.0;        ///< m
  double z_dot = 0.0;    ///< m/s
  double z_ddot = 0.0;   ///< m/s^2
  double z_dddot = 0.0;  ///< m/s^3
};

/// Everything the leader publishes for one tick.
struct LeaderSnapshot {
  VirtualStructureState vs;
  VirtualLeaders leaders;
  double frame_rate = 0.0;      ///< Omega, rad/s
  double frame_accel = 0.0;     ///< Omega', rad/s^2
  VerticalKinematics vertical;  ///< both leaders' altitude, climb rate and its derivatives
  // The structure's rates one order further than the leaders' accelerations need: a
  // realtime agent predicts the leaders between samples with them (leader_prediction.h).
  double path_rate = 0.0;    ///< psi', rad/s
  double path_accel = 0.0;   ///< psi'', rad/s^2
  double speed_rate = 0.0;   ///< v_VS', m/s^2
  double speed_accel = 0.0;  ///< v_VS'', m/s^3
  double frame_jerk = 0.0;   ///< Omega'', rad/s^3
};

/// The 3D leaders of a snapshot: the horizontal kinematics of `leaders` with the common
/// vertical motion as the z components.
VirtualLeaders3D Leaders3DFromSnapshot(const LeaderSnapshot& snapshot);

class VirtualStructure {
 public:
  /// Throws std::invalid_argument for parameters that cannot define the motion
  /// (d_v <= 0, kVl2Speed with vl2_speed <= |v_VS(0)|, non-finite values).
  VirtualStructure(const VirtualStructureParams& params, const VirtualStructureState& initial);

  /// Continues a structure from its full state (no re-basing, no frame reset). Throws
  /// std::invalid_argument for what the constructor refuses, and for profile origins that
  /// are not finite or lie after the state's time.
  explicit VirtualStructure(const VirtualStructureFullState& full);

  const VirtualStructureState& state() const { return state_; }
  VirtualStructureFullState FullState() const {
    return {params_, state_, profile_origin_, climb_origin_};
  }
  const VirtualStructureParams& params() const { return params_; }

  /// Leaders' position, velocity and acceleration at the current state.
  LeaderSnapshot Snapshot() const;

  /// Advances the VS by dt with one classical RK4 step (inputs are functions of time; the
  /// altitude, whose rate depends on time only, is integrated apart with the same stages).
  /// Throws std::runtime_error if kVl2Speed becomes infeasible (v2 < |v1|).
  void Step(double dt);

  /// Replaces the guidance from now on: path rate, speed rate and frame rate profiles
  /// are re-based so that their time argument starts at the current time.
  void SetGuidance(const Sinusoid& path_rate, const Sinusoid& speed_rate, FrameMode mode,
                   const Sinusoid& frame_rate);

  /// Puts the path part of the VS (r_VS, psi, v_VS) where an external source says it is:
  /// the surveillance leader rides the ground target this way. The frame angle and time
  /// are left alone. Throws std::invalid_argument if a value is not finite.
  void SetPathState(const Eigen::Vector2d& position, double path_heading, double speed);

  /// SetPathState with the source's own turn rate: from now on psi' = turn_rate +
  /// turn_accel (t - now) instead of the path-rate profile, until the next call. A
  /// realtime surveillance leader rides the target's reported motion this way, so that
  /// VL1's acceleration (v psi' hp(psi)) is the target's, not the scenario's script
  /// evaluated on a clock the target process does not share. Throws
  /// std::invalid_argument if a value is not finite.
  void RidePath(const Eigen::Vector2d& position, double path_heading, double speed,
                double turn_rate, double turn_accel);

  /// Sets the VS speed v_VS now (a step in the leaders' velocity, which the agents' law
  /// absorbs like any error). Throws std::invalid_argument if not finite or, in kVl2Speed,
  /// not below vl2_speed.
  void SetSpeed(double speed);

 private:
  struct Rates {
    double psi_dot, speed_dot, omega;
  };
  Rates RatesAt(const VirtualStructureState& s) const;
  VerticalKinematics VerticalAt(const VirtualStructureState& s) const;
  double FrameAccel(const VirtualStructureState& s, const Rates& rates) const;
  double FrameJerk(const VirtualStructureState& s, const Rates& rates, double frame_accel) const;
  static void Validate(const VirtualStructureParams& params, const VirtualStructureState& state);

  VirtualStructureParams params_;
  VirtualStructureState state_;
  double profile_origin_ = 0.0;  ///< time at which the current profiles start
  double climb_origin_ = 0.0;    ///< time at which the climb profile starts (not re-based)
  /// RidePath's turn rate: psi'(t) = rate + accel (t - since), replacing params_.path_rate.
  struct RiddenTurn {
    double rate = 0.0;
    double accel = 0.0;
    double since = 0.0;
  };
  std::optional<RiddenTurn> ridden_turn_;
  double PathRate(double t) const;
  double PathAccel(double t) const;
};

/// The chapter II run (Table I, docs/math.md section 7): VL1 a unicycle at speed 1 from
/// (-10, -20) heading north with psi' = -0.2 sin(t/10); VL2 at d_v = 10 keeping speed 2.
VirtualStructureParams ChapterTwoLeaderParams();
VirtualStructureState ChapterTwoLeaderStart();

}  // namespace swarm

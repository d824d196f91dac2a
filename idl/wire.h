#pragma once
// Conversions between the IDL samples (swarm.idl) and the library types, and the
// validation every sample read from the wire gets before it reaches a control law: the
// stream samples are converted here, and every request is validated here before its
// handler (coordinator, leader) reads its few plain fields.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "agent/control/agent_core.h"
#include "agent/control/leader_prediction.h"
#include "agent/control/virtual_leaders.h"
#include "coordinator/plan/formation.h"
#include "coordinator/plan/slot_assignment.h"
#include "leader/structure/virtual_structure.h"
#include "swarm.h"

namespace swarm::wire {

// LeaderState -------------------------------------------------------------------------

/// 2D and 3D runs alike: the z components of the leaders' p, v, a carry the common
/// vertical motion (snapshot.vertical; 0 in 2D runs), which 2D agents ignore.
swarm_LeaderState LeaderStateToWire(const LeaderSnapshot& snapshot, std::uint64_t tick, double t,
                                    std::uint32_t epoch, std::uint8_t run_clock, bool stop,
                                    std::int64_t stamp_ns);
/// Bounds of a leader sample's time and tick (ValidateLeaderState): far beyond any run.
inline constexpr double kMaxRunTimeS = 3.2e7;                     // a year
inline constexpr std::uint64_t kMaxTick = 1'000'000'000'000'000;  // 1e15
/// Why the sample is unusable (non-finite field, t or tick beyond the bounds, unknown
/// clock), or nullopt.
std::optional<std::string> ValidateLeaderState(const swarm_LeaderState& s);
VirtualLeaders LeadersFromWire(const swarm_LeaderState& s);
/// The leaders with their z components, for 3D agents.
VirtualLeaders3D Leaders3DFromWire(const swarm_LeaderState& s);
/// The sample's leaders with the structure's state and rates: what a realtime agent
/// predicts the leaders from, between samples (PredictLeaders).
LeaderMotion LeaderMotionFromWire(const swarm_LeaderState& s);
/// The snapshot part the recorder writes (positions, frame angle, path heading, speed).
LeaderSnapshot SnapshotFromWire(const swarm_LeaderState& s);

// FormationSlot -----------------------------------------------------------------------

/// slot_b = SlotVector3D(slot) = (d cos alpha, d sin alpha, z) for every slot, so a 3D
/// agent tracks the same vector as swarm-sim.
swarm_FormationSlot SlotToWire(std::uint32_t agent_id, std::uint32_t epoch,
                               const std::string& formation, const Slot& slot);
/// Checks that the key is `own_id` and finiteness; 2D: d > 0 and alpha finite; 3D: slot_b
/// finite, d >= 0 and alpha finite.
std::optional<std::string> ValidateSlot(const swarm_FormationSlot& s, std::uint32_t own_id,
                                        AgentModel model = AgentModel::k2D);
SlotAssignment SlotFromWire(const swarm_FormationSlot& s);

// AgentState --------------------------------------------------------------------------

/// A 2D agent's report (report.model): z, phi, tau and e[] stay 0. A 3D agent's: p[3],
/// theta, phi, v, omega, tau, u, e[3] = E, pos_err = |E|, mode = ControlMode3D; e_l =
/// |E_xy| and e_theta = E_z (for status tables).
swarm_AgentState AgentStateToWire(std::uint32_t agent_id, std::uint64_t tick, double t,
                                  const AgentTickReport& report);
/// Checks finiteness, the id range 1..agent_count and the mode value (ControlMode for 2D,
/// ControlMode3D for 3D runs).
std::optional<std::string> ValidateAgentState(const swarm_AgentState& s, std::uint32_t agent_count,
                                              AgentModel model = AgentModel::k2D);
/// The sample as the recorder and monitor use it: the agent core's report it carries (one
/// row type end to end, for either model) and when.
struct AgentObservation {
  std::uint64_t tick = 0;
  double t = 0.0;
  /// 2D: state, control, detected; 3D: state_3d, control_3d, and the status table's
  /// |E_xy| / E_z in control.errors.e_l / e_theta with pos_err in control.pos_err.
  AgentTickReport report;
};
/// Requires a sample that passed ValidateAgentState for the same model.
AgentObservation AgentStateFromWire(const swarm_AgentState& s, AgentModel model = AgentModel::k2D);

// TargetState -------------------------------------------------------------------------

/// The ground target as the path of a virtual structure (VL1 = the target).
struct TargetObservation {
  std::uint64_t tick = 0;
  double t = 0.0;
  Eigen::Vector2d position = Eigen::Vector2d::Zero();
  double heading = 0.0;
  double speed = 0.0;
  double omega = 0.0;
  double omega_dot = 0.0;
  std::int64_t stamp_ns = 0;
};
/// Plausibility bounds of a target sample (ValidateTargetState).
inline constexpr double kMaxTargetSpeed = 1000.0;      ///< m/s
inline constexpr double kMaxTargetTurnRate = 100.0;    ///< rad/s
inline constexpr double kMaxTargetTurnAccel = 1000.0;  ///< rad/s^2
swarm_TargetState TargetStateToWire(const TargetObservation& o);
/// Why the sample is unusable (non-finite, or beyond the plausibility bounds), or nullopt.
std::optional<std::string> ValidateTargetState(const swarm_TargetState& s);
TargetObservation TargetStateFromWire(const swarm_TargetState& s);
/// The target `tau` seconds later at constant speed, turning at omega + omega_dot s (the
/// exact arc when omega_dot = 0). Requires |tau| small enough that stamp_ns stays in range.
TargetObservation ExtrapolateTarget(const TargetObservation& o, double tau);

// Requests (idl/requests.h carries them; these are their contents) ---------------------

/// A reshape as the CLI resolves it and the coordinator carries it out.
struct ReshapeCommand {
  Formation formation;
  std::int64_t at_tick = -1;  ///< lockstep: the leader tick it lands on; -1: the next tick
  /// Who takes which slot (reshape --assign); nullopt: the scenario's `assignment`.
  std::optional<AssignmentPolicy> assignment;
};

/// A ReshapeRequest sample and the slot buffer its `slots` points into: write `sample`
/// while this lives. Not copyable (a copy would point into the original's buffer);
/// moving keeps the buffer. The header is left 0 for RequestClient::Send.
struct ReshapeWire {
  /// Throws std::length_error for a formation name longer than kMaxFormationName.
  explicit ReshapeWire(const ReshapeCommand& command);
  ReshapeWire(const ReshapeWire&) = delete;
  ReshapeWire& operator=(const ReshapeWire&) = delete;
  ReshapeWire(ReshapeWire&&) = default;
  ReshapeWire& operator=(ReshapeWire&&) = default;

  std::vector<swarm_SlotSpec> slots;
  swarm_ReshapeRequest sample{};
};

/// Why a received reshape cannot be carried out in a run of `agent_count` agents of
/// `model`, or nullopt: at_tick >= -1, a known assignment (RESHAPE_ASSIGN_*), a non-empty
/// name, and the formation rules of
/// ValidateFormation (finite values, one slot per agent, ...), all messages joined by "; ".
std::optional<std::string> ValidateReshape(const swarm_ReshapeRequest& r, int agent_count,
                                           AgentModel model);
/// The request's contents (copied out of the reader's loan).
ReshapeCommand ReshapeFromWire(const swarm_ReshapeRequest& r);

/// Why a received epoch switch is malformed (epoch 0, at_tick < -1), or nullopt.
std::optional<std::string> ValidateEpochSwitch(const swarm_EpochSwitchRequest& r);

/// Bounds of a guide request.
inline constexpr double kMaxGuideSpeed = 1000.0;    ///< |v_VS|, m/s
inline constexpr double kMaxGuideTurnRate = 100.0;  ///< |Omega|, rad/s
/// Why (speed, omega) is no guidance (non-finite or beyond the bounds), or nullopt: what
/// the CLI checks before sending and the leader on receipt.
std::optional<std::string> ValidateGuide(double speed, double omega);

}  // namespace swarm::wire

#include "idl/wire.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "agent/control/geometry.h"
#include "agent/control/number_text.h"
#include "idl/dds.h"

namespace swarm::wire {
namespace {

void Put(double (&dst)[3], const Eigen::Vector2d& v, double z) {
  dst[0] = v.x();
  dst[1] = v.y();
  dst[2] = z;
}

Eigen::Vector2d Get(const double (&src)[3]) { return {src[0], src[1]}; }
Eigen::Vector3d Get3(const double (&src)[3]) { return {src[0], src[1], src[2]}; }

bool Finite(const double (&v)[3]) {
  return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]);
}

}  // namespace

swarm_LeaderState LeaderStateToWire(const LeaderSnapshot& snap, std::uint64_t tick, double t,
                                    std::uint32_t epoch, std::uint8_t run_clock, bool stop,
                                    std::int64_t stamp_ns) {
  swarm_LeaderState s{};
  s.tick = tick;
  s.t = t;
  s.epoch = epoch;
  s.run_clock = run_clock;
  s.stamp_ns = stamp_ns;
  const VerticalKinematics& z = snap.vertical;
  Put(s.vl1_p, snap.leaders.vl1.p, z.z);
  Put(s.vl1_v, snap.leaders.vl1.v, z.z_dot);
  Put(s.vl1_a, snap.leaders.vl1.a, z.z_ddot);
  Put(s.vl2_p, snap.leaders.vl2.p, z.z);
  Put(s.vl2_v, snap.leaders.vl2.v, z.z_dot);
  Put(s.vl2_a, snap.leaders.vl2.a, z.z_ddot);
  s.frame_angle = snap.vs.frame_angle;
  s.frame_rate = snap.frame_rate;
  s.frame_accel = snap.frame_accel;
  s.path_heading = snap.vs.path_heading;
  s.speed = snap.vs.speed;
  s.path_rate = snap.path_rate;
  s.path_accel = snap.path_accel;
  s.speed_rate = snap.speed_rate;
  s.speed_accel = snap.speed_accel;
  s.frame_jerk = snap.frame_jerk;
  s.climb_jerk = z.z_dddot;
  s.stop = stop;
  return s;
}

std::optional<std::string> ValidateLeaderState(const swarm_LeaderState& s) {
  if (!std::isfinite(s.t)) return "LeaderState.t is not finite";
  // Bounds no run comes near (a year of run time; a tick a microsecond for 30 years),
  // so that a hostile sample cannot overflow the arithmetic on t (ns) and on ticks.
  if (std::abs(s.t) > kMaxRunTimeS) {
    return "LeaderState.t = " + std::to_string(s.t) + " is beyond +-" +
           std::to_string(kMaxRunTimeS) + " s";
  }
  if (s.tick > kMaxTick) {
    return "LeaderState.tick = " + std::to_string(s.tick) + " is beyond " +
           std::to_string(kMaxTick);
  }
  if (!Finite(s.vl1_p) || !Finite(s.vl1_v) || !Finite(s.vl1_a) || !Finite(s.vl2_p) ||
      !Finite(s.vl2_v) || !Finite(s.vl2_a)) {
    return "LeaderState: a leader position, velocity or acceleration is not finite";
  }
  if (!std::isfinite(s.frame_angle) || !std::isfinite(s.frame_rate) ||
      !std::isfinite(s.frame_accel) || !std::isfinite(s.path_heading) || !std::isfinite(s.speed) ||
      !std::isfinite(s.path_rate) || !std::isfinite(s.path_accel) || !std::isfinite(s.speed_rate) ||
      !std::isfinite(s.speed_accel) || !std::isfinite(s.frame_jerk) ||
      !std::isfinite(s.climb_jerk)) {
    return "LeaderState: a frame or path value is not finite";
  }
  if (s.run_clock != swarm_RUN_CLOCK_LOCKSTEP && s.run_clock != swarm_RUN_CLOCK_REALTIME) {
    return "LeaderState.run_clock = " + std::to_string(s.run_clock) + " is unknown";
  }
  return std::nullopt;
}

VirtualLeaders LeadersFromWire(const swarm_LeaderState& s) {
  VirtualLeaders l;
  l.vl1 = {Get(s.vl1_p), Get(s.vl1_v), Get(s.vl1_a)};
  l.vl2 = {Get(s.vl2_p), Get(s.vl2_v), Get(s.vl2_a)};
  return l;
}

VirtualLeaders3D Leaders3DFromWire(const swarm_LeaderState& s) {
  VirtualLeaders3D l;
  l.vl1 = {Get3(s.vl1_p), Get3(s.vl1_v), Get3(s.vl1_a)};
  l.vl2 = {Get3(s.vl2_p), Get3(s.vl2_v), Get3(s.vl2_a)};
  return l;
}

LeaderMotion LeaderMotionFromWire(const swarm_LeaderState& s) {
  LeaderMotion m;
  m.leaders = Leaders3DFromWire(s);
  m.path_heading = s.path_heading;
  m.path_rate = s.path_rate;
  m.path_accel = s.path_accel;
  m.speed = s.speed;
  m.speed_rate = s.speed_rate;
  m.speed_accel = s.speed_accel;
  m.frame_angle = s.frame_angle;
  m.frame_rate = s.frame_rate;
  m.frame_accel = s.frame_accel;
  m.frame_jerk = s.frame_jerk;
  m.climb_jerk = s.climb_jerk;
  return m;
}

LeaderSnapshot SnapshotFromWire(const swarm_LeaderState& s) {
  LeaderSnapshot snap;
  snap.leaders = LeadersFromWire(s);
  snap.vs.t = s.t;
  snap.vs.position = snap.leaders.vl1.p;
  snap.vs.frame_angle = s.frame_angle;
  snap.vs.path_heading = s.path_heading;
  snap.vs.speed = s.speed;
  snap.frame_rate = s.frame_rate;
  snap.frame_accel = s.frame_accel;
  snap.vertical = {s.vl1_p[2], s.vl1_v[2], s.vl1_a[2], s.climb_jerk};
  snap.path_rate = s.path_rate;
  snap.path_accel = s.path_accel;
  snap.speed_rate = s.speed_rate;
  snap.speed_accel = s.speed_accel;
  snap.frame_jerk = s.frame_jerk;
  snap.vs.altitude = s.vl1_p[2];
  return snap;
}

swarm_FormationSlot SlotToWire(std::uint32_t agent_id, std::uint32_t epoch,
                               const std::string& formation, const Slot& slot) {
  swarm_FormationSlot s{};
  s.agent_id = agent_id;
  s.epoch = epoch;
  // Throws std::length_error for a name longer than string<32>: the coordinator refuses
  // such formations before it gets here.
  dds::CopyBounded(s.formation, formation, "FormationSlot.formation");
  s.d = slot.d;
  s.alpha = slot.alpha;
  const Eigen::Vector3d b = SlotVector3D(slot);
  s.slot_b[0] = b.x();
  s.slot_b[1] = b.y();
  s.slot_b[2] = b.z();
  return s;
}

std::optional<std::string> ValidateSlot(const swarm_FormationSlot& s, std::uint32_t own_id,
                                        AgentModel model) {
  if (s.agent_id != own_id) {
    return "FormationSlot for agent " + std::to_string(s.agent_id) + " reached agent " +
           std::to_string(own_id);
  }
  if (model == AgentModel::k3D) {
    if (!Finite(s.slot_b)) return "FormationSlot.slot_b must be finite";
    if (!std::isfinite(s.d) || s.d < 0.0) return "FormationSlot.d must be finite and >= 0";
  } else if (!std::isfinite(s.d) || s.d <= 0.0) {
    return "FormationSlot.d must be finite and > 0";
  }
  if (!std::isfinite(s.alpha)) return "FormationSlot.alpha must be finite";
  return std::nullopt;
}

SlotAssignment SlotFromWire(const swarm_FormationSlot& s) {
  SlotAssignment a;
  a.epoch = s.epoch;
  a.formation = std::string(dds::BoundedView(s.formation));
  a.slot = {s.d, s.alpha, s.slot_b[2]};
  a.slot_b = Get3(s.slot_b);
  return a;
}

namespace {

// The fields a 2D and a 3D agent fill alike (both reports have the same shape there).
template <class Report>
swarm_AgentState CommonAgentState(std::uint32_t agent_id, std::uint64_t tick, double t,
                                  const Report& r) {
  swarm_AgentState s{};
  s.agent_id = agent_id;
  s.tick = tick;
  s.t = t;
  s.epoch = r.epoch;
  s.p[0] = r.state.x;
  s.p[1] = r.state.y;
  s.theta = r.state.theta;
  s.v = r.state.v;
  s.omega = r.control.input.omega;
  s.u = r.control.input.u;
  s.pos_err = r.control.pos_err;
  s.mode = static_cast<std::uint8_t>(r.control.mode);
  s.saturated = r.control.saturated;
  return s;
}

// A 3D agent's part of an AgentTickReport, in the shape CommonAgentState reads.
struct Report3D {
  std::uint32_t epoch;
  Unicycle3DState state;
  ControlOutput3D control;
};

swarm_AgentState AgentStateToWire(std::uint32_t agent_id, std::uint64_t tick, double t,
                                  const Report3D& r);

}  // namespace

swarm_AgentState AgentStateToWire(std::uint32_t agent_id, std::uint64_t tick, double t,
                                  const AgentTickReport& r) {
  if (r.model == AgentModel::k3D) {
    return AgentStateToWire(agent_id, tick, t, Report3D{r.epoch, r.state_3d, r.control_3d});
  }
  swarm_AgentState s = CommonAgentState(agent_id, tick, t, r);  // z, phi, tau, e[] stay 0
  s.e_l = r.control.errors.e_l;
  s.e_theta = r.control.errors.e_theta;
  s.detected = r.detected;
  return s;
}

namespace {

swarm_AgentState AgentStateToWire(std::uint32_t agent_id, std::uint64_t tick, double t,
                                  const Report3D& r) {
  swarm_AgentState s = CommonAgentState(agent_id, tick, t, r);
  s.p[2] = r.state.z;
  s.phi = r.state.phi;
  s.tau = r.control.input.tau;
  const Eigen::Vector3d& e = r.control.E;
  s.e[0] = e.x();
  s.e[1] = e.y();
  s.e[2] = e.z();
  s.e_l = std::hypot(e.x(), e.y());
  s.e_theta = e.z();
  s.detected = false;
  return s;
}

}  // namespace

std::optional<std::string> ValidateAgentState(const swarm_AgentState& s, std::uint32_t agent_count,
                                              AgentModel model) {
  if (s.agent_id < 1 || s.agent_id > agent_count) {
    return "AgentState from unknown agent id " + std::to_string(s.agent_id);
  }
  if (!std::isfinite(s.t) || !Finite(s.p) || !std::isfinite(s.theta) || !std::isfinite(s.v) ||
      !std::isfinite(s.omega) || !std::isfinite(s.u)) {
    return "AgentState of agent " + std::to_string(s.agent_id) + ": state is not finite";
  }
  if (std::abs(s.t) > kMaxRunTimeS || s.tick > kMaxTick) {
    return "AgentState of agent " + std::to_string(s.agent_id) + ": t or tick beyond the bounds";
  }
  // Errors may legitimately be NaN-free only; pos_err NaN would poison the monitor.
  if (!std::isfinite(s.e_l) || !std::isfinite(s.e_theta) || !std::isfinite(s.pos_err)) {
    return "AgentState of agent " + std::to_string(s.agent_id) + ": errors are not finite";
  }
  if (model == AgentModel::k3D) {
    if (!std::isfinite(s.phi) || !std::isfinite(s.tau) || !Finite(s.e)) {
      return "AgentState of agent " + std::to_string(s.agent_id) + ": 3D state is not finite";
    }
    if (!ControlMode3DFromValue(s.mode)) {
      return "AgentState of agent " + std::to_string(s.agent_id) + ": unknown 3D mode " +
             std::to_string(s.mode);
    }
    return std::nullopt;
  }
  if (!ControlModeFromValue(s.mode)) {
    return "AgentState of agent " + std::to_string(s.agent_id) + ": unknown mode " +
           std::to_string(s.mode);
  }
  return std::nullopt;
}

AgentObservation AgentStateFromWire(const swarm_AgentState& s, AgentModel model) {
  AgentObservation o;
  o.tick = s.tick;
  o.t = s.t;
  AgentTickReport& r = o.report;
  r.model = model;
  r.id = static_cast<int>(s.agent_id);
  r.epoch = s.epoch;
  if (model == AgentModel::k3D) {
    r.state_3d = {s.p[0], s.p[1], s.p[2], s.theta, s.phi, s.v};
    r.control_3d.input = {s.omega, s.tau, s.u};
    r.control_3d.E = Get3(s.e);
    r.control_3d.pos_err = s.pos_err;
    r.control_3d.mode = *ControlMode3DFromValue(s.mode);
    r.control_3d.saturated = s.saturated;
    // The status table's columns (see AgentStateToWire for 3D).
    r.control.errors.e_l = s.e_l;
    r.control.errors.e_theta = s.e_theta;
    r.control.pos_err = s.pos_err;
    return o;
  }
  r.state = {s.p[0], s.p[1], s.theta, s.v};
  r.control.input = {s.omega, s.u};
  r.control.errors.e_l = s.e_l;
  r.control.errors.e_theta = s.e_theta;
  r.control.pos_err = s.pos_err;
  r.control.mode = *ControlModeFromValue(s.mode);
  r.control.saturated = s.saturated;
  r.detected = s.detected;
  return o;
}

swarm_TargetState TargetStateToWire(const TargetObservation& o) {
  swarm_TargetState s{};
  s.tick = o.tick;
  s.t = o.t;
  s.p[0] = o.position.x();
  s.p[1] = o.position.y();
  s.p[2] = 0.0;
  s.heading = o.heading;
  s.speed = o.speed;
  s.omega = o.omega;
  s.omega_dot = o.omega_dot;
  s.stamp_ns = o.stamp_ns;
  return s;
}

std::optional<std::string> ValidateTargetState(const swarm_TargetState& s) {
  if (!std::isfinite(s.t) || !Finite(s.p) || !std::isfinite(s.heading) || !std::isfinite(s.speed) ||
      !std::isfinite(s.omega) || !std::isfinite(s.omega_dot)) {
    return "TargetState of tick " + std::to_string(s.tick) + ": not finite";
  }
  // Plausibility, so that no finite but absurd value (1e308 rad/s) can overflow the
  // leader's extrapolation: a ground target is not faster than the guidance limits.
  if (s.speed < 0.0 || s.speed > kMaxTargetSpeed) {
    return "TargetState of tick " + std::to_string(s.tick) + ": speed " + std::to_string(s.speed) +
           " outside [0, " + std::to_string(kMaxTargetSpeed) + "] m/s";
  }
  if (std::abs(s.omega) > kMaxTargetTurnRate || std::abs(s.omega_dot) > kMaxTargetTurnAccel) {
    return "TargetState of tick " + std::to_string(s.tick) + ": |omega| > " +
           std::to_string(kMaxTargetTurnRate) + " rad/s or |omega'| > " +
           std::to_string(kMaxTargetTurnAccel) + " rad/s^2";
  }
  if (std::abs(s.p[0]) > 1e9 || std::abs(s.p[1]) > 1e9 || std::abs(s.p[2]) > 1e9) {
    return "TargetState of tick " + std::to_string(s.tick) + ": position beyond 1e9 m";
  }
  return std::nullopt;
}

TargetObservation TargetStateFromWire(const swarm_TargetState& s) {
  TargetObservation o;
  o.tick = s.tick;
  o.t = s.t;
  o.position = {s.p[0], s.p[1]};
  o.heading = s.heading;
  o.speed = s.speed;
  o.omega = s.omega;
  o.omega_dot = s.omega_dot;
  o.stamp_ns = s.stamp_ns;
  return o;
}

TargetObservation ExtrapolateTarget(const TargetObservation& o, double tau) {
  TargetObservation e = o;
  const double turn = o.omega * tau;
  if (o.omega_dot == 0.0) {
    // The exact arc of a unicycle at constant speed and turn rate (a line when omega ~ 0).
    if (std::abs(turn) < 1e-9) {
      e.position += o.speed * tau * Heading(o.heading);
    } else {
      e.position += (o.speed / o.omega) * (HeadingPerp(o.heading) - HeadingPerp(o.heading + turn));
    }
  } else {
    // Turning at omega + omega_dot s: the heading is quadratic in s and the path has no
    // closed form; three-node Gauss-Legendre per 10 ms piece (error ~ (omega 0.01)^6).
    constexpr double kNode = 0.38729833462074168852;  // sqrt(3/5) / 2
    const auto velocity = [&o](double s) -> Eigen::Vector2d {
      return o.speed * Heading(o.heading + s * (o.omega + 0.5 * s * o.omega_dot));
    };
    const int pieces = std::max(1, static_cast<int>(std::ceil(std::abs(tau) / 0.01)));
    const double width = tau / pieces;
    for (int k = 0; k < pieces; ++k) {
      const double mid = (k + 0.5) * width;
      e.position +=
          width * ((5.0 / 18.0) * velocity(mid - kNode * width) + (8.0 / 18.0) * velocity(mid) +
                   (5.0 / 18.0) * velocity(mid + kNode * width));
    }
  }
  e.heading = o.heading + turn + 0.5 * o.omega_dot * tau * tau;
  e.omega = o.omega + o.omega_dot * tau;
  e.t = o.t + tau;
  e.stamp_ns = o.stamp_ns + static_cast<std::int64_t>(std::llround(tau * 1e9));
  return e;
}

static_assert(sizeof(swarm_ReshapeRequest{}.formation) == kMaxFormationName + 1 &&
                  sizeof(swarm_FormationSlot{}.formation) == kMaxFormationName + 1,
              "kMaxFormationName is swarm.idl's string<32>");

ReshapeWire::ReshapeWire(const ReshapeCommand& command) {
  dds::CopyBounded(sample.formation, command.formation.name, "ReshapeRequest.formation");
  sample.at_tick = command.at_tick;
  sample.assignment = !command.assignment ? swarm_RESHAPE_ASSIGN_SCENARIO
                      : *command.assignment == AssignmentPolicy::kMinTravel
                          ? swarm_RESHAPE_ASSIGN_MIN_TRAVEL
                          : swarm_RESHAPE_ASSIGN_FIXED;
  slots.reserve(command.formation.slots.size());
  for (const Slot& slot : command.formation.slots) slots.push_back({slot.d, slot.alpha, slot.z});
  sample.slots._buffer = slots.data();
  sample.slots._length = static_cast<std::uint32_t>(slots.size());
  sample.slots._maximum = sample.slots._length;
  sample.slots._release = false;
}

ReshapeCommand ReshapeFromWire(const swarm_ReshapeRequest& r) {
  ReshapeCommand c;
  c.formation.name = std::string(dds::BoundedView(r.formation));
  c.at_tick = r.at_tick;
  if (r.assignment == swarm_RESHAPE_ASSIGN_FIXED) c.assignment = AssignmentPolicy::kFixed;
  if (r.assignment == swarm_RESHAPE_ASSIGN_MIN_TRAVEL) c.assignment = AssignmentPolicy::kMinTravel;
  c.formation.slots.reserve(r.slots._length);
  for (std::uint32_t i = 0; i < r.slots._length; ++i) {
    const swarm_SlotSpec& s = r.slots._buffer[i];
    c.formation.slots.push_back({s.d, s.alpha, s.z});
  }
  return c;
}

std::optional<std::string> ValidateReshape(const swarm_ReshapeRequest& r, int agent_count,
                                           AgentModel model) {
  if (r.at_tick < -1) {
    return "at_tick = " + std::to_string(r.at_tick) + ": must be a tick >= 0 (or -1: the next)";
  }
  if (r.assignment > swarm_RESHAPE_ASSIGN_MIN_TRAVEL) {
    return "assignment = " + std::to_string(r.assignment) +
           ": must be 0 (the scenario's), 1 (fixed) or 2 (min_travel)";
  }
  const std::string name(dds::BoundedView(r.formation));
  if (name.empty()) return "the formation has no name";
  // The wrong number of slots is refused before they are copied or compared.
  if (agent_count < 0 || r.slots._length != static_cast<std::uint32_t>(agent_count)) {
    return "formation '" + name + "'.slots: has " + std::to_string(r.slots._length) +
           " slots for " + std::to_string(agent_count) +
           " agents; the slot count must equal the agent count";
  }
  const std::vector<std::string> errors = ValidateFormation(
      ReshapeFromWire(r).formation, agent_count, "formation '" + name + "'", model);
  if (errors.empty()) return std::nullopt;
  std::string all;
  for (const auto& e : errors) all += (all.empty() ? "" : "; ") + e;
  return all;
}

std::optional<std::string> ValidateEpochSwitch(const swarm_EpochSwitchRequest& r) {
  if (r.epoch < 1) return "epoch = 0: epochs of a switch start at 1 (0 is the initial formation)";
  if (r.at_tick < -1) {
    return "at_tick = " + std::to_string(r.at_tick) + ": must be a tick >= 0 (or -1: the next)";
  }
  return std::nullopt;
}

std::optional<std::string> ValidateGuide(double speed, double omega) {
  if (!std::isfinite(speed) || std::abs(speed) > kMaxGuideSpeed) {
    return "guide --speed " + NumberText(speed) +
           ": must be finite, |v| <= " + NumberText(kMaxGuideSpeed) + " m/s";
  }
  if (!std::isfinite(omega) || std::abs(omega) > kMaxGuideTurnRate) {
    return "guide --omega " + NumberText(omega) +
           ": must be finite, |omega| <= " + NumberText(kMaxGuideTurnRate) + " rad/s";
  }
  return std::nullopt;
}

}  // namespace swarm::wire

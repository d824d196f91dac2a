#include "leader/structure/virtual_structure.h"

#include <cmath>
#include <stdexcept>
#include <string>

#include "agent/control/geometry.h"

namespace swarm {
namespace {

void RequireFinite(double value, const char* name) {
  if (!std::isfinite(value)) {
    throw std::invalid_argument(std::string("VirtualStructure: ") + name + " must be finite");
  }
}

void RequireFinite(const Sinusoid& s, const char* name) {
  RequireFinite(s.offset, name);
  RequireFinite(s.amplitude, name);
  RequireFinite(s.frequency, name);
  RequireFinite(s.phase, name);
}

}  // namespace

double Sinusoid::Value(double t) const {
  return offset + amplitude * std::sin(frequency * t + phase);
}

double Sinusoid::Derivative(double t) const {
  return amplitude * frequency * std::cos(frequency * t + phase);
}

double Sinusoid::SecondDerivative(double t) const {
  return -amplitude * frequency * frequency * std::sin(frequency * t + phase);
}

void VirtualStructure::Validate(const VirtualStructureParams& params,
                                const VirtualStructureState& initial) {
  RequireFinite(params.vl2_distance, "vl2_distance");
  RequireFinite(params.path_rate, "path_rate");
  RequireFinite(params.speed_rate, "speed_rate");
  RequireFinite(params.frame_rate, "frame_rate");
  RequireFinite(params.vl2_speed, "vl2_speed");
  RequireFinite(params.climb_rate, "climb_rate");
  RequireFinite(initial.altitude, "initial.altitude");
  RequireFinite(initial.t, "initial.t");
  RequireFinite(initial.position.x(), "initial.position");
  RequireFinite(initial.position.y(), "initial.position");
  RequireFinite(initial.path_heading, "initial.path_heading");
  RequireFinite(initial.speed, "initial.speed");
  RequireFinite(initial.frame_angle, "initial.frame_angle");
  if (params.vl2_distance <= 0.0) {
    throw std::invalid_argument("VirtualStructure: vl2_distance must be > 0");
  }
  if (params.frame_mode == FrameMode::kVl2Speed && params.vl2_speed <= std::abs(initial.speed)) {
    throw std::invalid_argument("VirtualStructure: vl2_speed must exceed the VS speed");
  }
}

VirtualStructure::VirtualStructure(const VirtualStructureParams& params,
                                   const VirtualStructureState& initial)
    : params_(params), state_(initial) {
  Validate(params, initial);
  if (params.frame_mode == FrameMode::kFollowPath) state_.frame_angle = state_.path_heading;
  profile_origin_ = initial.t;
  climb_origin_ = initial.t;
}

VirtualStructure::VirtualStructure(const VirtualStructureFullState& full)
    : params_(full.params),
      state_(full.state),
      profile_origin_(full.profile_origin),
      climb_origin_(full.climb_origin) {
  Validate(full.params, full.state);
  RequireFinite(full.profile_origin, "profile_origin");
  RequireFinite(full.climb_origin, "climb_origin");
  // The origins are instants the structure has passed (its start, the last guidance).
  if (full.profile_origin > full.state.t || full.climb_origin > full.state.t) {
    throw std::invalid_argument("VirtualStructure: profile origins must not lie after t");
  }
}

void VirtualStructure::SetGuidance(const Sinusoid& path_rate, const Sinusoid& speed_rate,
                                   FrameMode mode, const Sinusoid& frame_rate) {
  RequireFinite(path_rate, "path_rate");
  RequireFinite(speed_rate, "speed_rate");
  RequireFinite(frame_rate, "frame_rate");
  if (mode == FrameMode::kVl2Speed && params_.vl2_speed <= std::abs(state_.speed)) {
    throw std::invalid_argument("VirtualStructure: vl2_speed must exceed the VS speed");
  }
  params_.path_rate = path_rate;
  params_.speed_rate = speed_rate;
  ridden_turn_.reset();  // the new profile from now on
  params_.frame_mode = mode;
  params_.frame_rate = frame_rate;
  profile_origin_ = state_.t;
  if (mode == FrameMode::kFollowPath) state_.frame_angle = state_.path_heading;
}

void VirtualStructure::SetSpeed(double speed) {
  RequireFinite(speed, "speed");
  if (params_.frame_mode == FrameMode::kVl2Speed && params_.vl2_speed <= std::abs(speed)) {
    throw std::invalid_argument("VirtualStructure: vl2_speed must exceed the VS speed");
  }
  state_.speed = speed;
}

VirtualStructure::Rates VirtualStructure::RatesAt(const VirtualStructureState& s) const {
  const double tau = s.t - profile_origin_;
  Rates r{PathRate(s.t), params_.speed_rate.Value(tau), 0.0};
  switch (params_.frame_mode) {
    case FrameMode::kFollowPath:
      r.omega = r.psi_dot;
      break;
    case FrameMode::kRate:
      r.omega = params_.frame_rate.Value(tau);
      break;
    case FrameMode::kVl2Speed: {
      const double v1 = s.speed;
      const double v2 = params_.vl2_speed;
      const double sn = std::sin(s.path_heading - s.frame_angle);
      const double disc = v1 * v1 * sn * sn + v2 * v2 - v1 * v1;
      if (!(disc > 0.0)) {
        throw std::runtime_error("VirtualStructure: VL2 speed " + std::to_string(v2) +
                                 " m/s cannot keep up with VL1 at " + std::to_string(v1) +
                                 " m/s (eq. 2.17 has no solution)");
      }
      r.omega = (-v1 * sn + std::sqrt(disc)) / params_.vl2_distance;
      break;
    }
  }
  return r;
}

double VirtualStructure::FrameAccel(const VirtualStructureState& s, const Rates& rates) const {
  const double tau = s.t - profile_origin_;
  switch (params_.frame_mode) {
    case FrameMode::kFollowPath:
      return PathAccel(s.t);
    case FrameMode::kRate:
      return params_.frame_rate.Derivative(tau);
    case FrameMode::kVl2Speed: {
      // d/dt of d_v Omega = -v1 s + R, R = sqrt(v1^2 s^2 + v2^2 - v1^2), v2 constant,
      // s = sin(psi - Theta_B), s' = cos(psi - Theta_B)(psi' - Omega). With v1' = 0 this
      // is math.md's Omega' = c (psi' - Omega)(-v1 + v1^2 s / R) / d_v.
      const double v1 = s.speed;
      const double v1_dot = rates.speed_dot;
      const double v2 = params_.vl2_speed;
      const double sn = std::sin(s.path_heading - s.frame_angle);
      const double cs = std::cos(s.path_heading - s.frame_angle);
      const double sn_dot = cs * (rates.psi_dot - rates.omega);
      const double root = std::sqrt(v1 * v1 * sn * sn + v2 * v2 - v1 * v1);
      const double root_dot = (v1 * v1_dot * sn * sn + v1 * v1 * sn * sn_dot - v1 * v1_dot) / root;
      return (-v1_dot * sn - v1 * sn_dot + root_dot) / params_.vl2_distance;
    }
  }
  return 0.0;
}

double VirtualStructure::FrameJerk(const VirtualStructureState& s, const Rates& rates,
                                   double frame_accel) const {
  const double tau = s.t - profile_origin_;
  switch (params_.frame_mode) {
    case FrameMode::kFollowPath:
      return ridden_turn_ ? 0.0 : params_.path_rate.SecondDerivative(tau);
    case FrameMode::kRate:
      return params_.frame_rate.SecondDerivative(tau);
    case FrameMode::kVl2Speed: {
      // FrameAccel once more (docs/math.md section 2.3): with delta = psi - Theta_B,
      // d_v Omega' = -v1' s - v1 c delta' + R',  R' = N / R,
      // N = v1 v1' s^2 + v1^2 s c delta' - v1 v1', and R'' = (N' - R'^2) / R.
      const double v1 = s.speed;
      const double v1_dot = rates.speed_dot;
      const double v1_ddot = params_.speed_rate.Derivative(tau);
      const double v2 = params_.vl2_speed;
      const double sn = std::sin(s.path_heading - s.frame_angle);
      const double cs = std::cos(s.path_heading - s.frame_angle);
      const double delta_dot = rates.psi_dot - rates.omega;
      const double delta_ddot = PathAccel(s.t) - frame_accel;
      const double root = std::sqrt(v1 * v1 * sn * sn + v2 * v2 - v1 * v1);
      const double n = v1 * v1_dot * sn * sn + v1 * v1 * sn * cs * delta_dot - v1 * v1_dot;
      const double root_dot = n / root;
      const double n_dot = (v1_dot * v1_dot + v1 * v1_ddot) * sn * sn +
                           4.0 * v1 * v1_dot * sn * cs * delta_dot +
                           v1 * v1 * (cs * cs - sn * sn) * delta_dot * delta_dot +
                           v1 * v1 * sn * cs * delta_ddot - v1_dot * v1_dot - v1 * v1_ddot;
      const double root_ddot = (n_dot - root_dot * root_dot) / root;
      return (-v1_ddot * sn - 2.0 * v1_dot * cs * delta_dot + v1 * sn * delta_dot * delta_dot -
              v1 * cs * delta_ddot + root_ddot) /
             params_.vl2_distance;
    }
  }
  return 0.0;
}

VerticalKinematics VirtualStructure::VerticalAt(const VirtualStructureState& s) const {
  const double tau = s.t - climb_origin_;
  return {s.altitude, params_.climb_rate.Value(tau), params_.climb_rate.Derivative(tau),
          params_.climb_rate.SecondDerivative(tau)};
}

LeaderSnapshot VirtualStructure::Snapshot() const {
  const Rates rates = RatesAt(state_);
  LeaderSnapshot snap;
  snap.vs = state_;
  snap.vertical = VerticalAt(state_);
  snap.frame_rate = rates.omega;
  snap.frame_accel = FrameAccel(state_, rates);
  snap.frame_jerk = FrameJerk(state_, rates, snap.frame_accel);
  const double tau = state_.t - profile_origin_;
  snap.path_rate = rates.psi_dot;
  snap.path_accel = PathAccel(state_.t);
  snap.speed_rate = rates.speed_dot;
  snap.speed_accel = params_.speed_rate.Derivative(tau);
  const double psi = state_.path_heading;
  const double theta_b = state_.frame_angle;
  const double d = params_.vl2_distance;
  PointKinematics& vl1 = snap.leaders.vl1;
  vl1.p = state_.position;
  vl1.v = state_.speed * Heading(psi);
  vl1.a = rates.speed_dot * Heading(psi) + state_.speed * rates.psi_dot * HeadingPerp(psi);
  PointKinematics& vl2 = snap.leaders.vl2;
  vl2.p = vl1.p + d * Heading(theta_b);
  vl2.v = vl1.v + d * rates.omega * HeadingPerp(theta_b);
  vl2.a = vl1.a + d * snap.frame_accel * HeadingPerp(theta_b) -
          d * rates.omega * rates.omega * Heading(theta_b);
  return snap;
}

void VirtualStructure::Step(double dt) {
  using Vec5 = Eigen::Matrix<double, 5, 1>;  // x, y, psi, v, Theta_B
  auto pack = [](const VirtualStructureState& s) {
    Vec5 x;
    x << s.position.x(), s.position.y(), s.path_heading, s.speed, s.frame_angle;
    return x;
  };
  auto unpack = [](const Vec5& x, double t) {
    VirtualStructureState s;
    s.t = t;
    s.position = {x(0), x(1)};
    s.path_heading = x(2);
    s.speed = x(3);
    s.frame_angle = x(4);
    return s;
  };
  auto deriv = [this, &unpack](const Vec5& x, double t) {
    const VirtualStructureState s = unpack(x, t);
    const Rates r = RatesAt(s);
    Vec5 dx;
    dx << s.speed * std::cos(s.path_heading), s.speed * std::sin(s.path_heading), r.psi_dot,
        r.speed_dot, r.omega;
    return dx;
  };
  const double t0 = state_.t;
  const Vec5 x0 = pack(state_);
  const Vec5 k1 = deriv(x0, t0);
  const Vec5 k2 = deriv(x0 + 0.5 * dt * k1, t0 + 0.5 * dt);
  const Vec5 k3 = deriv(x0 + 0.5 * dt * k2, t0 + 0.5 * dt);
  const Vec5 k4 = deriv(x0 + dt * k3, t0 + dt);
  // z_VS' depends on time only: k2 == k3.
  const double c1 = params_.climb_rate.Value(t0 - climb_origin_);
  const double c2 = params_.climb_rate.Value(t0 + 0.5 * dt - climb_origin_);
  const double c4 = params_.climb_rate.Value(t0 + dt - climb_origin_);
  const double altitude = state_.altitude + (dt / 6.0) * (c1 + 4.0 * c2 + c4);
  state_ = unpack(x0 + (dt / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4), t0 + dt);
  state_.altitude = altitude;
}

VirtualLeaders3D Leaders3DFromSnapshot(const LeaderSnapshot& snap) {
  const VerticalKinematics& z = snap.vertical;
  auto lift = [&z](const PointKinematics& k) {
    PointKinematics3D out;
    out.p = {k.p.x(), k.p.y(), z.z};
    out.v = {k.v.x(), k.v.y(), z.z_dot};
    out.a = {k.a.x(), k.a.y(), z.z_ddot};
    return out;
  };
  return {lift(snap.leaders.vl1), lift(snap.leaders.vl2)};
}

VirtualStructureParams ChapterTwoLeaderParams() {
  VirtualStructureParams p;
  p.vl2_distance = 10;
  p.path_rate = {0.0, -0.2, 0.1, 0.0};
  p.frame_mode = FrameMode::kVl2Speed;
  p.vl2_speed = 2;
  return p;
}

VirtualStructureState ChapterTwoLeaderStart() {
  VirtualStructureState s;
  s.position = {-10, -20};
  s.path_heading = kPi / 2;
  s.speed = 1;
  return s;
}

}  // namespace swarm

namespace swarm {

void VirtualStructure::SetPathState(const Eigen::Vector2d& position, double path_heading,
                                    double speed) {
  if (!position.allFinite() || !std::isfinite(path_heading) || !std::isfinite(speed)) {
    throw std::invalid_argument("VirtualStructure::SetPathState: values must be finite");
  }
  state_.position = position;
  state_.path_heading = path_heading;
  state_.speed = speed;
}

void VirtualStructure::RidePath(const Eigen::Vector2d& position, double path_heading, double speed,
                                double turn_rate, double turn_accel) {
  if (!std::isfinite(turn_rate) || !std::isfinite(turn_accel)) {
    throw std::invalid_argument("VirtualStructure::RidePath: values must be finite");
  }
  SetPathState(position, path_heading, speed);
  ridden_turn_ = RiddenTurn{turn_rate, turn_accel, state_.t};
}

double VirtualStructure::PathRate(double t) const {
  if (ridden_turn_) return ridden_turn_->rate + ridden_turn_->accel * (t - ridden_turn_->since);
  return params_.path_rate.Value(t - profile_origin_);
}

double VirtualStructure::PathAccel(double t) const {
  if (ridden_turn_) return ridden_turn_->accel;
  return params_.path_rate.Derivative(t - profile_origin_);
}

}  // namespace swarm

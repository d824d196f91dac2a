#include "agent/control/hold_design.h"

#include <Eigen/LU>
#include <cmath>
#include <stdexcept>

namespace swarm {
namespace {

// exp(H dt) = f0 I + f1 H for H = [[0, 1], [-p1 p2, -(p1 + p2)]] (eigenvalues -p1, -p2):
// f1 is the divided difference of exp(lambda dt) over the eigenvalues, f0 = exp(-p1 dt) +
// p1 f1; both stay accurate as p2 -> p1 (then f1 = dt exp(-p1 dt)).
struct ExpCoefficients {
  double f0, f1;
  double one_minus_f0;  // 1 - f0 without cancellation
};

ExpCoefficients ChannelExp(double p1, double p2, double dt) {
  const double x = (p2 - p1) * dt;
  const double expm1_over_x = x == 0.0 ? 1.0 : std::expm1(x) / x;
  const double f1 = std::exp(-p2 * dt) * dt * expm1_over_x;
  return {std::exp(-p1 * dt) + p1 * f1, f1, -std::expm1(-p1 * dt) - p1 * f1};
}

}  // namespace

std::string_view ControlLawName(ControlLaw law) {
  return law == ControlLaw::kContinuous ? "continuous" : "hold";
}

std::optional<ControlLaw> ControlLawFromName(std::string_view name) {
  if (name == "hold") return ControlLaw::kHold;
  if (name == "continuous") return ControlLaw::kContinuous;
  return std::nullopt;
}

HoldChannelDesign DesignHoldChannel(double p1, double p2, double dt) {
  if (!(p1 > 0.0) || !(p2 > 0.0) || !std::isfinite(p1) || !std::isfinite(p2) || !(dt > 0.0) ||
      !std::isfinite(dt)) {
    throw std::invalid_argument("DesignHoldChannel: poles and dt must be finite and > 0");
  }
  const ExpCoefficients x = ChannelExp(p1, p2, dt);
  HoldChannelDesign d;
  d.dt = dt;
  // Phi = exp(H dt) (math.md 8.1).
  d.phi11 = x.f0;
  d.phi12 = x.f1;
  d.phi21 = -p1 * p2 * x.f1;
  d.phi22 = x.f0 - (p1 + p2) * x.f1;
  const double one_minus_phi11 = x.one_minus_f0;
  const double one_minus_phi22 = x.one_minus_f0 + (p1 + p2) * x.f1;
  // The ZOH double integrator chi+ = F chi + G a with the pole-placed a = -k1 e - k2 e'
  // (eigenvalues mu_i = exp(-p_i dt)): k1 dt^2 = (1 - mu1)(1 - mu2),
  // k2 dt = (3 - mu1 - mu2 - mu1 mu2) / 2. Its first row A1 = (1 - k1 dt^2/2,
  // dt - k2 dt^2/2) and S^-1 A = Phi S^-1 give the designed coordinates (math.md 8.2):
  // (s21, s22) = (A11 - Phi11, A12) / Phi12.
  const double om1 = -std::expm1(-p1 * dt);  // 1 - mu1
  const double om2 = -std::expm1(-p2 * dt);
  const double k1_dt2 = om1 * om2;
  const double k2_dt = 0.5 * (om1 + om2 - std::expm1(-(p1 + p2) * dt));
  const double a12 = dt - 0.5 * k2_dt * dt;
  d.s21 = (one_minus_phi11 - 0.5 * k1_dt2) / d.phi12;
  d.s22 = a12 / d.phi12;
  // c = C (I - Phi)^-1, scaled by the determinant and 1/dt (math.md 8.3).
  d.c1 = one_minus_phi22 / dt;
  d.c2 = d.phi12 / dt;
  d.gamma1 = d.c1 + d.c2 * d.s21;
  d.gamma2 = d.c2 * d.s22;
  d.gain = d.gamma1 * 0.5 * dt * dt + d.gamma2 * dt;
  d.inv_gain = 1.0 / d.gain;
  // Ackermann for the characteristic polynomial z^2: kd = e2^T [g, Phi g]^-1 Phi^2.
  Eigen::Matrix2d phi;
  phi << d.phi11, d.phi12, d.phi21, d.phi22;
  const Eigen::Vector2d g(0.5 * dt * dt, d.s21 * 0.5 * dt * dt + d.s22 * dt);
  Eigen::Matrix2d reach;
  reach.col(0) = g;
  reach.col(1) = phi * g;
  const Eigen::RowVector2d kd = reach.inverse().row(1) * phi * phi;
  d.kd1 = kd(0);
  d.kd2 = kd(1);
  return d;
}

Eigen::Vector2d ExactChannelMap(double p1, double p2, double dt, double e, double e_dot) {
  const ExpCoefficients x = ChannelExp(p1, p2, dt);
  return {x.f0 * e + x.f1 * e_dot, -p1 * p2 * x.f1 * e + (x.f0 - (p1 + p2) * x.f1) * e_dot};
}

}  // namespace swarm

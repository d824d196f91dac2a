#pragma once
// Planar helpers in the notation of docs/math.md: h(a) = [cos a, sin a],
// hp(a) = [-sin a, cos a], a x b = ax*by - ay*bx.

#include <Eigen/Core>
#include <cmath>

namespace swarm {

constexpr double kPi = 3.14159265358979323846;
constexpr double kTwoPi = 2.0 * kPi;

/// Wraps an angle to (-pi, pi].
inline double WrapAngle(double a) {
  double w = std::remainder(a, kTwoPi);  // in [-pi, pi]
  if (w <= -kPi) w += kTwoPi;
  return w;
}

/// Unit vector at angle a.
inline Eigen::Vector2d Heading(double a) { return {std::cos(a), std::sin(a)}; }

/// Unit vector at angle a + pi/2.
inline Eigen::Vector2d HeadingPerp(double a) { return {-std::sin(a), std::cos(a)}; }

/// Scalar cross product a x b.
inline double Cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return a.x() * b.y() - a.y() * b.x();
}

/// Angle of a vector (the paper's Definition 5), in (-pi, pi].
inline double AngleOf(const Eigen::Vector2d& a) { return std::atan2(a.y(), a.x()); }

}  // namespace swarm

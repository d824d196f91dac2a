#pragma once
// sin, cos and atan2 for the 2D agent's law and plant, one lane of the vector functions the
// in-process batch uses (sim/runner/agent_batch.h): glibc's libmvec (AVX2), whose lanes
// are computed independently, so an agent stepped alone and the same agent stepped among
// three others in a vector get the same bits. libm's scalar functions and libmvec's
// differ in the last bit for most arguments; the hold-designed law (docs/math.md section
// 8) maps such differences in its prediction through gains of order 1/dt^2, so the batch
// could not otherwise equal the per-agent path to 1e-12. At most 4 ulp from the correctly
// rounded result (libmvec's bound). On a CPU without AVX2 these are libm's functions (and
// the batch steps every agent through the per-agent law: the same bits again).

#include <Eigen/Core>
#include <cmath>

namespace swarm {

/// True when the lane functions are libmvec's (this CPU has AVX2), false when libm's.
bool LaneMathVectorized();

double LaneSin(double x);
double LaneCos(double x);
double LaneAtan2(double y, double x);

/// The half-step turn omega dt / 2 of the plant's RK4 step is small: within
/// |x| <= kSmallAngle its sine and cosine are the Taylor polynomials below (the first
/// omitted terms, x^13 / 13! and x^12 / 12!, are below 1e-20 of the result there),
/// evaluated by Horner in z = x^2 in this order in the scalar and the vector code alike;
/// beyond it, LaneSin and LaneCos.
constexpr double kSmallAngle = 0.125;
constexpr double kSinTaylor[5] = {-1.0 / 6.0, 1.0 / 120.0, -1.0 / 5040.0, 1.0 / 362880.0,
                                  -1.0 / 39916800.0};
constexpr double kCosTaylor[4] = {1.0 / 24.0, -1.0 / 720.0, 1.0 / 40320.0, -1.0 / 3628800.0};

/// sin x and cos x for the RK4 half-step turn (see kSmallAngle).
inline void HalfTurnSinCos(double x, double& sin_x, double& cos_x) {
  if (!(std::abs(x) <= kSmallAngle)) {
    sin_x = LaneSin(x);
    cos_x = LaneCos(x);
    return;
  }
  const double z = x * x;
  sin_x =
      x + x * z *
              (kSinTaylor[0] +
               z * (kSinTaylor[1] + z * (kSinTaylor[2] + z * (kSinTaylor[3] + z * kSinTaylor[4]))));
  cos_x = 1.0 - 0.5 * z +
          z * z * (kCosTaylor[0] + z * (kCosTaylor[1] + z * (kCosTaylor[2] + z * kCosTaylor[3])));
}

/// h(a) = [cos a, sin a] from the lane functions.
inline Eigen::Vector2d LaneHeading(double a) { return {LaneCos(a), LaneSin(a)}; }

}  // namespace swarm

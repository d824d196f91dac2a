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

namespace swarm {

/// True when the lane functions are libmvec's (this CPU has AVX2), false when libm's.
bool LaneMathVectorized();

double LaneSin(double x);
double LaneCos(double x);
double LaneAtan2(double y, double x);

/// h(a) = [cos a, sin a] from the lane functions.
inline Eigen::Vector2d LaneHeading(double a) { return {LaneCos(a), LaneSin(a)}; }

}  // namespace swarm

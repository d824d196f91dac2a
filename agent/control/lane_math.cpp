#include "agent/control/lane_math.h"

#include <immintrin.h>

#include <cmath>

namespace swarm {
namespace {

#pragma GCC push_options
#pragma GCC target("avx2")

extern "C" {
__m256d _ZGVdN4v_sin(__m256d x);
__m256d _ZGVdN4v_cos(__m256d x);
__m256d _ZGVdN4vv_atan2(__m256d y, __m256d x);
}

double VectorSin(double x) { return _ZGVdN4v_sin(_mm256_set1_pd(x))[0]; }
double VectorCos(double x) { return _ZGVdN4v_cos(_mm256_set1_pd(x))[0]; }
double VectorAtan2(double y, double x) {
  return _ZGVdN4vv_atan2(_mm256_set1_pd(y), _mm256_set1_pd(x))[0];
}

#pragma GCC pop_options

double ScalarSin(double x) { return std::sin(x); }
double ScalarCos(double x) { return std::cos(x); }
double ScalarAtan2(double y, double x) { return std::atan2(y, x); }

struct LaneFunctions {
  bool vectorized;
  double (*sin)(double);
  double (*cos)(double);
  double (*atan2)(double, double);
};

const LaneFunctions& Functions() {
  static const LaneFunctions functions =
      __builtin_cpu_supports("avx2") ? LaneFunctions{true, &VectorSin, &VectorCos, &VectorAtan2}
                                     : LaneFunctions{false, &ScalarSin, &ScalarCos, &ScalarAtan2};
  return functions;
}

}  // namespace

bool LaneMathVectorized() { return Functions().vectorized; }
double LaneSin(double x) { return Functions().sin(x); }
double LaneCos(double x) { return Functions().cos(x); }
double LaneAtan2(double y, double x) { return Functions().atan2(y, x); }

}  // namespace swarm

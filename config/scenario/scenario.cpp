#include "config/scenario/scenario.h"

#include <cmath>

namespace swarm {

long Scenario::TickCount() const { return std::lround(duration / dt); }
long Scenario::TickOf(double t) const { return std::lround(t / dt); }

}  // namespace swarm

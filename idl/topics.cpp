#include "idl/topics.h"

#include <stdexcept>
#include <string>

namespace swarm::dds {

RunClock RunClockFromWire(uint8_t value) {
  switch (value) {
    case swarm_RUN_CLOCK_LOCKSTEP:
      return RunClock::kLockstep;
    case swarm_RUN_CLOCK_REALTIME:
      return RunClock::kRealtime;
    default:
      throw std::invalid_argument("LeaderState.run_clock = " + std::to_string(value) +
                                  ": must be 0 (lockstep) or 1 (realtime)");
  }
}

}  // namespace swarm::dds

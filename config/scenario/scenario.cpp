#include "config/scenario/scenario.h"

#include <cmath>

namespace swarm {

long Scenario::TickCount() const { return std::lround(duration / dt); }
long Scenario::TickOf(double t) const { return std::lround(t / dt); }

const char* FaultActionName(FaultSpec::Action a) {
  switch (a) {
    case FaultSpec::Action::kKill:
      return "kill";
    case FaultSpec::Action::kRestart:
      return "restart";
    case FaultSpec::Action::kStop:
      return "stop";
  }
  return "?";
}

const char* FaultTargetName(FaultSpec::Target t) {
  switch (t) {
    case FaultSpec::Target::kAgent:
      return "agent";
    case FaultSpec::Target::kLeader:
      return "leader";
    case FaultSpec::Target::kCoordinator:
      return "coordinator";
  }
  return "?";
}

}  // namespace swarm

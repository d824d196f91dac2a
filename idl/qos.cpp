#include "idl/qos.h"

namespace swarm::dds {

namespace {
// What the profiles share: a liveliness lease so a killed process is noticed within it,
// and no autodispose so readers see "no writers" rather than "disposed".
Qos BaseQos() {
  Qos qos;
  qos.LivelinessAutomatic(kLivelinessLease).AutodisposeUnregistered(false);
  return qos;
}
}  // namespace

Qos StreamQos(Delivery delivery) {
  Qos qos = BaseQos();
  qos.Volatile();
  if (delivery == Delivery::kReliable) {
    qos.Reliable().KeepLast(kReliableStreamDepth);
  } else {
    qos.BestEffort().KeepLast(1);
  }
  return qos;
}

Qos LockstepStreamQos() {
  Qos qos = BaseQos();
  qos.Reliable(kLockstepMaxBlocking).Volatile().KeepAll();
  return qos;
}

Qos LeaderStateQos(RunClock clock) {
  return clock == RunClock::kLockstep ? LockstepStreamQos() : StreamQos(Delivery::kBestEffort);
}

Qos TargetStateQos(RunClock clock) { return LeaderStateQos(clock); }

Qos SlotQos() {
  Qos qos = BaseQos();
  qos.Reliable().TransientLocal().KeepLast(1);
  return qos;
}

Qos AgentStateQos(RunClock clock) {
  if (clock == RunClock::kRealtime) {
    // Best effort, the freshest sample: see qos.h for what was measured.
    Qos qos = BaseQos();
    qos.BestEffort().Volatile().KeepLast(1).LivelinessManualByTopic(kLivelinessLease);
    return qos;
  }
  Qos qos = LockstepStreamQos();
  qos.LivelinessManualByTopic(kLivelinessLease);
  return qos;
}

Qos AgentStateRecorderQos(RunClock clock) {
  Qos qos = AgentStateQos(clock);
  if (clock == RunClock::kRealtime) qos.KeepLast(kRecorderDepth);
  return qos;
}

Qos AgentStateQos() {
  Qos qos = BaseQos();
  // Manual-by-topic, not automatic: see qos.h (automatic costs O(N^2) at N agents).
  qos.Reliable()
      .Volatile()
      .KeepLast(kReliableStreamDepth)
      .LivelinessManualByTopic(kLivelinessLease);
  return qos;
}

Qos CommandQos() {
  Qos qos = BaseQos();
  qos.Reliable().Volatile().KeepLast(kCommandDepth);
  return qos;
}

}  // namespace swarm::dds

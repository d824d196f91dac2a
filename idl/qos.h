#pragma once
// The QoS of each of swarmform's topics: what every writer and reader of a topic uses, so
// the two match by construction. Built on the generic Qos builder of idl/dds.h.

#include <cstdint>

#include "idl/dds.h"
#include "idl/topics.h"

namespace swarm::dds {

enum class Delivery { kBestEffort, kReliable };

/// Writer liveliness lease on every profile: a killed process is noticed in ~1 s.
inline constexpr dds_duration_t kLivelinessLease = DDS_SECS(1);
/// History depth of reliable streams: a reader may fall this many samples behind (per
/// key) before it loses the oldest. Lockstep readers must check tick continuity.
inline constexpr int32_t kReliableStreamDepth = 256;
/// History depth of the request topics and CommandAck.
inline constexpr int32_t kCommandDepth = 64;
/// How long a lockstep writer may block on a full history before dds_write fails.
inline constexpr dds_duration_t kLockstepMaxBlocking = DDS_SECS(30);

// All profiles are used for both the writer and the reader of a topic, so they match by
// construction; all set a kLivelinessLease liveliness lease and autodispose false.
//
// Liveliness kind: the single-writer topics (leader, target, coordinator, CLI) use
// AUTOMATIC: liveliness follows the process, however rarely it writes. Cyclone asserts it
// with participant messages multicast to every participant, about once per lease, so its
// cost grows with (writers' participants) x (all participants). On AgentState, one writer
// per agent, it was measured (2 cores, N = 100 agents, 10 Hz star, config/cyclonedds.xml)
// to saturate both cores by itself: 195-200% of one core, against 35-41% with
// MANUAL_BY_TOPIC, which AgentState therefore uses: each write asserts liveliness, and only
// to the matched readers.

/// A periodic stream; liveliness automatic. kReliable: keep-last kReliableStreamDepth,
/// every sample in order unless a reader falls that far behind; the writer never blocks
/// on a slow or dead reader. kBestEffort: keep-last 1, the freshest sample only.
Qos StreamQos(Delivery delivery);
/// Lockstep streams: reliable, keep-all, and a writer blocks (up to kLockstepMaxBlocking)
/// while its unacknowledged history is full: a slow reader (the recorder) slows the run
/// down instead of losing ticks, which a lockstep run cannot afford.
Qos LockstepStreamQos();
/// LeaderState: lockstep LockstepStreamQos(); realtime the freshest sample
/// (StreamQos(kBestEffort)). Writer and readers must agree: a reliable reader does not
/// match a best-effort writer. In realtime the final stop = true sample may be lost like
/// any other: the coordinator treats the leader's liveliness loss as the run's end (agents
/// brake after 1 s without samples and keep running).
Qos LeaderStateQos(RunClock clock);
/// TargetState: as LeaderStateQos.
Qos TargetStateQos(RunClock clock);
/// FormationSlot: reliable, transient-local, keep-last 1 per agent: a late or restarted
/// agent gets its current slot from the coordinator's writer (while that writer lives).
Qos SlotQos();
/// AgentState: reliable, volatile, keep-last kReliableStreamDepth per agent, liveliness
/// MANUAL_BY_TOPIC (see above). An agent that goes more than about half a lease without
/// writing (e.g. waiting for a lockstep tick) must call Writer::AssertLiveliness(), or the
/// coordinator sees it as lost.
Qos AgentStateQos();
/// AgentState for a run's clock. Lockstep: LockstepStreamQos() with the same manual-by-topic
/// liveliness (every tick reaches the recorder: the run must be reproducible). Realtime:
/// best effort, keep-last 1, manual-by-topic liveliness: the coordinator's monitor needs
/// each agent's freshest state, and on loopback a sample is lost only when the reader's
/// socket overflows, where reliable repair makes the overload worse. Measured with the
/// agent stepping on the receive thread (scripts/bench_swarm, 20 Hz, N = 100): reliable
/// 0.222 % of a core and 10.0 MB RSS per agent, best effort 0.172 % and 8.9 MB (the
/// reliable writer's acknowledgements and heartbeats wake the event thread every tick).
Qos AgentStateQos(RunClock clock);
/// The coordinator's AgentState reader: AgentStateQos(clock), and in realtime a history of
/// kRecorderDepth samples per agent rather than 1, so that a coordinator that takes a
/// moment to come round (writing its recording) loses no agent's step: the recording is
/// to hold every step (its summary counts the missing ones).
Qos AgentStateRecorderQos(RunClock clock);
inline constexpr int32_t kRecorderDepth = 32;
/// Every request topic and CommandAck (idl/requests.h): reliable, volatile, keep-last
/// kCommandDepth.
Qos CommandQos();

}  // namespace swarm::dds

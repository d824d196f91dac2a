#pragma once
// The coordinator's view of the swarm's health, built only from what agents publish:
// per agent whether it is alive (heard within the lease), when it was last seen, its
// latest errors and controller mode. Middleware-free; the shell feeds it.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "agent/control/formation_controller.h"
#include "agent/control/formation_controller3d.h"

namespace swarm {

struct AgentHealth {
  int id = 0;
  bool seen = false;
  std::int64_t last_seen_ns = 0;  ///< monotonic time of the latest sample
  std::uint64_t tick = 0;
  std::uint32_t epoch = 0;
  double pos_err = 0.0;
  double e_l = 0.0;
  double e_theta = 0.0;
  ControlMode mode = ControlMode::kFeedbackLinearization;
  std::optional<ControlMode3D> mode_3d;  ///< set for the agents of a 3D run (then `mode` is unused)
  /// Remote DDS participants the agent's process reports having discovered (star: 2).
  int participants = 0;
  /// The mode's name, of whichever law the agent runs.
  std::string ModeName() const;
};

class SwarmMonitor {
 public:
  /// `lease_ns`: an agent not heard from for longer is reported not alive.
  SwarmMonitor(int agent_count, std::int64_t lease_ns);

  /// Records agent `id`'s sample (ids 1..agent_count; throws std::out_of_range else).
  void Observe(int id, std::int64_t now_ns, std::uint64_t tick, std::uint32_t epoch, double pos_err,
               double e_l, double e_theta, ControlMode mode);
  /// The same for a 3D agent (e_l, e_theta: what its AgentState carries, |E_xy| and E_z).
  void Observe(int id, std::int64_t now_ns, std::uint64_t tick, std::uint32_t epoch, double pos_err,
               double e_l, double e_theta, ControlMode3D mode);

  /// Records how many participants agent `id` reports having discovered.
  void ObserveParticipants(int id, int participants);

  bool Alive(int id, std::int64_t now_ns) const;
  int AliveCount(std::int64_t now_ns) const;
  /// True if every agent (with `among`: every agent whose flag is set, index id - 1) has
  /// reported a sample of `epoch` or later.
  bool AllReached(std::uint32_t epoch, const std::vector<bool>& among = {}) const;
  /// True if every agent has reported tick `tick` or later.
  bool AllAtTick(std::uint64_t tick) const;
  const std::vector<AgentHealth>& agents() const { return agents_; }

 private:
  /// Agent `id` (1..agent_count); throws std::out_of_range else.
  AgentHealth& Agent(int id);

  std::int64_t lease_ns_;
  std::vector<AgentHealth> agents_;
};

}  // namespace swarm

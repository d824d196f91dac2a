#pragma once
// The coordinator's status: its JSON (what `status --json` prints and a StatusRequest's
// answer carries), the table the CLI and status.txt show, and the run's facts a CLI reads
// back from it to resolve its arguments. No DDS: the daemon hands in what it knows.

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "agent/control/formation_errors.h"
#include "coordinator/plan/membership.h"
#include "coordinator/plan/swarm_monitor.h"

namespace swarm {

/// What the status shows besides the monitor's rows.
struct StatusFacts {
  int agent_count = 0;
  AgentModel model = AgentModel::k2D;
  /// The leader's latest sample, if one has been heard.
  struct Leader {
    std::uint64_t tick = 0;
    double t = 0.0;
    std::uint32_t epoch = 0;
    std::string formation;  ///< of the epoch in force ("?" if unknown)
    bool lost = false;      ///< silent past its lease, or its writer not alive
    double silent_s = 0.0;  ///< since its last sample
  };
  std::optional<Leader> leader;
  std::optional<std::uint32_t> pending_reshape;  ///< the epoch of a reshape in progress
  long bad_samples = 0;
  /// Per agent (index id - 1): member, leaving or lost (Membership); empty: all members.
  std::vector<MemberState> members;
  /// Surveillance runs: the planner's N* (the members cover the target if at least N*).
  std::optional<int> n_star;
};

/// The status JSON: agent_count, model, alive, members (how many are in the formation),
/// lost and leaving (ids), surveillance (n_star, covered) in surveillance runs, leader (or
/// null; with lost and silent_s), pending_reshape (or null), bad_samples and, if
/// `with_agents`, one row per agent (id, alive, member and, once seen, last_seen_s, tick,
/// epoch, pos_err, e_l, e_theta, mode, participants).
nlohmann::json StatusJson(const StatusFacts& facts, const SwarmMonitor& monitor,
                          std::int64_t now_ns, bool with_agents);

/// The status table of a status JSON with agents (3D runs: |E_xy| and E_z columns).
std::string FormatStatus(const nlohmann::json& status);

/// The run as a CLI needs it to check its arguments before sending them.
struct RunFacts {
  int agent_count = 0;
  AgentModel model = AgentModel::k2D;
  std::optional<std::uint64_t> leader_tick;  ///< the leader's latest tick, once heard
};

/// RunFacts read back from a status JSON; nullopt if it lacks them (malformed answer).
std::optional<RunFacts> RunFactsFromStatus(const nlohmann::json& status);

}  // namespace swarm

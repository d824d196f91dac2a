#pragma once
// The command line's arguments resolved and checked before anything is sent: a reshape's
// formation (a built-in name or a formation file, through the scenario loader) for the
// run's agent count and model, and its tick. No DDS: the run's facts come in as RunFacts
// (the coordinator's status answer).

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "coordinator/plan/formation.h"
#include "coordinator/process/status_table.h"

namespace swarm {

/// Why the reshape argument cannot name a formation whatever the run: a path (it has a '/'
/// or ".yaml" in it) to no regular file, "PATH: no such file". nullopt otherwise.
std::optional<std::string> CheckReshapeTarget(const std::string& target);

/// A reshape argument resolved for the run: the formation, or why not.
struct ReshapeResolution {
  std::optional<Formation> formation;
  std::vector<std::string> errors;  ///< one message each; empty when `formation` is set
};

/// Resolves `target` for the run: an existing regular file is a formation file
/// (LoadFormationFile: its messages name the file, line and key), anything else a built-in
/// name (BuiltinFormation, then ValidateFormation), both for run.agent_count agents of
/// run.model. Also refused: a name longer than kMaxFormationName, and `at_tick` < -1 (-1:
/// the next tick; a tick that has passed is for the coordinator to refuse).
ReshapeResolution ResolveReshape(const std::string& target, std::int64_t at_tick,
                                 const RunFacts& run);

}  // namespace swarm

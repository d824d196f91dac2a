#include "coordinator/process/cli_requests.h"

#include <filesystem>
#include <system_error>

#include "config/scenario/scenario_loader.h"

namespace swarm {
namespace {

bool IsRegularFile(const std::string& path) {
  std::error_code ec;
  return std::filesystem::is_regular_file(path, ec);
}

// A built-in name for the run, or why not (one message).
ReshapeResolution Builtin(const std::string& name, const RunFacts& run) {
  ReshapeResolution r;
  std::string why;
  const auto builtin = BuiltinFormation(name, run.agent_count, run.model, &why);
  if (!builtin && !why.empty()) {
    r.errors.push_back("formation '" + name + "': " + why);
    return r;
  }
  if (!builtin) {
    std::string names;
    for (const auto& n : BuiltinFormationNames(run.model)) names += (names.empty() ? "" : ", ") + n;
    r.errors.push_back("unknown formation '" + name + "' (built-in: " + names +
                       "; or a YAML file with slots)");
    return r;
  }
  r.errors = ValidateFormation(*builtin, run.agent_count, name, run.model);
  if (r.errors.empty()) r.formation = *builtin;
  return r;
}

}  // namespace

std::optional<std::string> CheckReshapeTarget(const std::string& target) {
  if (IsRegularFile(target)) return std::nullopt;
  if (target.find('/') != std::string::npos || target.find(".yaml") != std::string::npos) {
    return target + ": no such file";
  }
  return std::nullopt;
}

ReshapeResolution ResolveReshape(const std::string& target, std::int64_t at_tick,
                                 const RunFacts& run) {
  ReshapeResolution r;
  if (auto why = CheckReshapeTarget(target)) {
    r.errors.push_back(*why);
    return r;
  }
  if (IsRegularFile(target)) {
    try {
      r.formation = LoadFormationFile(target, run.agent_count, run.model);
    } catch (const ConfigError& e) {
      r.errors = e.messages();
      return r;
    }
  } else {
    r = Builtin(target, run);
    if (!r.formation) return r;
  }
  if (r.formation->name.size() > kMaxFormationName) {
    r.errors.push_back("formation name '" + r.formation->name + "': at most " +
                       std::to_string(kMaxFormationName) + " characters");
  }
  // A tick that has passed is the run's to refuse (exit 1, with the leader's tick at that
  // moment): the status this CLI read may already be stale.
  if (at_tick < -1) {
    r.errors.push_back("--at-tick " + std::to_string(at_tick) + ": must be a tick >= 0");
  }
  if (!r.errors.empty()) r.formation.reset();
  return r;
}

}  // namespace swarm

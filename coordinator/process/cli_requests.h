#pragma once
// The command line's arguments resolved and checked before anything is sent: a reshape's
// formation (a built-in name or a formation file, through the scenario loader) for the
// run's agent count and model, and its tick. No DDS: the run's facts come in as RunFacts
// (the coordinator's status answer). And where the run is: its domain and discovery mode
// from --domain, $SWARM_DOMAIN or the run record `scripts/swarm up` writes (run.json).

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "coordinator/plan/formation.h"
#include "coordinator/plan/slot_assignment.h"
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
/// `spacing` (reshape --spacing) goes to a built-in name (BuiltinFormation; refused with a
/// formation file, which has its own slots).
ReshapeResolution ResolveReshape(const std::string& target, std::int64_t at_tick,
                                 const RunFacts& run, std::optional<double> spacing = std::nullopt);

/// Why `target` with `spacing` is refused whatever the run, checked before looking for it:
/// a path to no file (CheckReshapeTarget), a name that is not built in for any model (with
/// the known names and a "did you mean"), a spacing CheckSpacing refuses or given with a
/// file or a shape that takes none. nullopt otherwise.
std::optional<std::string> CheckReshapeArguments(const std::string& target,
                                                 std::optional<double> spacing);

/// `reshape --assign NAME`: the policy it names (fixed, min_travel), or nullopt with `why`
/// ("--assign minimal: must be fixed or min_travel; did you mean ...?"), checked before the
/// run is looked for.
std::optional<AssignmentPolicy> ParseAssignOption(const std::string& name, std::string* why);

/// A live run's record: the domain and discovery mode its processes use.
struct RunRecord {
  std::string dir;
  std::uint32_t domain = 0;
  std::string discovery;  ///< "star" or "mesh" ("mesh" when the record has none: older runs)
};

/// The runs folder `scripts/swarm` uses (scripts/swarmtools/paths.py): $SWARM_RUNS_DIR, else
/// `fallback` (the repository's runs/, fixed at build time).
std::string RunsDir(const std::string& fallback);

/// True if `pid` is alive (not a zombie), started at `start_ticks` (/proc/PID/stat's
/// starttime) and runs `binary` (the basename of a word of its command line), as
/// scripts/swarmtools/runs.py's is_ours: a recorded PID may since have been recycled.
bool IsRecordedProcess(long pid, long long start_ticks, const std::string& binary);

/// The live run in `runs_dir`: the one <runs>/current points at if its coordinator is the
/// recorded, running process, else the newest such run (by the coordinator's start time).
/// nullopt, with `why` saying what was found, when there is none.
std::optional<RunRecord> FindLiveRun(const std::string& runs_dir, std::string* why = nullptr);

/// Where a CLI client looks for the coordinator.
struct ClientTarget {
  std::optional<std::uint32_t> domain;   ///< nullopt: $SWARM_DOMAIN (shell::ResolveDomain)
  std::optional<std::string> discovery;  ///< nullopt: $SWARM_DISCOVERY, else star
  std::optional<std::string> run_dir;    ///< set when the run record was used
};

/// --domain if given, else $SWARM_DOMAIN if set, else the live run's record in `runs_dir`
/// (its domain, and its discovery mode unless --discovery is given). nullopt, with `why`
/// ("no swarm running: ..."), when none of them names a domain.
std::optional<ClientTarget> LocateRun(const std::optional<std::uint32_t>& domain,
                                      const std::optional<std::string>& discovery,
                                      const std::string& runs_dir, std::string* why);

/// One command of a command line and its option names ("--speed", "-n").
struct CommandOptions {
  std::string name;
  std::vector<std::string> options;
};

/// Why the command line `args` (without the program's name) is refused before it is parsed,
/// each with a "did you mean" when a known name is near: no command ("a command is required:
/// run, reshape, ..."), an unknown command ("unknown command 'reshap'; did you mean
/// 'reshape'?"), an unknown option of the command ("guide: unknown option '--sped'; did you
/// mean '--speed'?"). Option words are those that start with '-' and are no number or angle
/// ("-2", "-pi/4" are values), up to a "--" word; "--opt=value" is the option "--opt".
/// "-h" and "--help" are known everywhere. nullopt when the words pass (the parser checks
/// the rest).
std::optional<std::string> CheckCommandWords(const std::vector<std::string>& args,
                                             const std::vector<CommandOptions>& commands);

}  // namespace swarm

#include "coordinator/process/cli_requests.h"

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <system_error>

#include "config/scenario/did_you_mean.h"
#include "config/scenario/scalar_text.h"
#include "config/scenario/scenario_loader.h"

namespace swarm {
namespace {

bool IsRegularFile(const std::string& path) {
  std::error_code ec;
  return std::filesystem::is_regular_file(path, ec);
}

// "unknown formation 'X' (built-in: ...; or a YAML file with slots); did you mean 'Y'?"
std::string UnknownFormation(const std::string& name, const std::vector<std::string>& names) {
  return "unknown formation '" + name + "' (built-in: " + JoinNames(names) +
         "; or a YAML file with slots)" + DidYouMean(name, names);
}

// A built-in name for the run, or why not (one message).
ReshapeResolution Builtin(const std::string& name, const RunFacts& run,
                          std::optional<double> spacing) {
  ReshapeResolution r;
  std::string why;
  const auto builtin = BuiltinFormation(name, run.agent_count, run.model, &why, spacing);
  if (!builtin && !why.empty()) {
    r.errors.push_back("formation '" + name + "': " + why);
    return r;
  }
  if (!builtin) {
    r.errors.push_back(UnknownFormation(name, BuiltinFormationNames(run.model)));
    return r;
  }
  r.errors = ValidateFormation(*builtin, run.agent_count, name, run.model);
  if (r.errors.empty()) r.formation = *builtin;
  return r;
}

std::optional<std::string> ReadText(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) return std::nullopt;
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// One run record's coordinator: its pid and start time, if recorded as integers.
struct RecordedCoordinator {
  long pid = 0;
  long long start = 0;
};

std::optional<RecordedCoordinator> CoordinatorOf(const nlohmann::json& run) {
  if (!run.is_object()) return std::nullopt;
  const auto pids = run.find("pids");
  const auto starts = run.find("start_times");
  if (pids == run.end() || starts == run.end() || !pids->is_object() || !starts->is_object()) {
    return std::nullopt;
  }
  const auto pid = pids->find("coordinator");
  const auto start = starts->find("coordinator");
  if (pid == pids->end() || start == starts->end() || !pid->is_number_integer() ||
      !start->is_number_integer()) {
    return std::nullopt;
  }
  return RecordedCoordinator{pid->get<long>(), start->get<long long>()};
}

// The record in `dir` if its coordinator is alive: the record and its start time.
std::optional<std::pair<RunRecord, long long>> LiveRecord(const std::filesystem::path& dir) {
  const std::optional<std::string> text = ReadText(dir / "run.json");
  if (!text) return std::nullopt;
  const nlohmann::json run = nlohmann::json::parse(*text, nullptr, false);
  const std::optional<RecordedCoordinator> coordinator = CoordinatorOf(run);
  if (!coordinator) return std::nullopt;
  const auto domain = run.find("domain");
  if (domain == run.end() || !domain->is_number_integer() || domain->get<long long>() < 0 ||
      domain->get<long long>() > 0xffffffffLL) {
    return std::nullopt;
  }
  std::string discovery = "mesh";  // runs recorded before star discovery had no key
  if (const auto d = run.find("discovery"); d != run.end() && d->is_string()) {
    discovery = d->get<std::string>();
  }
  if (discovery != "star" && discovery != "mesh") return std::nullopt;
  if (!IsRecordedProcess(coordinator->pid, coordinator->start, "swarm-coordinator")) {
    return std::nullopt;
  }
  std::error_code ec;
  const std::filesystem::path canonical = std::filesystem::canonical(dir, ec);
  RunRecord record{ec ? dir.string() : canonical.string(),
                   static_cast<std::uint32_t>(domain->get<long long>()), discovery};
  return std::make_pair(record, coordinator->start);
}

}  // namespace

std::optional<std::string> CheckReshapeTarget(const std::string& target) {
  if (IsRegularFile(target)) return std::nullopt;
  if (target.find('/') != std::string::npos || target.find(".yaml") != std::string::npos) {
    return target + ": no such file";
  }
  return std::nullopt;
}

std::optional<std::string> CheckReshapeArguments(const std::string& target,
                                                 std::optional<double> spacing) {
  if (auto why = CheckReshapeTarget(target)) return why;
  if (IsRegularFile(target)) {
    if (spacing) return "--spacing: only for a built-in name (" + target + " has its own slots)";
    return std::nullopt;
  }
  const std::vector<std::string> names = BuiltinFormationNames(AgentModel::k3D);
  if (std::find(names.begin(), names.end(), target) == names.end()) {
    return UnknownFormation(target, names);
  }
  if (spacing) {
    const std::vector<std::string> spaced = SpacedFormationNames();
    if (std::find(spaced.begin(), spaced.end(), target) == spaced.end()) {
      return "--spacing: " + target + " takes no spacing (its size is its radius)";
    }
    if (auto why = CheckSpacing(*spacing)) return "--" + *why;
  }
  return std::nullopt;
}

ReshapeResolution ResolveReshape(const std::string& target, std::int64_t at_tick,
                                 const RunFacts& run, std::optional<double> spacing) {
  ReshapeResolution r;
  if (auto why = CheckReshapeTarget(target)) {
    r.errors.push_back(*why);
    return r;
  }
  if (IsRegularFile(target)) {
    if (spacing) {
      r.errors.push_back("--spacing: only for a built-in name (" + target + " has its own slots)");
      return r;
    }
    try {
      r.formation = LoadFormationFile(target, run.agent_count, run.model);
    } catch (const ConfigError& e) {
      r.errors = e.messages();
      return r;
    }
  } else {
    r = Builtin(target, run, spacing);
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

std::optional<AssignmentPolicy> ParseAssignOption(const std::string& name, std::string* why) {
  if (auto policy = ParseAssignmentPolicy(name)) return policy;
  if (why) {
    *why = "--assign " + name + ": must be " + JoinNames(AssignmentPolicyNames()) +
           " (fixed: agent i takes slot i; min_travel: least total squared travel)" +
           DidYouMean(name, AssignmentPolicyNames());
  }
  return std::nullopt;
}

std::string RunsDir(const std::string& fallback) {
  const char* env = std::getenv("SWARM_RUNS_DIR");
  return env != nullptr && *env != '\0' ? std::string(env) : fallback;
}

bool IsRecordedProcess(long pid, long long start_ticks, const std::string& binary) {
  if (pid <= 1) return false;
  const std::string proc = "/proc/" + std::to_string(pid);
  const std::optional<std::string> stat = ReadText(proc + "/stat");
  if (!stat) return false;
  // comm (field 2) may hold spaces and parentheses: the fields after it follow the last ')'.
  const std::size_t close = stat->rfind(')');
  if (close == std::string::npos) return false;
  std::istringstream fields(stat->substr(close + 1));
  std::vector<std::string> rest;  // fields 3, 4, ...
  for (std::string f; fields >> f;) rest.push_back(f);
  if (rest.size() < 20) return false;
  const std::string& state = rest[0];
  if (state == "Z" || state == "X" || state == "x") return false;  // no running process
  long start = 0;                                                  // field 22
  if (!ParseLongText(rest[19], &start) || static_cast<long long>(start) != start_ticks) {
    return false;
  }
  const std::optional<std::string> cmdline = ReadText(proc + "/cmdline");
  if (!cmdline) return false;
  std::size_t begin = 0;
  while (begin < cmdline->size()) {
    const std::size_t end = std::min(cmdline->find('\0', begin), cmdline->size());
    if (std::filesystem::path(cmdline->substr(begin, end - begin)).filename() == binary) {
      return true;
    }
    begin = end + 1;
  }
  return false;
}

std::optional<RunRecord> FindLiveRun(const std::string& runs_dir, std::string* why) {
  namespace fs = std::filesystem;
  const auto fail = [&](const std::string& text) -> std::optional<RunRecord> {
    if (why) *why = "no swarm running in " + runs_dir + " (" + text + ")";
    return std::nullopt;
  };
  std::error_code ec;
  if (!fs::is_directory(runs_dir, ec)) return fail("no such folder");
  const fs::path current = fs::path(runs_dir) / "current";
  if (fs::is_directory(current, ec)) {
    if (auto live = LiveRecord(current)) return live->first;
  }
  std::optional<std::pair<RunRecord, long long>> newest;
  for (const fs::directory_entry& entry : fs::directory_iterator(runs_dir, ec)) {
    if (entry.path().filename() == "current" || !entry.is_directory(ec)) continue;
    auto live = LiveRecord(entry.path());
    if (live && (!newest || live->second > newest->second)) newest = std::move(live);
  }
  if (newest) return newest->first;
  return fail("no run there has a live coordinator");
}

std::optional<ClientTarget> LocateRun(const std::optional<std::uint32_t>& domain,
                                      const std::optional<std::string>& discovery,
                                      const std::string& runs_dir, std::string* why) {
  const char* env = std::getenv("SWARM_DOMAIN");
  if (domain || (env != nullptr && *env != '\0')) return ClientTarget{domain, discovery, {}};
  std::string none;
  const std::optional<RunRecord> run = FindLiveRun(runs_dir, &none);
  if (!run) {
    if (why) {
      *why = none +
             "; start one with scripts/swarm up, or name its domain (--domain N or "
             "SWARM_DOMAIN)";
    }
    return std::nullopt;
  }
  // The record is the run's truth: its discovery mode unless --discovery overrides it.
  return ClientTarget{run->domain, discovery ? discovery : run->discovery, run->dir};
}

std::optional<std::string> CheckCommandWords(const std::vector<std::string>& args,
                                             const std::vector<CommandOptions>& commands) {
  std::vector<std::string> names;
  for (const auto& c : commands) names.push_back(c.name);
  const auto is_help = [](const std::string& w) { return w == "-h" || w == "--help"; };
  if (args.empty()) return "a command is required: " + JoinNames(names);
  const std::string& first = args.front();
  if (is_help(first)) return std::nullopt;
  if (first.empty() || first[0] == '-') {
    return "a command comes first (one of " + JoinNames(names) + "), not '" + first + "'";
  }
  const auto command = std::find_if(commands.begin(), commands.end(),
                                    [&](const CommandOptions& c) { return c.name == first; });
  if (command == commands.end()) {
    return "unknown command '" + first + "'" +
           (NearestName(first, names) ? DidYouMean(first, names)
                                      : " (commands: " + JoinNames(names) + ")");
  }
  for (std::size_t i = 1; i < args.size(); ++i) {
    const std::string& word = args[i];
    if (word == "--") break;
    double number = 0.0;
    if (word.size() < 2 || word[0] != '-' || ParseAngleText(word, &number)) continue;
    const std::string option = word.substr(0, word.find('='));
    if (is_help(option)) continue;
    const auto& known = command->options;
    if (std::find(known.begin(), known.end(), option) != known.end()) continue;
    return command->name + ": unknown option '" + option + "'" +
           (NearestName(option, known) ? DidYouMean(option, known)
                                       : " (options: " + JoinNames(known) + ")");
  }
  return std::nullopt;
}

}  // namespace swarm

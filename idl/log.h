#pragma once
// Process logs (layer 2): every process shell logs through spdlog's default logger to
// stderr (the run folder's <role>.log under scripts/swarm), each line with the wall time,
// the level and the process's identity, at the level --log-level (or $SWARM_LOG_LEVEL)
// sets. What a command prints for its user (tables, summaries, CLI errors) is output,
// not log, and stays plain.

#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <optional>
#include <string>
#include <string_view>

namespace swarm::shell {

/// The names --log-level takes: trace, debug, info, warn, error, off.
inline constexpr const char* kLogLevels[] = {"trace", "debug", "info", "warn", "error", "off"};

/// Adds --log-level to `app` (one of kLogLevels; default: $SWARM_LOG_LEVEL, else info).
void AddLogLevelOption(CLI::App& app, std::optional<std::string>& level);

/// Parses a level name; throws std::invalid_argument naming `what`, the value and the
/// names allowed, e.g. "SWARM_LOG_LEVEL = 'loud': must be one of trace, debug, ...".
spdlog::level::level_enum ParseLogLevel(std::string_view text, std::string_view what);

/// The level: --log-level, else $SWARM_LOG_LEVEL, else info. Throws std::invalid_argument
/// on a bad name.
spdlog::level::level_enum ResolveLogLevel(const std::optional<std::string>& level);

/// Makes the default logger write "2026-12-20 15:04:05.123 [info] <identity>: message"
/// lines to stderr at `level`, flushing every line (a killed process loses none).
void StartLogging(const std::string& identity, spdlog::level::level_enum level);

/// A process's log, started on construction (StartLogging at ResolveLogLevel(level)).
struct ProcessLog {
  ProcessLog(const std::string& identity, const std::optional<std::string>& level);
};

}  // namespace swarm::shell

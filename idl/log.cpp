#include "idl/log.h"

#include <spdlog/sinks/stdout_sinks.h>

#include <cstdlib>
#include <stdexcept>

namespace swarm::shell {
namespace {

std::string LevelList() {
  std::string list;
  for (const char* name : kLogLevels) list += (list.empty() ? "" : ", ") + std::string(name);
  return list;
}

}  // namespace

void AddLogLevelOption(CLI::App& app, std::optional<std::string>& level) {
  app.add_option("--log-level", level,
                 "log level: " + LevelList() + " (default: $SWARM_LOG_LEVEL, else info)")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error", "off"}));
}

spdlog::level::level_enum ParseLogLevel(std::string_view text, std::string_view what) {
  const spdlog::level::level_enum levels[] = {spdlog::level::trace, spdlog::level::debug,
                                              spdlog::level::info,  spdlog::level::warn,
                                              spdlog::level::err,   spdlog::level::off};
  for (std::size_t i = 0; i < std::size(kLogLevels); ++i) {
    if (text == kLogLevels[i]) return levels[i];
  }
  throw std::invalid_argument(std::string(what) + " = '" + std::string(text) +
                              "': must be one of " + LevelList());
}

spdlog::level::level_enum ResolveLogLevel(const std::optional<std::string>& level) {
  if (level) return ParseLogLevel(*level, "--log-level");
  const char* env = std::getenv("SWARM_LOG_LEVEL");
  if (env && *env) return ParseLogLevel(env, "SWARM_LOG_LEVEL");
  return spdlog::level::info;
}

void StartLogging(const std::string& identity, spdlog::level::level_enum level) {
  auto logger =
      std::make_shared<spdlog::logger>(identity, std::make_shared<spdlog::sinks::stderr_sink_mt>());
  // %n is the identity (e.g. "swarm-agent 3"), %l the level's full name.
  logger->set_pattern("%Y-%m-%d %H:%M:%S.%e [%l] %n: %v");
  logger->set_level(level);
  logger->flush_on(spdlog::level::trace);
  spdlog::set_default_logger(std::move(logger));
}

ProcessLog::ProcessLog(const std::string& identity, const std::optional<std::string>& level) {
  StartLogging(identity, ResolveLogLevel(level));
}

}  // namespace swarm::shell

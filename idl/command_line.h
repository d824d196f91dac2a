#pragma once
// Parsing a process's command line the same way in every executable (layer 2, CLI11 only).

#include <CLI/CLI.hpp>
#include <optional>

namespace swarm::shell {

/// Parses argv into `app`. Returns std::nullopt when the process should go on, else the
/// exit status after CLI11 printed its message: 0 for --help, 2 for every usage error
/// (CLI11's own codes, 105, 106, 109 ..., say nothing to a script that checks for 2).
inline std::optional<int> ParseCommandLine(CLI::App& app, int argc, char** argv) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  return std::nullopt;
}

}  // namespace swarm::shell

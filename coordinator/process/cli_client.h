#pragma once
// swarm-coordinator reshape | guide | status | stop | remove: the command line as a client of the
// coordinator. Each checks its arguments locally (cli_requests.h), sends its typed request
// and waits for the acknowledgement (idl/requests.h), and prints the outcome. The run is
// found by --domain, $SWARM_DOMAIN or the live run's record (LocateRun). Exit status:
// 0 accepted, 1 refused by the run, 2 bad arguments or no run to find, 3 no coordinator
// or no answer in time.

#include <cstdint>
#include <optional>
#include <string>

namespace swarm {

struct ClientOptions {
  std::optional<std::uint32_t> domain;
  std::optional<std::string> discovery;
  double timeout_s = 5.0;  ///< for the whole command: finding the coordinator and its answers
  std::string runs_dir;    ///< where `scripts/swarm up` records runs (RunsDir)
};

/// `target`: a built-in formation name or a formation file; `at_tick`: -1 for the next tick;
/// `spacing`: a built-in shape's spacing (BuiltinFormation), default the shape's; `assign`:
/// who takes which slot (ParseAssignOption), default the scenario's `assignment`.
int ReshapeCommandLine(const ClientOptions& options, const std::string& target,
                       std::int64_t at_tick, std::optional<double> spacing,
                       const std::optional<std::string>& assign = std::nullopt);
int GuideCommandLine(const ClientOptions& options, double speed, double omega);
int StatusCommandLine(const ClientOptions& options, bool json);
int StopCommandLine(const ClientOptions& options);
/// Agent `id` leaves the formation (checked against the run's agent count first).
int RemoveCommandLine(const ClientOptions& options, int id);

}  // namespace swarm

#pragma once
// A recording read back: the rows a lost coordinator left in agents.csv, leaders.csv and
// events.csv, so that its successor continues the same files (RunRecorder's resume) and
// its summary covers the whole run. Every row is parsed as RunRecorder wrote it; a last
// line without its newline (a write(2) cut at a page boundary by SIGKILL, append_file.h)
// is no row and is cut off; anything else that does not parse is refused with
// FILE:LINE, the column and the rule.

#include <cstddef>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "config/scenario/scenario.h"
#include "sim/record/run_recorder.h"
#include "sim/record/run_samples.h"

namespace swarm {

/// A recording file that cannot be continued; what() is one line, "FILE:LINE: column:
/// rule" (or "FILE: rule").
class RecordingReadError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The first lines of agents.csv, leaders.csv and events.csv as RunRecorder writes them
/// for `scenario` (with their newline).
std::string AgentsCsvHeader(const Scenario& scenario);
std::string LeadersCsvHeader(const Scenario& scenario);
inline constexpr const char* kEventsCsvHeader = "t,event,agent,epoch,detail\n";

struct RecordedAgentRow {
  double t = 0.0;
  AgentSample sample;
};

/// One file's whole rows: how many bytes they take (what follows, a cut line, goes).
struct RecordedFile {
  bool exists = false;
  std::size_t whole_bytes = 0;  ///< 0: not even the header (killed before the first flush)
  bool cut = false;             ///< it ended with a line without its newline
};

struct RecordedRun {
  long agent_rows = 0;
  long leader_rows = 0;
  std::optional<double> last_leader_t;  ///< leaders.csv's last row (it is in time order)
  std::vector<RunEvent> events;         ///< events.csv's rows
  RecordedFile agents_file, leaders_file, events_file;
};

/// Reads `dir`'s agents.csv and leaders.csv (both must exist, with `scenario`'s header)
/// and events.csv (if there), a line at a time: each agents.csv row goes to
/// on_agent_row, in file order, as it is read (a long run's file is not held in memory).
/// Throws RecordingReadError.
RecordedRun ReadRecording(const std::string& dir, const Scenario& scenario,
                          const std::function<void(const RecordedAgentRow&)>& on_agent_row);

/// Parses one agents.csv row of `scenario` (without its newline) into its time and
/// sample, or says why not ("pos_err = x: must be a number"); agent ids must be
/// 1..scenario.AgentCount().
std::optional<std::string> ParseAgentRow(const std::string& line, const Scenario& scenario,
                                         RecordedAgentRow* row);

}  // namespace swarm

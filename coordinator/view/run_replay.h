#pragma once
// A finished run folder as view frames (`swarm-coordinator view RUN_DIR`): one frame per
// leaders.csv row, each agent at its newest agents.csv row up to that time (lockstep
// recordings share the rows' times; realtime ones are sorted by time), the slots of the
// formation in force (summary.json's formation_changes and slots) and the sensor of a
// surveillance run. summary.json is optional (a run stopped before its end has none):
// without it the page has no slots and no footprints, and dt is read from leaders.csv.

#include <string>
#include <vector>

#include "coordinator/view/view_model.h"

namespace swarm::view {

struct RunReplay {
  ViewSetup setup;
  std::vector<ViewFrame> frames;
  std::vector<HistoryRow> history;  ///< every row of the run, history_period apart
};

/// Throws std::runtime_error naming the file (and line) for a missing or malformed file.
RunReplay LoadRunReplay(const std::string& run_dir);

}  // namespace swarm::view

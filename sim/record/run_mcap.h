#pragma once
// run.mcap: a run's recording as an MCAP file Foxglove opens (sim/record/mcap_writer.h is
// the file format). RunRecorder writes it next to agents.csv with the same rows, so
// swarm-sim and the coordinator's DDS recorder both produce it. All messages are JSON
// (message encoding "json", schema encoding "jsonschema"); log and publish time are the
// run time t in ns. Channels:
//
//   /swarm/agents   swarm.AgentState (3D runs: swarm.AgentState3D): one message per
//                   agents.csv row, the fields named as its columns (mode without "+sat",
//                   saturated as its own field, plus the formation epoch)
//   /swarm/leaders  swarm.LeaderState (3D: swarm.LeaderState3D): one per leaders.csv row
//   /scene/agents   foxglove.SceneUpdate: an arrow per agent ("agent/<id>") at its pose,
//                   pointing along the heading (3D: heading and climb angle)
//   /scene/slots    foxglove.SceneUpdate: a cube per agent ("slot/<id>") where the agent
//                   should be: its slot of the formation in force, placed by the latest
//                   leader sample (eq. 2.3); none while VL1 and VL2 coincide
//   /scene/leaders  foxglove.SceneUpdate: VL1 and VL2 as spheres ("vl1", "vl2") and the
//                   segment VL1 -> VL2 ("vl1_vl2")
//
// Frame "world". The scene channels are for the eye: they carry positions rounded to the
// micrometre and at most one update per agent every kScenePeriod of run time; the data
// channels carry every recorded row at full precision.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "config/scenario/scenario.h"
#include "coordinator/plan/formation.h"
#include "leader/structure/virtual_structure.h"
#include "sim/record/mcap_writer.h"
#include "sim/record/run_samples.h"

namespace swarm {

class RunMcap {
 public:
  /// Run time between two scene updates of one agent (and of the leaders), s.
  static constexpr double kScenePeriod = 0.05;

  /// Creates `path` and writes the schemas and channels; throws std::runtime_error
  /// naming the path on failure.
  RunMcap(const std::string& path, const Scenario& scenario);

  /// The formation whose slots /scene/slots shows from now on.
  void BeginFormation(const Formation& formation);
  /// A leaders.csv row.
  void RecordLeaders(double t, const LeaderSnapshot& leaders);
  /// An agents.csv row (read as the scenario's model). `scene` false: the row only, no
  /// scene update (a row that arrived after later ones were written).
  void RecordAgent(double t, const AgentSample& sample, bool scene = true);
  /// Hands every message written so far to the kernel (McapWriter::Flush); the scene
  /// update of the newest instant waits for its next tick.
  void Flush() { writer_.Flush(); }
  /// Writes the last scene update and closes the file (summary, footer).
  void Finish();

 private:
  bool SceneDue(long& last_index, double t) const;
  void FlushScene();

  bool three_d_;
  double marker_size_;  ///< m: arrow length, slot cube edge and leader sphere diameter
  mcap::McapWriter writer_;
  std::uint16_t agents_channel_ = 0;
  std::uint16_t leaders_channel_ = 0;
  std::uint16_t scene_agents_channel_ = 0;
  std::uint16_t scene_slots_channel_ = 0;
  std::uint16_t scene_leaders_channel_ = 0;
  std::optional<Formation> formation_;
  std::optional<LeaderSnapshot> leaders_;
  long leaders_scene_index_ = -1;
  std::vector<long> agent_scene_index_;  ///< per agent: the last scene period drawn
  // The scene entities of the agents recorded at pending_t_ (one tick's agents share a
  // t, so they go out as one SceneUpdate).
  double pending_t_ = 0.0;
  std::vector<std::string> pending_agents_;  ///< serialized SceneEntity objects
  std::vector<std::string> pending_slots_;
};

}  // namespace swarm

#pragma once
// Writes a run's agents.csv, leaders.csv and summary.json (the formats the plots and the
// tests read), and run.mcap with the same rows for Foxglove (sim/record/run_mcap.h). Used by
// swarm-sim and by the recorder of the distributed run, so both produce the same files.
//
// The CSV files and run.mcap grow as rows are recorded: rows are formatted into a buffer
// and handed to the kernel whole (sim/record/append_file.h) at Flush() and whenever a
// file's buffer passes kFlushBytes, so a process killed at any instant leaves files that
// end at a row (a record) and read as they are. summary.json is written at Finish() only.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "config/scenario/scenario.h"
#include "coordinator/plan/formation.h"
#include "leader/structure/virtual_structure.h"
#include "sim/record/append_file.h"
#include "sim/record/run_mcap.h"
#include "sim/record/run_samples.h"
#include "sim/record/surveillance_tally.h"

namespace swarm {

struct AgentSummary {
  int id = 0;
  double final_e_l = 0.0;
  double final_e_theta = 0.0;
  double final_pos_err = 0.0;
  Eigen::Vector3d final_E = Eigen::Vector3d::Zero();  ///< 3D runs: r - r*, m
  double settle_time = SettleTracker::kNever;
  bool member = true;  ///< in the final formation (not lost or left)
};

/// Chapter IV runs: was the target kept under surveillance?
struct SurveillanceSummary {
  bool enabled = false;
  int agents = 0;
  double coverage = 0.0;       ///< fraction of ticks at least one agent saw the target
  double longest_gap_s = 0.0;  ///< longest stretch with nobody seeing it
  double min_speed = 0.0;      ///< over all agents and ticks, m/s
  double max_speed = 0.0;
  long speed_breach_ticks = 0;  ///< agent-ticks outside [v_min, v_max]
};

/// Something that happened to a running swarm (realtime DDS runs): an agent lost, joined
/// or leaving, a re-plan, the leader lost or back. One row of events.csv.
struct RunEvent {
  double t = 0.0;           ///< run time, s (the leader's clock)
  std::string what;         ///< e.g. agent_lost, replan, leader_lost
  int agent = 0;            ///< the agent concerned, 0: none
  std::int64_t epoch = -1;  ///< the formation epoch it concerns, -1: none
  std::string detail;       ///< free text (commas and newlines become spaces in the CSV)
};

/// One formation segment (the initial formation, then each reshape or re-plan): how it
/// ended, over the agents in it.
struct SegmentSummary {
  std::string formation;
  double start = 0.0;  ///< run time the segment began, s
  double end = 0.0;    ///< the last row's run time in it, s
  /// The worst pos_err of its members at its end (their last rows in it), m.
  double worst_end_pos_err = 0.0;
  /// Every member within the tolerance at the end (from then on, without leaving it).
  bool settled = false;
  /// Seconds from `start` until the last member came within the tolerance for good
  /// (NaN when not settled).
  double settle_time = 0.0;
};

struct RunSummary {
  std::string scenario;
  std::vector<SegmentSummary> segments;
  SurveillanceSummary surveillance;
  double wall_time_s = 0.0;
  std::vector<AgentSummary> agents;
  double max_final_pos_err = 0.0;
  bool all_settled = false;
  AgentModel model = AgentModel::k2D;
};

/// A stretch of run time nobody recorded: a coordinator was lost some time after `start`
/// (the newest time written before it) and the one restarted into the run first wrote at
/// `end`.
struct RecordingGap {
  std::optional<double> start;  ///< nullopt: nothing had been written
  std::optional<double> end;    ///< nullopt: nothing was written after it
};

/// How a recording made while a realtime run went on turned out (the coordinator's,
/// sim/record/realtime_recorder.h): summary.json's "recording".
struct StreamedRecordingStats {
  double reorder_window_s = 0.0;  ///< how long a sample waited for earlier ones, run time
  long late_agent_samples = 0;    ///< arrived after later rows were written (written anyway)
  long late_leader_samples = 0;   ///< arrived after later rows were written (left out)
  double max_lag_s = 0.0;         ///< the furthest behind the run's newest time a sample came
  /// Realtime agents number their steps (AgentState.tick): steps of a running agent
  /// process that never reached the recorder (a best-effort sample lost), summed. Steps
  /// inside a gap (below) are not counted: a restarted coordinator counts each agent's
  /// steps from the first sample it hears.
  long missing_agent_steps = 0;
  /// Stretches nobody recorded (a coordinator lost and restarted into the run), in order.
  std::vector<RecordingGap> gaps;
  /// The MCAP files of the recording, in order ("run.mcap", then "run-2.mcap" written by
  /// the first restarted coordinator, ...).
  std::vector<std::string> mcap_files;
};

/// A recording continued by a coordinator restarted into the run (RunRecorder's resume):
/// the formations that came into force before the restart, and the MCAP file to write
/// (the lost coordinator's run.mcap stays as it was left, readable by a stream reader).
struct RecordingResume {
  struct Segment {
    std::uint32_t epoch = 0;
    double t = 0.0;  ///< when it came into force (the recording's t)
    Formation formation;
    std::vector<bool> members;  ///< empty: all
  };
  std::vector<Segment> segments;  ///< in order
  std::string mcap_file;          ///< e.g. "run-2.mcap"
};

/// What a continued recording found in the files (RunRecorder::resumed()).
struct ResumedRecording {
  long agent_rows = 0;   ///< agents.csv rows read back
  long leader_rows = 0;  ///< leaders.csv rows
  long events = 0;       ///< events.csv rows
  /// agents.csv rows out of time order (written late): kept, not replayed into the settle
  /// times and the tally (which had not seen them either).
  long late_rows = 0;
  /// The newest time written in time order (agents.csv, leaders.csv): where the gap
  /// starts; nullopt when nothing was written.
  std::optional<double> newest_t;
  std::vector<std::string> cut_files;  ///< files whose cut last line was removed
};

class RunRecorder {
 public:
  /// Every file is flushed (Flush()) when a CSV file's buffer grows past this.
  static constexpr std::size_t kFlushBytes = 1 << 20;

  /// Creates `dir` if needed and opens the CSV files and run.mcap; throws std::runtime_error naming
  /// the path on failure.
  /// `coverage_dt`: the time one recorded tick stands for (default: the scenario's dt; a
  /// realtime recording's is the leader period): the coverage tally's tick and
  /// summary.json's dt.
  /// `detection_hold_s`: realtime recordings, how long an agent's sensor reading stands
  /// for it (see SurveillanceTally).
  /// `resume`: continue the recording a lost coordinator left in `dir` (a realtime one):
  /// agents.csv, leaders.csv and events.csv are read back (RecordingReadError, naming
  /// FILE:LINE, if a row does not parse; a cut last line is removed) and appended to, the
  /// settle times, the tally and the final rows are rebuilt from agents.csv's rows (with
  /// the formations in force from resume->segments), and the MCAP rows go to
  /// resume->mcap_file. The time between the newest row and the first one recorded next
  /// is a gap: the tally does not count it as ticks nobody saw.
  RunRecorder(const std::string& dir, const Scenario& scenario,
              std::optional<double> coverage_dt = std::nullopt,
              std::optional<double> detection_hold_s = std::nullopt,
              const RecordingResume* resume = nullptr);
  ~RunRecorder();
  RunRecorder(const RunRecorder&) = delete;
  RunRecorder& operator=(const RunRecorder&) = delete;

  /// A formation comes into force at t (call at t = 0 for the initial one too).
  /// `members`: which agents have a slot in it (one flag per agent; empty: all). Only
  /// members count for the summary's final errors and settling.
  void BeginFormation(double t, const Formation& formation, const std::vector<bool>& members = {});
  /// Appends `event` to events.csv (created on the first one, on disk at once) and to
  /// summary.json's "events".
  void NoteEvent(const RunEvent& event);
  /// Every tick; rows are written every scenario.record_every ticks and at the last one.
  /// The agents of one tick must be recorded together (coverage is counted per tick).
  void RecordLeaders(long tick, double t, const LeaderSnapshot& leaders);
  /// `coverage_tick` groups samples into coverage ticks when it differs from `tick`
  /// (realtime recordings, whose agents do not share ticks); -1: the same as tick.
  /// The sample is read as the scenario's model: 3D runs' agents.csv has the columns
  /// t,agent,x,y,z,theta,phi,v,omega,tau,u,ex,ey,ez,pos_err,mode (and leaders.csv the
  /// leaders' z).
  void RecordAgent(long tick, double t, const AgentSample& sample, long coverage_tick = -1);
  /// An agents.csv row (and its run.mcap message) only: a realtime sample that arrived
  /// after later rows were written. The settle times and the coverage tally, which are
  /// fed in time order, do not see it.
  void RecordLateAgent(double t, const AgentSample& sample);
  /// Hands every row recorded so far to the kernel: agents.csv, leaders.csv, run.mcap.
  void Flush();
  /// Writes summary.json and closes the files (run.mcap gets its summary and footer).
  /// `streamed`: a realtime recording's stats, summary.json's "recording".
  RunSummary Finish(double wall_time_s,
                    const std::optional<StreamedRecordingStats>& streamed = std::nullopt);

  /// Set when the recording was continued (the constructor's `resume`).
  const std::optional<ResumedRecording>& resumed() const { return resumed_; }
  /// The events noted so far (a continued recording's include events.csv's earlier rows).
  const std::vector<RunEvent>& events() const { return events_noted_; }

 private:
  void Resume(const RecordingResume& resume);
  void BeginSegment(double t, const Formation& formation, const std::vector<bool>& members);
  /// The settle times, the final row and the tally, for a sample in time order.
  void Observe(long tick, double t, const AgentSample& sample, long coverage_tick);
  bool ShouldWrite(long tick) const;
  void Tally(long tick, double t, const AgentSample& sample, long coverage_tick);
  void WriteRow(double t, const AgentSample& sample);
  void WriteRow3D(double t, const AgentSample& sample);
  /// Flush() once `file`'s buffer has passed kFlushBytes.
  void Bound(const AppendFile& file);

  std::string dir_;
  const Scenario& scenario_;
  std::unique_ptr<AppendFile> agents_;
  std::unique_ptr<AppendFile> leaders_;
  std::unique_ptr<RunMcap> mcap_;
  SettleTracker settle_;
  std::vector<AgentSample> last_;
  std::vector<std::pair<double, Formation>> formations_;
  std::vector<bool> members_;                       ///< of the formation in force; empty: all
  std::vector<std::vector<bool>> segment_members_;  ///< members_ of each of formations_
  std::unique_ptr<AppendFile> events_;
  std::vector<RunEvent> events_noted_;
  std::optional<SurveillanceTally> tally_;
  long tally_tick_ = -1;
  /// A continued recording: the ticks between the last replayed sample and the first new
  /// one are the gap, not ticks nobody saw.
  bool tally_after_gap_ = false;
  double coverage_dt_ = 0.0;
  std::optional<ResumedRecording> resumed_;
};

/// Human summary of a run for stdout.
std::string FormatRunSummary(const RunSummary& summary, double tolerance);

/// Runs scripts/plot_run.py on a run folder; returns the exit status (0 = plots written).
int PlotRun(const std::string& dir);

}  // namespace swarm

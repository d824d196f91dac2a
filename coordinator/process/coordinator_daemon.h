#pragma once
// swarm-coordinator run: the daemon. Publishes the slots of the current formation, watches
// the agents (the status), records the run (DdsRecorder), carries out the scenario's
// scheduled reshapes and serves the CLI's requests (reshape, guide, status, stop),
// relaying to the leader what is the leader's (the epoch switch of a reshape, guide,
// stop), and with --view serves the live view (view_server.h). It journals its state
// (coordinator/journal/coordinator_journal.h) so that, lost, it can be restarted into the
// running realtime run (--resume).

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "config/scenario/scenario.h"
#include "coordinator/journal/coordinator_journal.h"
#include "coordinator/plan/formation.h"
#include "coordinator/plan/membership.h"
#include "coordinator/plan/slot_assignment.h"
#include "coordinator/plan/swarm_monitor.h"
#include "coordinator/process/dds_recorder.h"
#include "coordinator/process/status_table.h"
#include "coordinator/process/view_server.h"
#include "idl/dds.h"
#include "idl/requests.h"
#include "idl/shell.h"
#include "idl/topics.h"

namespace swarm {

class CoordinatorDaemon {
 public:
  /// `run_dir`: where the recording and the journal go (empty: none); `manual_reshapes`:
  /// leave the scenario's reshapes to the CLI; `view_port`: serve the live view on
  /// 127.0.0.1 at this port (0: a free one; its URL goes to stderr and to
  /// RUN_DIR/view.url). `resume`: RUN_DIR's journal, left by a coordinator lost in the
  /// running realtime run: take over from it (epochs, slots, members, the CLI's answers)
  /// and continue the recording; throws JournalError for a journal of another run and
  /// RecordingReadError for a recording that cannot be continued.
  CoordinatorDaemon(const shell::RunOptions& options, const std::string& run_dir,
                    bool manual_reshapes, std::optional<int> view_port = std::nullopt,
                    const CoordinatorJournal* resume = nullptr);

  /// The journal's file in a run folder.
  static std::string JournalPath(const std::string& run_dir) {
    return run_dir + "/coordinator.journal";
  }
  /// Until the leader's last tick (or its loss, or a signal); then writes the recording.
  int Run();

 private:
  // A reshape in progress: slots of `epoch` published, waiting for the leader's answer.
  struct PendingReshape {
    std::uint32_t epoch = 0;
    std::uint64_t leader_request = 0;           ///< our EpochSwitchRequest's id
    std::optional<swarm_RequestHeader> client;  ///< the CLI request to answer, if any
  };

  // The wire in.
  void TakeAgents();
  void TakeLeader();
  void TakeLeaderAnswers();
  // The CLI's requests.
  void ServeRequests();
  void OnReshape(const swarm_ReshapeRequest& r);
  void OnGuide(const swarm_GuideRequest& r);
  void OnStop(const swarm_StopRequest& r);
  void OnRemove(const swarm_RemoveRequest& r);
  // Reshapes, from the CLI or the scenario's schedule, and re-plans for the members: a
  // formation `design` for every agent of the run, planned for the members (`current`:
  // the slots they hold, for a re-plan of the same design), then assigned to them
  // (`assignment`: who takes which slot; nullopt: the scenario's policy).
  void StartReshape(const Formation& design, std::int64_t at_tick,
                    std::optional<swarm_RequestHeader> client, EpochSource source,
                    const Formation* current = nullptr,
                    std::optional<AssignmentPolicy> assignment = std::nullopt);
  // Membership and the leader's health (realtime runs).
  void WatchMembers(std::int64_t now_ns);
  void WatchLeader(std::int64_t now_ns);
  void WatchBraking(int id, double speed, std::int64_t now_ns);
  void Replan(std::optional<swarm_RequestHeader> client);
  /// The run's time now, s: the leader's last t and the time since it was heard.
  double RunTimeNow(std::int64_t now_ns) const;
  void Event(double t, const std::string& what, int agent, std::int64_t epoch,
             const std::string& detail);
  /// The pending reshape answered (by the leader, or `from_leader` false: settled after a
  /// restart).
  void CompleteReshape(const CommandAnswer& leader_answer, bool from_leader = true);
  void RunSchedule();
  void PublishSlots(std::uint32_t epoch, const Formation& f, const std::vector<bool>& members);
  void WriteSlot(int agent_index, std::uint32_t epoch, const Formation& f);
  /// Creates the LeaderState reader: at once when resumed; in a fresh run once the
  /// AgentState reader has matched every agent's writer (or kLeaderSubscribeHoldNs after
  /// the start). See Run().
  void SubscribeToLeader(std::int64_t now);
  // Taking over from a lost coordinator (--resume) and keeping the journal for a successor.
  void ResumeFrom(const CoordinatorJournal& journal);
  /// The recording read back and continued (RunRecorder's resume), the journal appended to.
  void ContinueRecording(const CoordinatorJournal& journal);
  /// Each agent's slot as the lost coordinator's FormationSlot writer last held it (which
  /// died with it): what a restarted agent would have found.
  void RepublishSlots();
  /// The epoch the lost coordinator published last without hearing the leader's answer:
  /// taken if the leader runs it (or a later one), lost with it otherwise.
  void SettleInheritedEpoch(std::uint32_t leader_epoch);
  /// Runs `write` on the journal; a journal that cannot be written is logged and given up
  /// (the run goes on; a restart would then find it behind).
  void WriteJournal(const std::function<void(JournalWriter&)>& write);
  /// Answers a CLI request that changes the swarm (reshape, remove), journaled first.
  void AnswerCli(const swarm_RequestHeader& header, const CommandAnswer& answer);
  /// The run's clock origin, the recording's counts and (resumed) the gap's end, journaled
  /// as they change.
  void WatchRecording(std::int64_t now_ns);
  void StartView(int port);
  // Status and the end.
  StatusFacts Facts() const;
  void Finish(double wall);

  std::string run_dir_;
  bool manual_reshapes_;
  Scenario scenario_;
  shell::RunTiming timing_;
  int n_;
  SwarmMonitor monitor_;
  shell::ProcessSession session_;  ///< signals, domain, participant, stop guard
  dds::Topic<swarm_FormationSlot> slot_topic_;
  dds::Topic<swarm_AgentState> state_topic_;
  dds::Topic<swarm_LeaderState> leader_topic_;
  dds::Writer<swarm_FormationSlot> slot_writer_;
  dds::Reader<swarm_AgentState> state_reader_;
  std::optional<dds::Reader<swarm_LeaderState>> leader_reader_;  ///< SubscribeToLeader
  // Serving the CLI.
  dds::RequestServer server_;
  dds::RequestInbox<swarm_ReshapeRequest> reshape_inbox_;
  dds::RequestInbox<swarm_GuideRequest> guide_inbox_;
  dds::RequestInbox<swarm_StatusRequest> status_inbox_;
  dds::RequestInbox<swarm_StopRequest> stop_inbox_;
  dds::RequestInbox<swarm_RemoveRequest> remove_inbox_;
  // A client of the leader.
  dds::RequestClient leader_;
  dds::RequestOutbox<swarm_EpochSwitchRequest> epoch_outbox_;
  dds::RequestOutbox<swarm_GuideRequest> guide_outbox_;
  dds::RequestOutbox<swarm_StopRequest> stop_outbox_;
  dds::WaitSet waitset_;

  std::optional<DdsRecorder> recorder_;
  std::map<std::uint32_t, Formation> formations_;  ///< by epoch: the slots published
  std::map<std::uint32_t, Formation> designs_;     ///< by epoch: as designed for all agents
  std::map<std::uint32_t, std::vector<bool>> members_by_epoch_;  ///< who has a slot in it
  Membership membership_;
  bool replan_wanted_ = false;
  bool rejoined_ = false;  ///< an agent came back since the last re-plan
  // The leader's health: lost when silent (realtime) or its writer is not alive.
  bool leader_lost_ = false;
  std::int64_t leader_heard_ns_ = 0;
  // While the leader is lost: which members are braked to a standstill (or their v_min).
  std::optional<std::int64_t> braking_since_ns_;
  std::vector<bool> braked_;
  std::vector<RunEvent> events_;  ///< also without a recording, for status.txt
  std::uint32_t next_epoch_ = 1;
  std::size_t next_scheduled_ = 0;
  std::optional<PendingReshape> pending_;
  std::map<std::uint64_t, swarm_RequestHeader> guide_relays_;  ///< our request -> the CLI's
  std::optional<swarm_RequestHeader> stop_client_;
  std::optional<swarm_LeaderState> last_leader_;
  bool leader_stopped_ = false;
  long bad_samples_ = 0;
  std::vector<swarm_AgentState> state_buffer_;
  std::vector<swarm_LeaderState> leader_buffer_;
  // The live view: the model the server reads (declared first: destroyed after it).
  std::unique_ptr<view::LiveView> view_;
  std::unique_ptr<view::ViewServer> view_server_;
  std::vector<std::pair<int, view::AgentView>> view_agents_;  ///< one batch's samples
  // The journal, and what a coordinator restarted into the run (--resume) took over.
  std::optional<JournalWriter> journal_;
  bool resumed_ = false;
  /// A fresh run: since when the LeaderState reader waits for the agents' writers.
  std::optional<std::int64_t> leader_wait_since_;
  /// pending_ is the lost coordinator's last epoch, whose fate the leader's next sample tells.
  bool inherited_epoch_ = false;
  /// The monotonic instant of run time 0 (LeaderState.stamp_ns - t), as last journaled:
  /// the run's time before a restarted coordinator has heard the leader.
  std::optional<std::int64_t> run_start_ns_;
  std::optional<double> gap_start_;  ///< resumed: the newest time the files held
  std::optional<double> gap_end_;    ///< resumed: every member recorded again from here
  std::vector<std::optional<double>> first_heard_t_;  ///< resumed: per agent, its first sample
  StreamedRecordingStats earlier_recording_;  ///< the lost coordinators' counts, gaps, files
  std::string mcap_file_ = "run.mcap";
  JournalRecordingCounts journaled_counts_;
  std::int64_t counts_journaled_ns_ = 0;
};

}  // namespace swarm

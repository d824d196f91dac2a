#pragma once
// swarm-coordinator run: the daemon. Publishes the slots of the current formation, watches
// the agents (the status), records the run (DdsRecorder), carries out the scenario's
// scheduled reshapes and serves the CLI's requests (reshape, guide, status, stop),
// relaying to the leader what is the leader's (the epoch switch of a reshape, guide,
// stop), and with --view serves the live view (view_server.h).

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "config/scenario/scenario.h"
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
  /// `run_dir`: where the recording goes (empty: none); `manual_reshapes`: leave the
  /// scenario's reshapes to the CLI; `view_port`: serve the live view on 127.0.0.1 at
  /// this port (0: a free one; its URL goes to stderr and to RUN_DIR/view.url).
  CoordinatorDaemon(const shell::RunOptions& options, const std::string& run_dir,
                    bool manual_reshapes, std::optional<int> view_port = std::nullopt);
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
                    std::optional<swarm_RequestHeader> client, const char* why = "reshape",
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
  void CompleteReshape(const CommandAnswer& leader_answer);
  void RunSchedule();
  void PublishSlots(std::uint32_t epoch, const Formation& f, const std::vector<bool>& members);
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
  dds::Reader<swarm_LeaderState> leader_reader_;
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
};

}  // namespace swarm

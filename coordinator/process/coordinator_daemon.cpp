#include "coordinator/process/coordinator_daemon.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <utility>

#include "idl/qos.h"
#include "idl/wire.h"

namespace swarm {
namespace {

constexpr std::int64_t kAgentLeaseNs = 1'500'000'000;  // alive if heard within 1.5 s
// Requests to the leader are resent each second until it answers (it answers a resend
// with its first answer).
constexpr std::chrono::milliseconds kLeaderResend{1000};
// Realtime: the leader is lost when silent this long (or its writer's 1 s liveliness
// lease has expired): the agents brake after the same 1 s (agent_main.cpp kLeaderTimeout).
constexpr std::int64_t kLeaderSilenceNs = 1'000'000'000;
// A braking agent counts as at a standstill (or at its band's v_min) within this, m/s.
constexpr double kStandstillSpeed = 0.05;
// Realtime: an agent silent this long is lost (re-planned without). A realtime agent
// reports every leader period; 0.5 s plus five periods is far beyond its scheduling jitter
// (p99 delivery 35 ms at N = 500), and short enough that a surveillance circle with a hole
// is re-spaced before the target slips through it (measured: at 1.5 s, Fig. 16 with a
// spare lost 0.4 s of coverage). A false loss costs two epochs: it rejoins when heard.
std::int64_t AgentLossAfterNs(std::int64_t period_ns) { return 500'000'000 + 5 * period_ns; }
// A restarted coordinator gives every agent this long to be heard before counting a member
// lost: an agent's AgentState writer finds the new reader when the agent re-announces
// itself to the coordinator's fixed address, every 2 s (kSpokeSpdpIntervalS); two of those
// and a second for the match and the first report.
constexpr std::int64_t kRestartHearingNs = 5'000'000'000;
// A fresh run's coordinator waits at most this long for every agent's AgentState writer
// before it subscribes to the leader (Run): the leader's own start timeout is 60 s.
constexpr std::int64_t kLeaderSubscribeHoldNs = 30'000'000'000;
// The recording's counts go to the journal at most this often (they change with samples).
constexpr std::int64_t kCountsJournalPeriodNs = 250'000'000;
// The run's clock origin is journaled again when it moves by more than this (a resumed
// leader's, whose t paused; not the nanoseconds of rounding between two ticks).
constexpr std::int64_t kClockJournalSlackNs = 1'000'000;

std::string Seconds(double t) {
  char text[40];
  std::snprintf(text, sizeof text, "%.3f s", t);
  return text;
}

swarm_RequestHeader HeaderOf(const ClientRequest& r) {
  swarm_RequestHeader h{};
  h.client_id = r.client;
  h.request_id = r.request;
  return h;
}

}  // namespace

CoordinatorDaemon::CoordinatorDaemon(const shell::RunOptions& options, const std::string& run_dir,
                                     bool manual, std::optional<int> view_port,
                                     const CoordinatorJournal* resume)
    : run_dir_(run_dir),
      manual_reshapes_(manual),
      scenario_(shell::LoadRunScenario(options)),
      timing_(shell::TimingOf(options, scenario_)),
      n_(static_cast<int>(scenario_.AgentCount())),
      monitor_(n_, kAgentLeaseNs),
      session_(dds::ProcessRole::kCoordinator, options, "swarm-coordinator"),
      slot_topic_(session_.participant),
      state_topic_(session_.participant),
      leader_topic_(session_.participant),
      slot_writer_(slot_topic_, dds::SlotQos()),
      state_reader_(state_topic_, dds::AgentStateRecorderQos(timing_.clock)),
      server_(session_.participant),
      reshape_inbox_(session_.participant),
      guide_inbox_(session_.participant),
      status_inbox_(session_.participant),
      stop_inbox_(session_.participant),
      remove_inbox_(session_.participant),
      leader_(session_.participant, kLeaderResend),
      epoch_outbox_(session_.participant),
      guide_outbox_(session_.participant, dds::kLeaderGuideTopic),
      stop_outbox_(session_.participant, dds::kLeaderStopTopic),
      waitset_(session_.participant),
      membership_(n_, AgentLossAfterNs(timing_.period_ns)) {
  waitset_.Attach(state_reader_);
  waitset_.Attach(reshape_inbox_.reader());
  waitset_.Attach(guide_inbox_.reader());
  waitset_.Attach(status_inbox_.reader());
  waitset_.Attach(stop_inbox_.reader());
  waitset_.Attach(remove_inbox_.reader());
  waitset_.Attach(leader_.ack_reader());
  waitset_.Attach(session_.stop_guard);
  formations_[0] = scenario_.formation;
  designs_[0] = scenario_.formation;
  members_by_epoch_[0] = std::vector<bool>(static_cast<std::size_t>(n_), true);
  if (resume) {
    ResumeFrom(*resume);
  } else if (!run_dir_.empty()) {
    recorder_.emplace(run_dir_, scenario_, timing_);
    journal_ = JournalWriter::Create(JournalPath(run_dir_),
                                     JournalRun{scenario_.name, n_, options.clock, timing_.dt});
  }
  if (recorder_) {
    recorder_->OnFormation([this](std::uint32_t epoch, double t) {
      WriteJournal([&](JournalWriter& j) { j.InForce(epoch, t); });
    });
  }
  if (view_port) StartView(*view_port);
}

void CoordinatorDaemon::ResumeFrom(const CoordinatorJournal& j) {
  const std::string path = JournalPath(run_dir_);
  if (auto why = JournalRunMismatch(
          j, JournalRun{scenario_.name, n_, timing_.Lockstep() ? "lockstep" : "realtime",
                        timing_.dt})) {
    throw JournalError(path + ": " + *why);
  }
  resumed_ = true;
  first_heard_t_.assign(static_cast<std::size_t>(n_), std::nullopt);
  // The epochs, as published: slots, designs, members; the one still awaiting the
  // leader's answer is pending again, without a request of ours (the leader's next sample
  // tells whether it took it: SettleInheritedEpoch).
  for (const auto& [epoch, e] : j.epochs) {
    formations_[epoch] = e.formation;
    designs_[epoch] = e.design;
    members_by_epoch_[epoch] = e.members;
  }
  next_epoch_ = j.NextEpoch();
  next_scheduled_ = j.scheduled;
  if (j.pending) {
    const JournalEpoch& e = j.epochs.at(*j.pending);
    pending_ = PendingReshape{e.epoch, 0, std::nullopt};
    if (e.client) {
      pending_->client = HeaderOf(*e.client);
      server_.Expect(*pending_->client);
    }
    inherited_epoch_ = true;
  }
  // The CLI's answers: a resend of an answered reshape or remove gets its answer again.
  for (const JournalCliAnswer& a : j.cli_answers) {
    server_.Remember(HeaderOf(a.request), {a.accepted, a.reason, a.payload});
  }
  // Members as journaled; the live agents' states decide the rest (a member not heard
  // within kRestartHearingNs is lost, a lost one heard rejoins).
  membership_.Restore(j.members, shell::MonotonicNs() + kRestartHearingNs);
  replan_wanted_ = true;  // if the membership moved on from the last epoch's members
  run_start_ns_ = j.run_start_ns;
  ContinueRecording(j);

  const std::uint32_t in_force = j.LastAccepted();
  std::string detail = "from " + path.substr(run_dir_.size() + 1) + ": epoch " +
                       std::to_string(in_force) + " (" + formations_.at(in_force).name +
                       ") in force";
  if (j.pending) detail += ", epoch " + std::to_string(*j.pending) + " awaiting the leader";
  detail += "; " + std::to_string(membership_.MemberCount()) + " of " + std::to_string(n_) +
            " agents members; recording gap from t = " +
            (gap_start_ ? Seconds(*gap_start_) : std::string("the start"));
  const ResumedRecording& found = *recorder_->resumed();
  std::string cut;
  for (const std::string& f : found.cut_files) {
    cut += (cut.empty() ? "; cut last line removed from " : ", ") + f;
  }
  spdlog::info(
      "coordinator restarted into the run: {} ({} agents.csv rows ({} late), {} "
      "leaders.csv rows, {} events read back{})",
      detail, found.agent_rows, found.late_rows, found.leader_rows, found.events, cut);
  if (j.dropped_partial_line) spdlog::warn("{}: its cut last line was dropped", path);
  Event(RunTimeNow(shell::MonotonicNs()), "coordinator_restarted", 0, in_force, detail);
}

void CoordinatorDaemon::ContinueRecording(const CoordinatorJournal& j) {
  for (const JournalRecordingCounts& c : j.recording) {
    earlier_recording_.late_agent_samples += c.late_agent_samples;
    earlier_recording_.late_leader_samples += c.late_leader_samples;
    earlier_recording_.missing_agent_steps += c.missing_agent_steps;
    earlier_recording_.max_lag_s = std::max(earlier_recording_.max_lag_s, c.max_lag_s);
  }
  for (const JournalGap& g : j.gaps) earlier_recording_.gaps.push_back({g.start, g.end});
  // A gap still open (a resumed coordinator lost before it wrote): this restart's is the
  // same one.
  if (!earlier_recording_.gaps.empty() && !earlier_recording_.gaps.back().end) {
    earlier_recording_.gaps.pop_back();
  }
  earlier_recording_.mcap_files.push_back("run.mcap");
  for (const std::string& f : j.mcap_files) earlier_recording_.mcap_files.push_back(f);
  // The recording: the same files, appended to; MCAP into a file of its own (the lost
  // one's run.mcap has no footer and is not written again).
  for (int k = 2;; ++k) {
    mcap_file_ = "run-" + std::to_string(k) + ".mcap";
    if (std::count(earlier_recording_.mcap_files.begin(), earlier_recording_.mcap_files.end(),
                   mcap_file_) == 0 &&
        !std::filesystem::exists(run_dir_ + "/" + mcap_file_)) {
      break;
    }
  }
  RecordingResume recording;
  recording.mcap_file = mcap_file_;
  for (const auto& [epoch, t] : j.in_force) {
    recording.segments.push_back({epoch, t, formations_.at(epoch), members_by_epoch_.at(epoch)});
  }
  recorder_.emplace(run_dir_, scenario_, timing_, &recording);
  gap_start_ = recorder_->resumed()->newest_t;
  events_ = recorder_->events();
  journal_ = JournalWriter::Continue(JournalPath(run_dir_), j.whole_bytes);
  WriteJournal([&](JournalWriter& w) { w.Restart(gap_start_, mcap_file_); });
}

void CoordinatorDaemon::StartView(int port) {
  view::ViewSetup setup;
  setup.scenario = scenario_.name;
  setup.model = scenario_.model;
  setup.agent_count = n_;
  setup.dt = timing_.dt;
  setup.duration = scenario_.duration;
  setup.lockstep = timing_.Lockstep();
  if (scenario_.surveillance.enabled) setup.sensor = scenario_.surveillance.sensor;
  setup.lease_ns = kAgentLeaseNs;
  view_ = std::make_unique<view::LiveView>(setup, shell::MonotonicNs());
  view_server_ = std::make_unique<view::ViewServer>(*view_, port);
  const std::string url = view_server_->Url();
  spdlog::info("view: {}", url);
  if (!run_dir_.empty()) {
    // Written whole, then renamed: the launcher never reads half a URL.
    const std::string path = run_dir_ + "/view.url";
    std::ofstream(path + ".tmp") << url << "\n";
    if (std::rename((path + ".tmp").c_str(), path.c_str()) != 0) {
      spdlog::error("cannot write {}", path);
    }
  }
}

int CoordinatorDaemon::Run() {
  const auto start = shell::MonotonicNs();
  // A fresh run: this coordinator subscribes to the leader only once its AgentState reader
  // knows every agent's writer. The leader starts the run (tick 0) only once this reader,
  // and every agent's, has matched its writer, so the agents' first reports, the initial
  // states at t = 0, cannot come from a writer the recorder does not know yet: a reader
  // takes samples only from the writers it has discovered (each agent, for its part, waits
  // until its writer knows this reader). Holding the slots back instead (until each
  // agent's writer was known) slowed the start of 500 agents from 18-29 s to 34-38 s:
  // live writes of the slot topic, which every agent reads, in place of its history.
  // Restarted: the slots as the lost writer held them, once the epoch it left pending is
  // settled (the leader's next sample); the run is under way, the leader subscribed to.
  if (!resumed_) {
    PublishSlots(0, scenario_.formation, members_by_epoch_[0]);
    leader_wait_since_ = start;
  } else {
    SubscribeToLeader(start);
    if (!inherited_epoch_) RepublishSlots();
  }
  bool leader_seen = false;
  while (!session_.signals.StopRequested() && !leader_stopped_) {
    waitset_.Wait(leader_reader_ ? DDS_MSECS(100) : DDS_MSECS(20));
    SubscribeToLeader(shell::MonotonicNs());
    TakeAgents();
    TakeLeader();
    if (recorder_) recorder_->Poll(shell::MonotonicNs());
    WatchRecording(shell::MonotonicNs());
    leader_seen = leader_seen || last_leader_;
    TakeLeaderAnswers();
    leader_.ResendDue();
    ServeRequests();
    const std::int64_t now = shell::MonotonicNs();
    WatchLeader(now);
    WatchMembers(now);
    RunSchedule();
    // Lockstep: a leader that vanished without its stop sample ends the run (it cannot
    // be resumed: swarm-sim's ticks are gone). Realtime: the swarm waits for a restarted
    // leader (status: leader lost) until stopped.
    if (timing_.Lockstep() && leader_seen && leader_reader_->SubscriptionMatchedCount() == 0) {
      spdlog::warn("the leader is gone; finishing");
      break;
    }
  }
  // The agents answer the leader's last tick after it has gone out: collect those
  // answers (bounded) so the recording ends where swarm-sim's does. In realtime the
  // agents count their own ticks; take what is in flight for a moment.
  if (leader_stopped_ && last_leader_) {
    const bool lockstep = timing_.Lockstep();
    const std::int64_t until = shell::MonotonicNs() + (lockstep ? DDS_SECS(5) : DDS_MSECS(300));
    while (!session_.signals.StopRequested() && shell::MonotonicNs() < until &&
           !(lockstep && monitor_.AllAtTick(last_leader_->tick))) {
      waitset_.Wait(DDS_MSECS(50));
      TakeAgents();
    }
  }
  Finish(static_cast<double>(shell::MonotonicNs() - start) * 1e-9);
  return 0;
}

// ---- the wire in ----

void CoordinatorDaemon::TakeAgents() {
  const std::int64_t now = shell::MonotonicNs();
  state_reader_.Take(state_buffer_, 1024);
  view_agents_.clear();
  for (const auto& s : state_buffer_) {
    if (auto why = wire::ValidateAgentState(s, static_cast<std::uint32_t>(n_), scenario_.model)) {
      ++bad_samples_;
      if (bad_samples_ <= 10) spdlog::warn("dropped: {}", *why);
      continue;
    }
    const wire::AgentObservation o = wire::AgentStateFromWire(s, scenario_.model);
    const AgentTickReport& r = o.report;
    if (r.model == AgentModel::k3D) {
      monitor_.Observe(r.id, now, o.tick, r.epoch, r.control_3d.pos_err, r.control.errors.e_l,
                       r.control.errors.e_theta, r.control_3d.mode);
    } else {
      monitor_.Observe(r.id, now, o.tick, r.epoch, r.control.pos_err, r.control.errors.e_l,
                       r.control.errors.e_theta, r.control.mode);
    }
    monitor_.ObserveParticipants(r.id, s.participants);
    if (resumed_ && !first_heard_t_[static_cast<std::size_t>(r.id - 1)]) {
      first_heard_t_[static_cast<std::size_t>(r.id - 1)] = o.t;
    }
    WatchBraking(r.id, r.model == AgentModel::k3D ? r.state_3d.v : r.state.v, now);
    if (recorder_) recorder_->AddAgent(o);
    if (view_) {
      const bool three_d = r.model == AgentModel::k3D;
      view::AgentView v;
      v.tick = o.tick;
      v.t = o.t;
      v.x = three_d ? r.state_3d.x : r.state.x;
      v.y = three_d ? r.state_3d.y : r.state.y;
      v.theta = three_d ? r.state_3d.theta : r.state.theta;
      v.pos_err = three_d ? r.control_3d.pos_err : r.control.pos_err;
      v.detected = r.detected;
      view_agents_.emplace_back(r.id, v);
    }
  }
  if (view_ && !state_buffer_.empty()) {
    view_->Update([&](view::ViewModel& m) {
      for (const auto& [id, v] : view_agents_) m.ObserveAgent(id, v, now);
      m.Advance(now);
    });
  }
}

void CoordinatorDaemon::TakeLeader() {
  if (!leader_reader_) return;
  leader_reader_->Take(leader_buffer_, 1024);
  for (const auto& s : leader_buffer_) {
    if (auto why = wire::ValidateLeaderState(s)) {
      ++bad_samples_;
      spdlog::warn("dropped leader sample: {}", *why);
      continue;
    }
    if (inherited_epoch_) SettleInheritedEpoch(s.epoch);
    const auto f = formations_.find(s.epoch);
    if (f == formations_.end()) {
      ++bad_samples_;
      spdlog::warn("leader sample of unknown epoch {} dropped", s.epoch);
      continue;
    }
    leader_heard_ns_ = shell::MonotonicNs();
    if (!timing_.Lockstep()) {
      // Realtime: the stamp is the instant the tick describes, so stamp - t is when run
      // time 0 was (a resumed leader's moves by its outage).
      const std::int64_t run_start = s.stamp_ns - std::llround(s.t * 1e9);
      if (!run_start_ns_ || std::abs(run_start - *run_start_ns_) > kClockJournalSlackNs) {
        run_start_ns_ = run_start;
        WriteJournal([&](JournalWriter& j) { j.Clock(run_start); });
      }
    }
    if (leader_lost_) {
      leader_lost_ = false;
      braking_since_ns_.reset();
      spdlog::info("the leader is back at tick {}, t = {:.3f} s", s.tick, s.t);
      Event(s.t, "leader_back", 0, s.epoch, "tick " + std::to_string(s.tick));
    }
    if (recorder_) recorder_->AddLeader(s, f->second, members_by_epoch_[s.epoch]);
    if (view_) {
      const view::LeaderView l = view::LeaderViewOf(s.tick, s.epoch, wire::SnapshotFromWire(s));
      view_->Update([&](view::ViewModel& m) {
        m.ObserveLeader(l);
        m.Advance(shell::MonotonicNs());
      });
    }
    if (!last_leader_ || s.tick >= last_leader_->tick) last_leader_ = s;
    if (s.stop) leader_stopped_ = true;
  }
}

void CoordinatorDaemon::TakeLeaderAnswers() {
  leader_.TakeAnswers([this](std::uint64_t request, const CommandAnswer& answer) {
    if (const auto relay = guide_relays_.find(request); relay != guide_relays_.end()) {
      server_.Answer(relay->second,
                     {answer.accepted, answer.accepted ? "" : "leader: " + answer.reason, ""});
      guide_relays_.erase(relay);
    }
    // (The leader's answer to a stop needs no action: its stop sample ends the loop and
    // Finish answers the CLI.)
    if (pending_ && request == pending_->leader_request) CompleteReshape(answer);
  });
}

// ---- the CLI's requests ----

void CoordinatorDaemon::ServeRequests() {
  server_.Serve(reshape_inbox_, [this](const swarm_ReshapeRequest& r) { OnReshape(r); });
  server_.Serve(guide_inbox_, [this](const swarm_GuideRequest& r) { OnGuide(r); });
  server_.Serve(status_inbox_, [this](const swarm_StatusRequest& r) {
    server_.Answer(
        r.header, {true, "", StatusJson(Facts(), monitor_, shell::MonotonicNs(), r.agents).dump()});
  });
  server_.Serve(stop_inbox_, [this](const swarm_StopRequest& r) { OnStop(r); });
  server_.Serve(remove_inbox_, [this](const swarm_RemoveRequest& r) { OnRemove(r); });
}

void CoordinatorDaemon::OnReshape(const swarm_ReshapeRequest& r) {
  auto refuse = [&](const std::string& why) {
    spdlog::warn("refused reshape: {}", why);
    AnswerCli(r.header, {false, why, ""});
  };
  // The CLI checked all of this for the run; the wire is not trusted, and time has passed.
  if (pending_) {
    return refuse("another reshape (epoch " + std::to_string(pending_->epoch) + ") is in progress");
  }
  if (auto why = wire::ValidateReshape(r, n_, scenario_.model)) return refuse(*why);
  const wire::ReshapeCommand c = wire::ReshapeFromWire(r);
  if (c.at_tick >= 0 && last_leader_ &&
      static_cast<std::uint64_t>(c.at_tick) <= last_leader_->tick) {
    return refuse("tick " + std::to_string(c.at_tick) + " has passed (the leader is at tick " +
                  std::to_string(last_leader_->tick) + ")");
  }
  StartReshape(c.formation, c.at_tick, r.header, EpochSource::kCli, nullptr, c.assignment);
}

void CoordinatorDaemon::OnGuide(const swarm_GuideRequest& r) {
  // CLI clients discover only the coordinator (star discovery): it relays guide to the
  // leader and answers with the leader's verdict.
  swarm_GuideRequest relay{};
  relay.speed = r.speed;
  relay.omega = r.omega;
  guide_relays_[leader_.Send(guide_outbox_, relay)] = r.header;
}

void CoordinatorDaemon::OnStop(const swarm_StopRequest& r) {
  stop_client_ = r.header;
  leader_.Send(stop_outbox_, swarm_StopRequest{});
  // No leader yet, or it is lost: nobody would send the stop sample; finish at once.
  if (!last_leader_ || leader_lost_) leader_stopped_ = true;
}

void CoordinatorDaemon::OnRemove(const swarm_RemoveRequest& r) {
  auto refuse = [&](const std::string& why) {
    spdlog::warn("refused remove: {}", why);
    AnswerCli(r.header, {false, why, ""});
  };
  const long id = static_cast<long>(r.agent);
  if (id < 1 || id > n_) {
    return refuse("agent " + std::to_string(id) + ": the run has agents 1.." + std::to_string(n_));
  }
  if (timing_.Lockstep()) {
    return refuse("a lockstep run cannot change its members (swarm-sim would differ)");
  }
  if (pending_) {
    return refuse("a reshape (epoch " + std::to_string(pending_->epoch) +
                  ") is in progress; try again");
  }
  if (!membership_.IsMember(static_cast<int>(id))) {
    return refuse("agent " + std::to_string(id) + " is not in the formation (" +
                  MemberStateName(membership_.State(static_cast<int>(id))) + ")");
  }
  if (membership_.MemberCount() == 1)
    return refuse("agent " + std::to_string(id) + " is the last one");
  membership_.Leave(static_cast<int>(id));
  WriteJournal([&](JournalWriter& j) { j.Member(static_cast<int>(id), MemberState::kLeaving); });
  spdlog::info("agent {} leaves the formation", id);
  Event(RunTimeNow(shell::MonotonicNs()), MembershipChangeName(MembershipChange::Kind::kLeaving),
        static_cast<int>(id), -1, "removed from the CLI");
  // The answer waits for the leader to put the re-planned epoch in force.
  Replan(r.header);
}

// ---- reshapes ----

void CoordinatorDaemon::StartReshape(const Formation& design, std::int64_t at_tick,
                                     std::optional<swarm_RequestHeader> client, EpochSource source,
                                     const Formation* current,
                                     std::optional<AssignmentPolicy> assignment) {
  const char* why = source == EpochSource::kReplan ? "replan" : "reshape";
  const std::uint32_t epoch = next_epoch_++;
  // Lockstep runs keep every agent (a lost one ends the run); realtime runs give slots to
  // the members, and re-plan the formation for them by the scenario's policy
  // (membership.h): `keep` leaves the design's slots where they are.
  const std::vector<bool> members = timing_.Lockstep()
                                        ? std::vector<bool>(static_cast<std::size_t>(n_), true)
                                        : membership_.Mask();
  RespacedFormation plan{design, RespaceRule::kKept};
  if (scenario_.on_agent_loss == AgentLossPolicy::kRespace) {
    plan = RespaceFormation(design, members, scenario_.model, current);
  }
  // Who takes which slot, from the slots of the epoch before (in force, or accepted to be):
  // the same pure function of the same formations as swarm-sim's (simulation.cpp); among
  // the members only.
  const Formation f = AssignFormation(formations_.at(epoch - 1), plan.formation,
                                      assignment.value_or(scenario_.assignment), members);
  designs_[epoch] = design;
  formations_[epoch] = f;
  members_by_epoch_[epoch] = members;
  // In the journal before any agent or the leader can hear of the epoch.
  WriteJournal([&](JournalWriter& j) {
    JournalEpoch e{epoch, source, design, f, members, std::nullopt};
    if (client) e.client = ClientRequest{client->client_id, client->request_id};
    j.Epoch(e);
  });
  PublishSlots(epoch, f, members);
  swarm_EpochSwitchRequest request{};
  request.epoch = epoch;
  request.at_tick = at_tick;
  pending_ = PendingReshape{epoch, leader_.Send(epoch_outbox_, request), client};
  const int m = static_cast<int>(std::count(members.begin(), members.end(), true));
  std::string detail = design.name + " for " + std::to_string(m) + " of " + std::to_string(n_) +
                       " agents (" + RespaceRuleName(plan.rule) + ")";
  if (scenario_.surveillance.enabled) {
    // Chapter IV: N* UAVs on the circle cover the target (eq. 4.13); fewer leave gaps.
    const int n_star = scenario_.surveillance.n_star;
    detail += m >= n_star
                  ? "; covered: " + std::to_string(m) + " >= N* = " + std::to_string(n_star)
                  : "; NOT covered: " + std::to_string(m) + " < N* = " + std::to_string(n_star);
  }
  spdlog::info("{} to {} as epoch {} (from tick {}): {}", why, design.name, epoch, at_tick, detail);
  if (std::string(why) != "reshape" || m < n_) {
    Event(RunTimeNow(shell::MonotonicNs()), why, 0, epoch, detail);
  }
}

void CoordinatorDaemon::Replan(std::optional<swarm_RequestHeader> client) {
  const std::uint32_t current = next_epoch_ - 1;
  replan_wanted_ = false;
  StartReshape(designs_.at(current), -1, client, EpochSource::kReplan, &formations_.at(current));
}

// ---- membership and the leader's health ----

double CoordinatorDaemon::RunTimeNow(std::int64_t now_ns) const {
  // Restarted and not yet heard the leader: the run's clock as its last samples set it.
  if (!last_leader_) {
    return run_start_ns_ && !timing_.Lockstep()
               ? static_cast<double>(now_ns - *run_start_ns_) * 1e-9
               : 0.0;
  }
  return last_leader_->t +
         static_cast<double>(std::max<std::int64_t>(now_ns - leader_heard_ns_, 0)) * 1e-9;
}

void CoordinatorDaemon::Event(double t, const std::string& what, int agent, std::int64_t epoch,
                              const std::string& detail) {
  RunEvent e{t, what, agent, epoch, detail};
  events_.push_back(e);
  if (recorder_) recorder_->NoteEvent(e);
}

void CoordinatorDaemon::WatchMembers(std::int64_t now) {
  // Lockstep runs cannot lose an agent (the leader ends the run naming it), and nobody is
  // lost before the run has begun (an agent removed before it has left, though).
  if (timing_.Lockstep()) return;
  for (const MembershipChange& c : membership_.Update(monitor_, now, last_leader_.has_value())) {
    const char* what = MembershipChangeName(c.kind);
    std::string detail;
    switch (c.kind) {
      case MembershipChange::Kind::kLost:
        detail =
            "silent for " + std::to_string(AgentLossAfterNs(timing_.period_ns) / 1'000'000) + " ms";
        spdlog::warn("agent {} lost: {}", c.id, detail);
        break;
      case MembershipChange::Kind::kRejoined:
        detail = "heard again";
        spdlog::info("agent {} joins the formation", c.id);
        break;
      default:
        detail = "its process has stopped";
        spdlog::info("agent {} has left", c.id);
        break;
    }
    WriteJournal([&](JournalWriter& j) {
      j.Member(c.id, c.kind == MembershipChange::Kind::kRejoined ? MemberState::kMember
                                                                 : MemberState::kLost);
    });
    Event(RunTimeNow(now), what, c.id, -1, detail);
    // A loss re-plans by the policy; an agent back always gets a slot of the epoch in force
    // (restarted, it holds only an older one), `keep` too.
    if ((c.kind == MembershipChange::Kind::kLost &&
         scenario_.on_agent_loss == AgentLossPolicy::kRespace) ||
        c.kind == MembershipChange::Kind::kRejoined) {
      replan_wanted_ = true;
      rejoined_ = rejoined_ || c.kind == MembershipChange::Kind::kRejoined;
    }
  }
  if (!replan_wanted_ || pending_ || !last_leader_) return;
  replan_wanted_ = false;
  const bool rejoined = std::exchange(rejoined_, false);
  if (!rejoined && members_by_epoch_.at(next_epoch_ - 1) == membership_.Mask()) return;
  if (membership_.MemberCount() == 0) return;
  Replan(std::nullopt);
}

void CoordinatorDaemon::WatchLeader(std::int64_t now) {
  if (!leader_reader_ || !last_leader_ || leader_lost_ || leader_stopped_) return;
  // A lockstep leader may hold for a long time (waiting for the slowest agent or a
  // reshape's epoch): there only its writer's liveliness says it is gone.
  const bool silent = !timing_.Lockstep() && now - leader_heard_ns_ > kLeaderSilenceNs;
  const bool gone = leader_reader_->LivelinessChanged().alive_count == 0;
  if (!silent && !gone) return;
  leader_lost_ = true;
  braking_since_ns_ = leader_heard_ns_;
  braked_.assign(static_cast<std::size_t>(n_), false);
  const std::string detail = "last tick " + std::to_string(last_leader_->tick) +
                             (gone ? "; its writer is not alive" : "; silent for 1 s");
  spdlog::warn("leader lost: {}", detail);
  Event(RunTimeNow(now), "leader_lost", 0, last_leader_->epoch, detail);
}

void CoordinatorDaemon::WatchBraking(int id, double speed, std::int64_t now) {
  if (!braking_since_ns_) return;
  // A UAV with a speed band brakes to v_min, never below (docs/design.md section 5).
  const double v_min = scenario_.model == AgentModel::k3D ? scenario_.controller_3d.limits.v_min
                                                          : scenario_.controller.limits.v_min;
  const double floor = std::isfinite(v_min) ? std::max(v_min, 0.0) : 0.0;
  braked_[static_cast<std::size_t>(id - 1)] = std::abs(speed) <= floor + kStandstillSpeed;
  for (int i = 1; i <= n_; ++i) {
    if (membership_.IsMember(i) && monitor_.Alive(i, now) &&
        !braked_[static_cast<std::size_t>(i - 1)]) {
      return;
    }
  }
  const double after = static_cast<double>(now - *braking_since_ns_) * 1e-9;
  char detail[96];
  std::snprintf(detail, sizeof detail, "every member at %s %.2f s after the leader's last sample",
                floor > 0.0 ? "its v_min" : "a standstill", after);
  spdlog::info("{}", detail);
  Event(RunTimeNow(now), "braked", 0, -1, detail);
  braking_since_ns_.reset();
}

void CoordinatorDaemon::CompleteReshape(const CommandAnswer& leader_answer, bool from_leader) {
  const bool accepted = leader_answer.accepted;
  WriteJournal([&](JournalWriter& j) {
    j.LeaderAnswer(pending_->epoch, accepted, accepted ? "" : leader_answer.reason);
  });
  if (pending_->client) {
    const std::string reason = (from_leader ? "leader: " : "") + leader_answer.reason;
    AnswerCli(*pending_->client, {accepted, accepted ? "" : reason,
                                  accepted ? "epoch " + std::to_string(pending_->epoch) : ""});
  }
  if (!accepted) {
    // The slots of the refused epoch stay unused; the next reshape reuses its number so the
    // leader's epoch sequence has no gap.
    formations_.erase(pending_->epoch);
    designs_.erase(pending_->epoch);
    members_by_epoch_.erase(pending_->epoch);
    next_epoch_ = pending_->epoch;
    spdlog::warn("leader refused epoch {}: {}", pending_->epoch, leader_answer.reason);
  }
  pending_.reset();
}

// Scheduled reshapes of the scenario: the next one starts once every agent runs the
// current epoch (so no agent can miss a slot); the leader lands it on its tick.
void CoordinatorDaemon::RunSchedule() {
  if (manual_reshapes_ || pending_ || next_scheduled_ >= scenario_.reshapes.size()) return;
  const std::uint32_t current = next_epoch_ - 1;
  if (!monitor_.AllReached(current, members_by_epoch_.at(current))) return;
  const FormationChange& change = scenario_.reshapes[next_scheduled_];
  const bool lockstep = timing_.Lockstep();
  if (!lockstep && (!last_leader_ || last_leader_->t + 1e-9 < change.t)) return;
  ++next_scheduled_;
  StartReshape(change.formation, lockstep ? timing_.TickOf(change.t) : -1, std::nullopt,
               EpochSource::kSchedule);
}

void CoordinatorDaemon::SubscribeToLeader(std::int64_t now) {
  if (leader_reader_) return;
  if (leader_wait_since_) {
    const std::uint32_t known = state_reader_.SubscriptionMatchedCount();
    const bool waited_long = now - *leader_wait_since_ >= kLeaderSubscribeHoldNs;
    if (known < static_cast<std::uint32_t>(n_) && !waited_long) return;
    if (known < static_cast<std::uint32_t>(n_)) {
      spdlog::warn(
          "{} of {} agents' AgentState writers known after {:.0f} s; subscribing to the "
          "leader",
          known, n_, static_cast<double>(kLeaderSubscribeHoldNs) * 1e-9);
    }
  }
  leader_reader_.emplace(leader_topic_, dds::LeaderStateQos(timing_.clock));
  waitset_.Attach(*leader_reader_);
}

void CoordinatorDaemon::WriteSlot(int agent_index, std::uint32_t epoch, const Formation& f) {
  slot_writer_.Write(wire::SlotToWire(static_cast<std::uint32_t>(agent_index + 1), epoch, f.name,
                                      f.slots[static_cast<std::size_t>(agent_index)]));
}

void CoordinatorDaemon::PublishSlots(std::uint32_t epoch, const Formation& f,
                                     const std::vector<bool>& members) {
  if (view_) view_->Update([&](view::ViewModel& m) { m.ObserveFormation(epoch, f); });
  for (int i = 0; i < n_; ++i) {
    // A non-member keeps its last slot in the writer's history: restarted, it starts from
    // that one, is heard, and is given a slot of its own in a new epoch.
    if (!members[static_cast<std::size_t>(i)]) continue;
    WriteSlot(i, epoch, f);
  }
}

// ---- the journal and a restart ----

void CoordinatorDaemon::WriteJournal(const std::function<void(JournalWriter&)>& write) {
  if (!journal_) return;
  try {
    write(*journal_);
  } catch (const std::exception& e) {
    spdlog::error(
        "{}; the journal is given up: a coordinator restarted into this run would "
        "not know what followed",
        e.what());
    journal_.reset();
  }
}

void CoordinatorDaemon::AnswerCli(const swarm_RequestHeader& header, const CommandAnswer& answer) {
  WriteJournal([&](JournalWriter& j) {
    j.CliAnswer({ClientRequest{header.client_id, header.request_id}, answer.accepted, answer.reason,
                 answer.payload});
  });
  server_.Answer(header, answer);
}

void CoordinatorDaemon::RepublishSlots() {
  const std::vector<std::uint32_t> last = LastSlotEpochs(members_by_epoch_, n_);
  for (int i = 0; i < n_; ++i) {
    const std::uint32_t epoch = last[static_cast<std::size_t>(i)];
    WriteSlot(i, epoch, formations_.at(epoch));
  }
  const std::uint32_t current = next_epoch_ - 1;
  if (view_) {
    view_->Update(
        [&](view::ViewModel& m) { m.ObserveFormation(current, formations_.at(current)); });
  }
}

void CoordinatorDaemon::SettleInheritedEpoch(std::uint32_t leader_epoch) {
  inherited_epoch_ = false;
  const std::uint32_t epoch = pending_->epoch;
  // The leader switches to an epoch at its next tick once it has taken it, and the
  // restart took seconds: a leader still at an older epoch never had the request.
  const bool taken = leader_epoch >= epoch;
  spdlog::info("epoch {}, published before the restart: {} (the leader is at epoch {})", epoch,
               taken ? "taken by the leader" : "never reached the leader; dropped", leader_epoch);
  CompleteReshape(
      {taken, taken ? "" : "the coordinator was restarted before the leader had it; send it again",
       ""},
      /*from_leader=*/false);
  RepublishSlots();
}

void CoordinatorDaemon::WatchRecording(std::int64_t now) {
  if (!recorder_) return;
  if (resumed_ && !gap_end_) {
    // The gap ends when every member is recorded again: the newest of the members' first
    // samples since the restart (each agent finds the new reader at its own next
    // announcement, up to 2 s apart). Rows of the agents heard earlier fall inside it and
    // are kept. Members never heard are lost after kRestartHearingNs and drop out.
    std::optional<double> end;
    bool all_heard = last_leader_.has_value();
    for (int i = 0; i < n_ && all_heard; ++i) {
      if (!membership_.IsMember(i + 1)) continue;
      const auto& first = first_heard_t_[static_cast<std::size_t>(i)];
      all_heard = first.has_value();
      if (first) end = std::max(end.value_or(*first), *first);
    }
    if (all_heard && !end) end = recorder_->FirstWrittenTime();  // no member left: the leader's
    if (all_heard && end) {
      gap_end_ = end;
      WriteJournal([&](JournalWriter& j) { j.GapEnd(*end); });
      const std::string detail = "every member recorded again from t = " + Seconds(*end) +
                                 "; nothing between the newest row before the restart at t = " +
                                 (gap_start_ ? Seconds(*gap_start_) : std::string("0 s")) +
                                 " and then (" + Seconds(*end - gap_start_.value_or(0.0)) +
                                 ") but the first rows of the agents heard earlier";
      spdlog::info("recording resumed: {}", detail);
      Event(*end, "recording_resumed", 0, -1, detail);
    }
  }
  if (now - counts_journaled_ns_ < kCountsJournalPeriodNs || timing_.Lockstep()) return;
  counts_journaled_ns_ = now;
  const StreamedRecordingStats s = recorder_->Counts();
  const JournalRecordingCounts c{s.late_agent_samples, s.late_leader_samples, s.missing_agent_steps,
                                 s.max_lag_s};
  if (c.late_agent_samples == journaled_counts_.late_agent_samples &&
      c.late_leader_samples == journaled_counts_.late_leader_samples &&
      c.missing_agent_steps == journaled_counts_.missing_agent_steps &&
      c.max_lag_s == journaled_counts_.max_lag_s) {
    return;
  }
  journaled_counts_ = c;
  WriteJournal([&](JournalWriter& j) { j.Recording(c); });
}

// ---- status and the end ----

StatusFacts CoordinatorDaemon::Facts() const {
  StatusFacts facts;
  facts.agent_count = n_;
  facts.model = scenario_.model;
  if (last_leader_) {
    const auto f = formations_.find(last_leader_->epoch);
    facts.leader = StatusFacts::Leader{last_leader_->tick, last_leader_->t, last_leader_->epoch,
                                       f == formations_.end() ? "?" : f->second.name};
    facts.leader->lost = leader_lost_;
    facts.leader->silent_s = static_cast<double>(shell::MonotonicNs() - leader_heard_ns_) * 1e-9;
  }
  for (int id = 1; id <= n_; ++id) facts.members.push_back(membership_.State(id));
  if (scenario_.surveillance.enabled) facts.n_star = scenario_.surveillance.n_star;
  if (pending_) facts.pending_reshape = pending_->epoch;
  facts.bad_samples = bad_samples_;
  return facts;
}

void CoordinatorDaemon::Finish(double wall) {
  if (recorder_) {
    StreamedRecordingStats earlier = earlier_recording_;
    if (resumed_) {
      earlier.gaps.push_back({gap_start_, gap_end_});
      earlier.mcap_files.push_back(mcap_file_);
    }
    const RunSummary summary = recorder_->Finish(wall, earlier);
    std::ofstream status(run_dir_ + "/status.txt");
    status << FormatStatus(StatusJson(Facts(), monitor_, shell::MonotonicNs(), true))
           << FormatRunSummary(summary, scenario_.tolerance);
    if (!events_.empty()) status << "events (events.csv):\n";
    for (const RunEvent& e : events_) {
      char t[32];
      std::snprintf(t, sizeof t, "%9.3f s", e.t);
      status << "  " << t << "  " << e.what;
      if (e.agent > 0) status << " agent " << e.agent;
      if (e.epoch >= 0) status << " epoch " << e.epoch;
      if (!e.detail.empty()) status << ": " << e.detail;
      status << "\n";
    }
    if (PlotRun(run_dir_) != 0) {
      spdlog::error("plotting {} failed", run_dir_);
    }
  }
  if (view_server_) view_server_->Finish();
  if (stop_client_) {
    server_.Answer(*stop_client_, {true, "", "stopped"});
    server_.WaitForAcks(DDS_SECS(1));
  }
  spdlog::info("finished; {} bad samples dropped", bad_samples_);
}

}  // namespace swarm

#include "coordinator/process/coordinator_daemon.h"

#include <cstdio>
#include <fstream>

#include "idl/qos.h"
#include "idl/wire.h"

namespace swarm {
namespace {

constexpr std::int64_t kAgentLeaseNs = 1'500'000'000;  // alive if heard within 1.5 s
// Requests to the leader are resent each second until it answers (it answers a resend
// with its first answer).
constexpr std::chrono::milliseconds kLeaderResend{1000};

}  // namespace

CoordinatorDaemon::CoordinatorDaemon(const shell::RunOptions& options, const std::string& run_dir,
                                     bool manual, std::optional<int> view_port)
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
      state_reader_(state_topic_, dds::AgentStateQos(timing_.clock)),
      leader_reader_(leader_topic_, dds::LeaderStateQos(timing_.clock)),
      server_(session_.participant),
      reshape_inbox_(session_.participant),
      guide_inbox_(session_.participant),
      status_inbox_(session_.participant),
      stop_inbox_(session_.participant),
      leader_(session_.participant, kLeaderResend),
      epoch_outbox_(session_.participant),
      guide_outbox_(session_.participant, dds::kLeaderGuideTopic),
      stop_outbox_(session_.participant, dds::kLeaderStopTopic),
      waitset_(session_.participant) {
  waitset_.Attach(state_reader_);
  waitset_.Attach(leader_reader_);
  waitset_.Attach(reshape_inbox_.reader());
  waitset_.Attach(guide_inbox_.reader());
  waitset_.Attach(status_inbox_.reader());
  waitset_.Attach(stop_inbox_.reader());
  waitset_.Attach(leader_.ack_reader());
  waitset_.Attach(session_.stop_guard);
  formations_[0] = scenario_.formation;
  if (!run_dir_.empty()) recorder_.emplace(run_dir_, scenario_, timing_);
  if (view_port) StartView(*view_port);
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
  PublishSlots(0, scenario_.formation);
  bool leader_seen = false;
  while (!session_.signals.StopRequested() && !leader_stopped_) {
    waitset_.Wait(DDS_MSECS(100));
    TakeAgents();
    TakeLeader();
    leader_seen = leader_seen || last_leader_;
    TakeLeaderAnswers();
    leader_.ResendDue();
    ServeRequests();
    RunSchedule();
    // A leader that vanished without its stop sample ends the run too.
    if (leader_seen && leader_reader_.SubscriptionMatchedCount() == 0) {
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
  leader_reader_.Take(leader_buffer_, 1024);
  for (const auto& s : leader_buffer_) {
    if (auto why = wire::ValidateLeaderState(s)) {
      ++bad_samples_;
      spdlog::warn("dropped leader sample: {}", *why);
      continue;
    }
    const auto f = formations_.find(s.epoch);
    if (f == formations_.end()) {
      ++bad_samples_;
      spdlog::warn("leader sample of unknown epoch {} dropped", s.epoch);
      continue;
    }
    if (recorder_) recorder_->AddLeader(s, f->second);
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
}

void CoordinatorDaemon::OnReshape(const swarm_ReshapeRequest& r) {
  auto refuse = [&](const std::string& why) {
    spdlog::warn("refused reshape: {}", why);
    server_.Answer(r.header, {false, why, ""});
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
  StartReshape(c.formation, c.at_tick, r.header, c.assignment);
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
  if (!last_leader_) leader_stopped_ = true;  // no leader yet: finish at once
}

// ---- reshapes ----

void CoordinatorDaemon::StartReshape(const Formation& requested, std::int64_t at_tick,
                                     std::optional<swarm_RequestHeader> client,
                                     std::optional<AssignmentPolicy> assignment) {
  const std::uint32_t epoch = next_epoch_++;
  // Who takes which slot, from the slots of the epoch before (in force, or accepted to be):
  // the same pure function of the same formations as swarm-sim's (simulation.cpp).
  const Formation f = AssignFormation(formations_.at(epoch - 1), requested,
                                      assignment.value_or(scenario_.assignment));
  formations_[epoch] = f;
  PublishSlots(epoch, f);
  swarm_EpochSwitchRequest request{};
  request.epoch = epoch;
  request.at_tick = at_tick;
  pending_ = PendingReshape{epoch, leader_.Send(epoch_outbox_, request), client};
  spdlog::info("reshape to {} as epoch {} (from tick {})", f.name, epoch, at_tick);
}

void CoordinatorDaemon::CompleteReshape(const CommandAnswer& leader_answer) {
  const bool accepted = leader_answer.accepted;
  if (pending_->client) {
    server_.Answer(*pending_->client, {accepted, accepted ? "" : "leader: " + leader_answer.reason,
                                       accepted ? "epoch " + std::to_string(pending_->epoch) : ""});
  }
  if (!accepted) {
    // The slots of the refused epoch stay unused; the next reshape reuses its number so the
    // leader's epoch sequence has no gap.
    formations_.erase(pending_->epoch);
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
  if (!monitor_.AllReached(current)) return;
  const FormationChange& change = scenario_.reshapes[next_scheduled_];
  const bool lockstep = timing_.Lockstep();
  if (!lockstep && (!last_leader_ || last_leader_->t + 1e-9 < change.t)) return;
  ++next_scheduled_;
  StartReshape(change.formation, lockstep ? timing_.TickOf(change.t) : -1, std::nullopt);
}

void CoordinatorDaemon::PublishSlots(std::uint32_t epoch, const Formation& f) {
  if (view_) view_->Update([&](view::ViewModel& m) { m.ObserveFormation(epoch, f); });
  for (int i = 0; i < n_; ++i) {
    slot_writer_.Write(wire::SlotToWire(static_cast<std::uint32_t>(i + 1), epoch, f.name,
                                        f.slots[static_cast<std::size_t>(i)]));
  }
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
  }
  if (pending_) facts.pending_reshape = pending_->epoch;
  facts.bad_samples = bad_samples_;
  return facts;
}

void CoordinatorDaemon::Finish(double wall) {
  if (recorder_) {
    const RunSummary summary = recorder_->Finish(wall);
    std::ofstream(run_dir_ + "/status.txt")
        << FormatStatus(StatusJson(Facts(), monitor_, shell::MonotonicNs(), true))
        << FormatRunSummary(summary, scenario_.tolerance);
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

// swarm-coordinator: `run` is the daemon that publishes the slots of the current
// formation, watches the agents, records the run and executes commands; the other
// subcommands are a CLI that sends one command and waits for its acknowledgement.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "coordinator/plan/formation.h"
#include "coordinator/plan/surveillance_planner.h"
#include "coordinator/plan/swarm_monitor.h"
#include "idl/command_ledger.h"
#include "idl/dds.h"
#include "idl/shell.h"
#include "idl/wire.h"
#include "sim/record/run_recorder.h"
#include "config/scenario/scenario_loader.h"

namespace swarm {
namespace {

constexpr std::int64_t kAgentLeaseNs = 1'500'000'000;  // alive if heard within 1.5 s

using wire::CommandRequest;

void WriteAck(dds::Writer<swarm_CommandAck>& writer, std::uint64_t request_id,
              std::uint32_t client_id, bool accepted, const std::string& reason,
              const std::string& payload) {
  writer.Write(wire::AckToWire(request_id, client_id, accepted, reason, payload));
}

// Turns the stream of samples of a DDS run into the same files swarm-sim writes.
// Lockstep: rows go out tick by tick once the leader sample and every agent's state of
// the tick are in, so the files equal swarm-sim's. Realtime: everything is kept and
// written sorted by time at the end.
class DdsRecorder {
 public:
  /// `period`: the leader's tick period (scenario dt in lockstep, 1/rate in realtime).
  DdsRecorder(const std::string& dir, const Scenario& scenario, bool lockstep, double period)
      : scenario_(scenario),
        lockstep_(lockstep),
        period_(period),
        recorder_(dir, scenario_, period) {}

  /// A leader sample and the formation of its epoch.
  void AddLeader(const swarm_LeaderState& s, const Formation& formation) {
    Leader l{wire::SnapshotFromWire(s), s.epoch, s.t};
    if (epoch_formations_.count(s.epoch) == 0) epoch_formations_[s.epoch] = formation;
    if (lockstep_) {
      leaders_[s.tick] = l;
      Flush();
    } else {
      realtime_leaders_.push_back(l);
    }
  }

  void AddAgent(const wire::AgentObservation& o) {
    if (lockstep_) {
      auto& row = agents_[o.tick];
      if (row.empty()) row.resize(scenario_.AgentCount());
      row[o.id - 1] = o;
      Flush();
    } else {
      realtime_agents_.push_back(o);
    }
  }

  RunSummary Finish(double wall_time) {
    if (!lockstep_) WriteRealtime();
    return recorder_.Finish(wall_time);
  }

 private:
  struct Leader {
    LeaderSnapshot snapshot;
    std::uint32_t epoch;
    double t;
  };

  void BeginEpochIfChanged(std::uint32_t epoch, double t) {
    if (current_epoch_ && *current_epoch_ == epoch) return;
    current_epoch_ = epoch;
    recorder_.BeginFormation(t, epoch_formations_.at(epoch));
  }

  void Flush() {
    while (true) {
      const auto l = leaders_.find(next_tick_);
      const auto a = agents_.find(next_tick_);
      if (l == leaders_.end() || a == agents_.end()) return;
      for (const auto& o : a->second) {
        if (!o) return;
      }
      const auto tick = static_cast<long>(next_tick_);
      BeginEpochIfChanged(l->second.epoch, l->second.t);
      recorder_.RecordLeaders(tick, l->second.t, l->second.snapshot);
      for (const auto& o : a->second) Record(tick, l->second.t, *o);
      leaders_.erase(l);
      agents_.erase(a);
      ++next_tick_;
    }
  }

  void WriteRealtime() {
    std::sort(realtime_agents_.begin(), realtime_agents_.end(), [](const auto& a, const auto& b) {
      return a.t < b.t || (a.t == b.t && a.id < b.id);
    });
    std::size_t li = 0;
    for (const auto& o : realtime_agents_) {
      while (li < realtime_leaders_.size() && realtime_leaders_[li].t <= o.t) {
        const Leader& l = realtime_leaders_[li++];
        BeginEpochIfChanged(l.epoch, l.t);
        recorder_.RecordLeaders(0, l.t, l.snapshot);
      }
      // Realtime agents keep their own ticks: coverage is tallied per leader period.
      Record(0, o.t, o, std::lround(std::floor(o.t / period_)));
    }
  }

  void Record(long tick, double t, const wire::AgentObservation& o, long coverage_tick = -1) {
    if (scenario_.model == AgentModel::k3D) {
      recorder_.RecordAgent3D(tick, t,
                              AgentSample3D{static_cast<int>(o.id), o.state_3d, o.control_3d});
    } else {
      recorder_.RecordAgent(tick, t,
                            AgentSample{static_cast<int>(o.id), o.state, o.control, o.detected},
                            coverage_tick);
    }
  }

  Scenario scenario_;
  bool lockstep_;
  double period_;
  RunRecorder recorder_;
  std::map<std::uint32_t, Formation> epoch_formations_;
  std::optional<std::uint32_t> current_epoch_;
  std::map<std::uint64_t, Leader> leaders_;
  std::map<std::uint64_t, std::vector<std::optional<wire::AgentObservation>>> agents_;
  std::uint64_t next_tick_ = 0;
  std::vector<Leader> realtime_leaders_;
  std::vector<wire::AgentObservation> realtime_agents_;
};

// A request of ours to the leader, resent until answered.
struct LeaderRequest {
  std::uint64_t request_id = 0;
  std::string verb;
  std::string text;
  std::array<double, 4> values{};
  std::int64_t sent_ns = 0;
};

// A reshape in progress: slots of `epoch` published, waiting for the leader's ack.
struct PendingReshape {
  std::uint32_t epoch = 0;
  Formation formation;
  std::uint64_t leader_request = 0;      ///< our request id to the leader
  std::optional<CommandRequest> client;  ///< the CLI request to answer, if any
};

class Coordinator {
 public:
  Coordinator(const shell::RunOptions& options, const std::string& run_dir, bool manual)
      : options_(options),
        run_dir_(run_dir),
        manual_reshapes_(manual),
        scenario_(shell::LoadRunScenario(options)),
        n_(static_cast<int>(scenario_.AgentCount())),
        monitor_(n_, kAgentLeaseNs),
        domain_(shell::OpenDomain(dds::ProcessRole::kCoordinator, options)),
        participant_(domain_.Id(), "swarm-coordinator"),
        stop_guard_(participant_),
        slot_topic_(participant_),
        state_topic_(participant_),
        leader_topic_(participant_),
        command_topic_(participant_),
        ack_topic_(participant_),
        slot_writer_(slot_topic_, dds::SlotQos()),
        state_reader_(state_topic_, dds::AgentStateQos(options.Clock())),
        leader_reader_(leader_topic_, dds::LeaderStateQos(options.Clock())),
        command_reader_(command_topic_, dds::CommandQos()),
        command_writer_(command_topic_, dds::CommandQos()),
        ack_reader_(ack_topic_, dds::CommandQos()),
        ack_writer_(ack_topic_, dds::CommandQos()),
        waitset_(participant_) {
    signals_.WakeOnSignal(stop_guard_);
    waitset_.Attach(state_reader_);
    waitset_.Attach(leader_reader_);
    waitset_.Attach(command_reader_);
    waitset_.Attach(ack_reader_);
    waitset_.Attach(stop_guard_);
    client_id_ = std::random_device{}();
    formations_[0] = scenario_.formation;
    if (!run_dir_.empty()) {
      Scenario recorded = scenario_;
      if (options.Clock() == dds::RunClock::kRealtime) {
        recorded.dt = 1.0 / options.rate_hz;
        recorded.record_every = 1;
      }
      const bool lockstep = options.Clock() == dds::RunClock::kLockstep;
      recorder_.emplace(run_dir_, recorded, lockstep,
                        lockstep ? recorded.dt : 1.0 / options.rate_hz);
    }
  }

  int Run() {
    const auto start = shell::MonotonicNs();
    PublishSlots(0, scenario_.formation);
    bool leader_seen = false;
    while (!signals_.StopRequested() && !leader_stopped_) {
      waitset_.Wait(DDS_MSECS(100));
      TakeAgents();
      TakeLeader();
      leader_seen = leader_seen || last_leader_;
      TakeAcks();
      ResendLeaderRequests();
      ServeCommands();
      RunSchedule();
      // A leader that vanished without its stop sample ends the run too.
      if (leader_seen && leader_reader_.SubscriptionMatchedCount() == 0) {
        std::fprintf(stderr, "swarm-coordinator: the leader is gone; finishing\n");
        break;
      }
    }
    // The agents answer the leader's last tick after it has gone out: collect those
    // answers (bounded) so the recording ends where swarm-sim's does. In realtime the
    // agents count their own ticks; take what is in flight for a moment.
    if (leader_stopped_ && last_leader_) {
      const bool lockstep = options_.Clock() == dds::RunClock::kLockstep;
      const std::int64_t until = shell::MonotonicNs() + (lockstep ? DDS_SECS(5) : DDS_MSECS(300));
      while (!signals_.StopRequested() && shell::MonotonicNs() < until &&
             !(lockstep && monitor_.AllAtTick(last_leader_->tick))) {
        waitset_.Wait(DDS_MSECS(50));
        TakeAgents();
      }
    }
    Finish(static_cast<double>(shell::MonotonicNs() - start) * 1e-9);
    return 0;
  }

 private:
  // ---- wire in ----
  void TakeAgents() {
    const std::int64_t now = shell::MonotonicNs();
    state_reader_.Take(state_buffer_, 1024);
    for (const auto& s : state_buffer_) {
      if (auto why = wire::ValidateAgentState(s, static_cast<std::uint32_t>(n_), scenario_.model)) {
        ++bad_samples_;
        if (bad_samples_ <= 10)
          std::fprintf(stderr, "swarm-coordinator: dropped: %s\n", why->c_str());
        continue;
      }
      const wire::AgentObservation o = wire::AgentStateFromWire(s, scenario_.model);
      if (scenario_.model == AgentModel::k3D) {
        monitor_.Observe(static_cast<int>(o.id), now, o.tick, o.epoch, o.control_3d.pos_err,
                         o.control.errors.e_l, o.control.errors.e_theta, o.control_3d.mode);
      } else {
        monitor_.Observe(static_cast<int>(o.id), now, o.tick, o.epoch, o.control.pos_err,
                         o.control.errors.e_l, o.control.errors.e_theta, o.control.mode);
      }
      monitor_.ObserveParticipants(static_cast<int>(o.id), s.participants);
      if (recorder_) recorder_->AddAgent(o);
    }
  }

  void TakeLeader() {
    leader_reader_.Take(leader_buffer_, 1024);
    for (const auto& s : leader_buffer_) {
      if (auto why = wire::ValidateLeaderState(s)) {
        ++bad_samples_;
        std::fprintf(stderr, "swarm-coordinator: dropped leader sample: %s\n", why->c_str());
        continue;
      }
      const auto f = formations_.find(s.epoch);
      if (f == formations_.end()) {
        ++bad_samples_;
        std::fprintf(stderr, "swarm-coordinator: leader sample of unknown epoch %u dropped\n",
                     s.epoch);
        continue;
      }
      if (recorder_) recorder_->AddLeader(s, f->second);
      if (!last_leader_ || s.tick >= last_leader_->tick) last_leader_ = s;
      if (s.stop) leader_stopped_ = true;
    }
  }

  void TakeAcks() {
    acks_.clear();
    ack_reader_.TakeEach([this](const swarm_CommandAck& a, const dds_sample_info_t&) {
      if (a.client_id == client_id_) {
        acks_.push_back({a.request_id, a.accepted, a.reason ? a.reason : ""});
      }
    });
    for (const auto& a : acks_) {
      leader_requests_.erase(a.request_id);
      if (const auto relay = guide_relays_.find(a.request_id); relay != guide_relays_.end()) {
        Answer(relay->second.request_id, relay->second.client_id, a.accepted,
               a.accepted ? "" : "leader: " + a.reason, "");
        guide_relays_.erase(relay);
      }
      // (The leader's answer to leader-stop needs no action: its stop sample ends the loop
      // and Finish answers the CLI.)
      if (pending_ && a.request_id == pending_->leader_request) {
        CompleteReshape(a.accepted, a.reason);
      }
    }
  }

  // ---- commands ----
  void ServeCommands() {
    commands_.clear();
    command_reader_.TakeEach([this](const swarm_Command& c, const dds_sample_info_t&) {
      if (c.client_id != client_id_) commands_.push_back(wire::CommandFromWire(c));
    });
    for (const CommandRequest& c : commands_) {
      if (c.verb != "reshape" && c.verb != "status" && c.verb != "stop" && c.verb != "guide") {
        continue;  // not ours
      }
      switch (ledger_.Check(c.client_id, c.request_id)) {
        case CommandLedger::Seen::kPending:
          continue;  // a resend of a request in progress
        case CommandLedger::Seen::kAnswered:
          if (const CommandAnswer* a = ledger_.Find(c.client_id, c.request_id)) {
            WriteAck(ack_writer_, c.request_id, c.client_id, a->accepted, a->reason, a->payload);
          }
          continue;
        case CommandLedger::Seen::kNew:
          break;
      }
      if (c.verb == "reshape") {
        Reshape(c);
      } else if (c.verb == "status") {
        Answer(c.request_id, c.client_id, true, "", StatusJson().dump());
      } else if (c.verb == "guide") {
        // CLI clients discover only the coordinator (star discovery): it relays guide to
        // the leader and answers with the leader's verdict.
        guide_relays_[SendToLeader("leader-guide", "",
                                   {c.values[0], c.values[1], c.values[2], c.values[3]})] = c;
      } else if (c.verb == "stop") {
        stop_client_ = c;
        SendToLeader("leader-stop", "", {0, 0, 0, 0});
        if (!last_leader_) leader_stopped_ = true;  // no leader yet: finish at once
      }
    }
  }

  void Reshape(const CommandRequest& c) {
    auto refuse = [&](const std::string& why) {
      std::fprintf(stderr, "swarm-coordinator: refused reshape: %s\n", why.c_str());
      Answer(c.request_id, c.client_id, false, why, "");
    };
    if (pending_)
      return refuse("another reshape (epoch " + std::to_string(pending_->epoch) +
                    ") is in progress");
    Formation f;
    const bool is_file = c.values[0] == 1.0;
    if (is_file) {
      try {
        f = ParseFormation(c.text, "reshape file", n_, scenario_.model);
      } catch (const ConfigError& e) {
        return refuse(e.what());
      }
    } else {
      std::string why;
      const auto builtin = BuiltinFormation(c.text, n_, scenario_.model, &why);
      if (!builtin && !why.empty()) return refuse("formation '" + c.text + "': " + why);
      if (!builtin) {
        std::string names;
        for (const auto& name : BuiltinFormationNames(scenario_.model))
          names += (names.empty() ? "" : ", ") + name;
        return refuse("unknown formation '" + c.text + "' (built-in: " + names +
                      "; or a YAML file with slots)");
      }
      f = *builtin;
      const auto errors = ValidateFormation(f, n_, c.text, scenario_.model);
      if (!errors.empty()) {
        std::string all;
        for (const auto& e : errors) all += (all.empty() ? "" : "; ") + e;
        return refuse(all);
      }
    }
    if (f.name.size() > 32) return refuse("formation name '" + f.name + "': at most 32 characters");
    const double at_tick = c.values[1];
    if (!std::isfinite(at_tick) || at_tick != std::floor(at_tick) || at_tick < -1) {
      return refuse("--at-tick must be a tick number");
    }
    if (at_tick >= 0 && last_leader_ && at_tick <= static_cast<double>(last_leader_->tick)) {
      return refuse("tick " + std::to_string(static_cast<long long>(at_tick)) +
                    " has passed (the leader is at tick " + std::to_string(last_leader_->tick) +
                    ")");
    }
    StartReshape(f, static_cast<std::int64_t>(at_tick), c);
  }

  void StartReshape(const Formation& f, std::int64_t at_tick,
                    std::optional<CommandRequest> client) {
    const std::uint32_t epoch = next_epoch_++;
    formations_[epoch] = f;
    PublishSlots(epoch, f);
    PendingReshape p;
    p.epoch = epoch;
    p.formation = f;
    p.client = std::move(client);
    p.leader_request =
        SendToLeader("epoch", "", {static_cast<double>(epoch), static_cast<double>(at_tick), 0, 0});
    pending_ = p;
    std::fprintf(stderr, "swarm-coordinator: reshape to %s as epoch %u (from tick %lld)\n",
                 f.name.c_str(), epoch, static_cast<long long>(at_tick));
  }

  void CompleteReshape(bool accepted, const std::string& reason) {
    if (pending_->client) {
      Answer(pending_->client->request_id, pending_->client->client_id, accepted,
             accepted ? "" : "leader: " + reason,
             accepted ? "epoch " + std::to_string(pending_->epoch) : "");
    }
    if (!accepted) {
      // The slots of the refused epoch stay unused; the next reshape reuses its number so the
      // leader's epoch sequence has no gap.
      formations_.erase(pending_->epoch);
      next_epoch_ = pending_->epoch;
      std::fprintf(stderr, "swarm-coordinator: leader refused epoch %u: %s\n", pending_->epoch,
                   reason.c_str());
    }
    pending_.reset();
  }

  // Scheduled reshapes of the scenario: the next one starts once every agent runs the
  // current epoch (so no agent can miss a slot); the leader lands it on its tick.
  void RunSchedule() {
    if (manual_reshapes_ || pending_ || next_scheduled_ >= scenario_.reshapes.size()) return;
    const std::uint32_t current = next_epoch_ - 1;
    if (!monitor_.AllReached(current)) return;
    const FormationChange& change = scenario_.reshapes[next_scheduled_];
    const bool lockstep = options_.Clock() == dds::RunClock::kLockstep;
    if (!lockstep && (!last_leader_ || last_leader_->t + 1e-9 < change.t)) return;
    ++next_scheduled_;
    StartReshape(change.formation, lockstep ? scenario_.TickOf(change.t) : -1, std::nullopt);
  }

  // Every answer to a client goes through the ledger, so a resend gets the same one.
  void Answer(std::uint64_t request_id, std::uint32_t client_id, bool accepted,
              const std::string& reason, const std::string& payload) {
    ledger_.Answer(client_id, request_id, {accepted, reason, payload});
    WriteAck(ack_writer_, request_id, client_id, accepted, reason, payload);
  }

  std::uint64_t SendToLeader(const std::string& verb, const std::string& text,
                             std::array<double, 4> values) {
    LeaderRequest r{++request_counter_, verb, text, values, shell::MonotonicNs()};
    WriteLeaderRequest(r);
    leader_requests_[r.request_id] = r;
    return r.request_id;
  }

  void WriteLeaderRequest(const LeaderRequest& r) {
    swarm_Command c{};
    c.request_id = r.request_id;
    c.client_id = client_id_;
    dds::CopyBounded(c.verb, r.verb, "Command.verb");
    c.text = const_cast<char*>(r.text.c_str());
    std::copy(r.values.begin(), r.values.end(), c.values);
    command_writer_.Write(c);
  }

  // Requests to the leader are resent each second until it answers (it answers a resend
  // with its first answer, see CommandLedger).
  void ResendLeaderRequests() {
    const std::int64_t now = shell::MonotonicNs();
    for (auto& [id, r] : leader_requests_) {
      if (now - r.sent_ns > DDS_SECS(1)) {
        r.sent_ns = now;
        WriteLeaderRequest(r);
      }
    }
  }

  void PublishSlots(std::uint32_t epoch, const Formation& f) {
    for (int i = 0; i < n_; ++i) {
      slot_writer_.Write(wire::SlotToWire(static_cast<std::uint32_t>(i + 1), epoch, f.name,
                                          f.slots[static_cast<std::size_t>(i)],
                                          scenario_.controller.gains));
    }
  }

  // ---- status ----
  nlohmann::json StatusJson() const {
    const std::int64_t now = shell::MonotonicNs();
    nlohmann::json j;
    j["agent_count"] = n_;
    j["model"] = AgentModelName(scenario_.model);
    j["alive"] = monitor_.AliveCount(now);
    if (last_leader_) {
      const auto f = formations_.find(last_leader_->epoch);
      j["leader"] = {{"tick", last_leader_->tick},
                     {"t", last_leader_->t},
                     {"epoch", last_leader_->epoch},
                     {"formation", f == formations_.end() ? "?" : f->second.name}};
    } else {
      j["leader"] = nullptr;
    }
    j["pending_reshape"] = pending_ ? nlohmann::json(pending_->epoch) : nlohmann::json(nullptr);
    j["bad_samples"] = bad_samples_;
    j["agents"] = nlohmann::json::array();
    for (const auto& a : monitor_.agents()) {
      nlohmann::json row = {{"id", a.id}, {"alive", monitor_.Alive(a.id, now)}};
      if (a.seen) {
        row["last_seen_s"] = static_cast<double>(now - a.last_seen_ns) * 1e-9;
        row["tick"] = a.tick;
        row["epoch"] = a.epoch;
        row["pos_err"] = a.pos_err;
        row["e_l"] = a.e_l;
        row["e_theta"] = a.e_theta;
        row["mode"] = a.ModeName();
        row["participants"] = a.participants;
      }
      j["agents"].push_back(row);
    }
    return j;
  }

  void Finish(double wall) {
    if (recorder_) {
      const RunSummary summary = recorder_->Finish(wall);
      std::ofstream(run_dir_ + "/status.txt")
          << FormatStatus(StatusJson()) << FormatRunSummary(summary, scenario_.tolerance);
      if (PlotRun(run_dir_) != 0) {
        std::fprintf(stderr, "swarm-coordinator: plotting %s failed\n", run_dir_.c_str());
      }
    }
    if (stop_client_) {
      WriteAck(ack_writer_, stop_client_->request_id, stop_client_->client_id, true, "", "stopped");
      ack_writer_.WaitForAcks(DDS_SECS(1));
    }
    std::fprintf(stderr, "swarm-coordinator: finished; %ld bad samples dropped\n", bad_samples_);
  }

 public:
  static std::string FormatStatus(const nlohmann::json& j) {
    std::ostringstream os;
    if (j["leader"].is_null()) {
      os << "leader: not heard yet\n";
    } else {
      const auto& l = j["leader"];
      os << "leader: tick " << l["tick"].get<std::uint64_t>() << ", t = " << l["t"].get<double>()
         << " s, epoch " << l["epoch"].get<std::uint32_t>() << " ("
         << l["formation"].get<std::string>() << ")\n";
    }
    os << "agents alive: " << j["alive"].get<int>() << " of " << j["agent_count"].get<int>()
       << "\n";
    // 3D agents report |E_xy| and E_z in the e_l / e_theta columns (docs/processes.md).
    if (j.contains("model") && j["model"] == "3d") {
      os << "   id  alive  pos_err [m]   |E_xy| [m]    E_z [m]        mode        tick\n";
    } else {
      os << "   id  alive  pos_err [m]   e_l [m^2]     e_theta [rad]  mode        tick\n";
    }
    char line[200];
    for (const auto& a : j["agents"]) {
      if (!a.contains("pos_err")) {
        std::snprintf(line, sizeof line, "%5d  %-5s  never seen\n", a["id"].get<int>(),
                      a["alive"].get<bool>() ? "yes" : "no");
      } else {
        std::snprintf(line, sizeof line, "%5d  %-5s  %12.3e  %12.3e  %13.3e  %-14s  %llu\n",
                      a["id"].get<int>(), a["alive"].get<bool>() ? "yes" : "no",
                      a["pos_err"].get<double>(), a["e_l"].get<double>(),
                      a["e_theta"].get<double>(), a["mode"].get<std::string>().c_str(),
                      static_cast<unsigned long long>(a["tick"].get<std::uint64_t>()));
      }
      os << line;
    }
    return os.str();
  }

 private:
  struct AckCopy {
    std::uint64_t request_id;
    bool accepted;
    std::string reason;
  };

  shell::RunOptions options_;
  std::string run_dir_;
  bool manual_reshapes_;
  Scenario scenario_;
  int n_;
  SwarmMonitor monitor_;
  dds::SignalWatcher signals_;
  dds::Domain domain_;
  dds::Participant participant_;
  dds::GuardCondition stop_guard_;
  dds::Topic<swarm_FormationSlot> slot_topic_;
  dds::Topic<swarm_AgentState> state_topic_;
  dds::Topic<swarm_LeaderState> leader_topic_;
  dds::Topic<swarm_Command> command_topic_;
  dds::Topic<swarm_CommandAck> ack_topic_;
  dds::Writer<swarm_FormationSlot> slot_writer_;
  dds::Reader<swarm_AgentState> state_reader_;
  dds::Reader<swarm_LeaderState> leader_reader_;
  dds::Reader<swarm_Command> command_reader_;
  dds::Writer<swarm_Command> command_writer_;
  dds::Reader<swarm_CommandAck> ack_reader_;
  dds::Writer<swarm_CommandAck> ack_writer_;
  dds::WaitSet waitset_;
  std::optional<DdsRecorder> recorder_;
  std::map<std::uint32_t, Formation> formations_;
  std::uint32_t next_epoch_ = 1;
  std::size_t next_scheduled_ = 0;
  std::optional<PendingReshape> pending_;
  std::optional<CommandRequest> stop_client_;
  std::optional<swarm_LeaderState> last_leader_;
  bool leader_stopped_ = false;
  std::uint32_t client_id_ = 0;
  std::uint64_t request_counter_ = 0;
  long bad_samples_ = 0;
  std::vector<swarm_AgentState> state_buffer_;
  std::vector<swarm_LeaderState> leader_buffer_;
  std::vector<CommandRequest> commands_;
  std::vector<AckCopy> acks_;
  CommandLedger ledger_;
  std::map<std::uint64_t, LeaderRequest> leader_requests_;
  std::map<std::uint64_t, CommandRequest> guide_relays_;  ///< our leader request -> client's
};

// ---- CLI client ----
struct ClientOptions {
  std::optional<std::uint32_t> domain;
  std::optional<std::string> discovery;
  double timeout_s = 5.0;
};

// Sends one command and waits for its acknowledgement. Returns the exit status.
int SendCommand(const ClientOptions& o, const std::string& verb, const std::string& text,
                std::array<double, 4> values, bool json_out) {
  const dds::Domain domain = shell::OpenDomain(dds::ProcessRole::kClient, o.domain, o.discovery);
  dds::Participant participant(domain.Id());
  dds::Topic<swarm_Command> command_topic(participant);
  dds::Topic<swarm_CommandAck> ack_topic(participant);
  dds::Writer<swarm_Command> writer(command_topic, dds::CommandQos());
  dds::Reader<swarm_CommandAck> reader(ack_topic, dds::CommandQos());
  dds::WaitSet waitset(participant);
  waitset.Attach(reader);
  const auto timeout = static_cast<dds_duration_t>(o.timeout_s * 1e9);
  const std::int64_t deadline = shell::MonotonicNs() + timeout;
  // The coordinator must be listening before we speak (it relays guide to the leader).
  if (!writer.WaitForReaders(1, timeout) ||
      !reader.WaitForWriters(1, deadline - shell::MonotonicNs())) {
    std::fprintf(stderr,
                 "swarm-coordinator %s: no coordinator answered within %.1f s (domain %u); is "
                 "the swarm up?\n",
                 verb.c_str(), o.timeout_s, participant.DomainId());
    return 3;
  }
  swarm_Command c{};
  c.request_id = std::random_device{}();
  c.client_id = std::random_device{}();
  dds::CopyBounded(c.verb, verb, "Command.verb");
  c.text = const_cast<char*>(text.c_str());
  std::copy(values.begin(), values.end(), c.values);
  writer.Write(c);
  std::int64_t sent = shell::MonotonicNs();
  std::optional<std::pair<bool, std::pair<std::string, std::string>>> answer;
  while (!answer && shell::MonotonicNs() < deadline) {
    // Resend (same ids) until answered: a sample written while discovery completes can
    // be lost, and the coordinator carries a request out once (CommandLedger).
    if (shell::MonotonicNs() - sent > DDS_MSECS(500)) {
      writer.Write(c);
      sent = shell::MonotonicNs();
    }
    waitset.Wait(std::clamp<std::int64_t>(deadline - shell::MonotonicNs(), 0, DDS_MSECS(100)));
    reader.TakeEach([&](const swarm_CommandAck& a, const dds_sample_info_t&) {
      if (a.request_id == c.request_id && a.client_id == c.client_id) {
        answer = {a.accepted, {a.reason ? a.reason : "", a.payload ? a.payload : ""}};
      }
    });
  }
  if (!answer) {
    std::fprintf(stderr, "swarm-coordinator %s: no acknowledgement within %.1f s\n", verb.c_str(),
                 o.timeout_s);
    return 3;
  }
  if (!answer->first) {
    std::fprintf(stderr, "swarm-coordinator %s: refused: %s\n", verb.c_str(),
                 answer->second.first.c_str());
    return 1;
  }
  const std::string& payload = answer->second.second;
  if (verb == "status") {
    const auto j = nlohmann::json::parse(payload, nullptr, false);
    if (j.is_discarded()) {
      std::fprintf(stderr, "swarm-coordinator status: malformed answer\n");
      return 1;
    }
    std::cout << (json_out ? j.dump(2) + "\n" : Coordinator::FormatStatus(j));
  } else {
    std::cout << verb << ": accepted" << (payload.empty() ? "" : " (" + payload + ")") << "\n";
  }
  return 0;
}

// ---- plan-surveillance (computed here; no DDS) ----
struct PlanSurveillanceArgs {
  std::string v_min, v_max, gamma, v_target, range, radius, alpha_1;
  bool json = false;
  bool verify = false;
};

// A whole-string double, or a message naming the option and the text.
std::optional<std::string> ParseNumberArg(const std::string& option, const std::string& text,
                                          double& out) {
  const char* begin = text.c_str();
  char* end = nullptr;
  out = std::strtod(begin, &end);
  if (text.empty() || end != begin + text.size()) {
    return option + " = '" + text + "': must be a number";
  }
  return std::nullopt;
}

// Maps a ValidateSurveillanceInputs key to the option that sets it.
std::string OptionOfInputKey(const std::string& key) {
  static const std::map<std::string, std::string> options = {
      {"v_min", "--vmin"},  {"v_max", "--vmax"},  {"gamma", "--gamma"},   {"v_target", "--vt"},
      {"l_min", "--range"}, {"l_max", "--range"}, {"radius", "--radius"}, {"alpha_1", "--alpha1"}};
  const auto it = options.find(key);
  return it == options.end() ? key : it->second;
}

nlohmann::json PlanJson(const SurveillancePlan& p) {
  nlohmann::json j = {{"n_star", p.n_star},
                      {"n_naive", p.n_naive},
                      {"delta_alpha", p.delta_alpha},
                      {"slot_angles", p.slot_angles},
                      {"radius", p.radius},
                      {"theta_rate_min", p.theta_rate_min},
                      {"theta_rate_max", p.theta_rate_max},
                      {"design_v_target", p.design_v_target},
                      {"design_w", p.design_w},
                      {"explanation", p.explanation}};
  // JSON has no NaN: an undefined quotient or angle is null.
  j["n_star_quotient"] =
      std::isfinite(p.n_star_quotient) ? nlohmann::json(p.n_star_quotient) : nlohmann::json();
  j["max_separation_angle"] = std::isfinite(p.max_separation_angle)
                                  ? nlohmann::json(p.max_separation_angle)
                                  : nlohmann::json();
  return j;
}

void PrintPlan(const SurveillanceInputs& in, const SurveillancePlan& p) {
  std::printf("case          %s\n", SurveillanceCaseName(p.surveillance_case));
  std::printf("inputs        V_min %g m/s, V_max %g m/s, gamma %.6g rad, v_t %g m/s, L %g..%g m\n",
              in.v_min, in.v_max, in.gamma, in.v_target, in.l_min, in.l_max);
  if (std::isfinite(p.n_star_quotient)) {
    std::printf("N*            %d  (ceil(%.9g); naive ceil(2 pi/gamma) = %d)\n", p.n_star,
                p.n_star_quotient, p.n_naive);
  } else {
    std::printf("N*            %d  (gamma/2 >= max|beta| = %.6g rad)\n", p.n_star,
                p.max_separation_angle);
  }
  std::printf("delta_alpha   %.6f rad (%.4g deg)%s\n", p.delta_alpha, p.delta_alpha * 180.0 / kPi,
              p.surveillance_case == SurveillanceCase::kCaseII ? ", half circle" : "");
  std::printf("radius d      %g m\n", p.radius);
  std::printf("Theta'        [%.6g, %.6g] rad/s  (Theta' d in [%.6g, %.6g] m/s)\n",
              p.theta_rate_min, p.theta_rate_max, p.theta_rate_min * p.radius,
              p.theta_rate_max * p.radius);
  std::printf("slots         i  alpha [rad]  alpha [deg]\n");
  for (std::size_t i = 0; i < p.slot_angles.size(); ++i) {
    std::printf("              %-2zu %11.6f  %11.4f\n", i + 1, p.slot_angles[i],
                p.slot_angles[i] * 180.0 / kPi);
  }
  std::printf("why           %s\n", p.explanation.c_str());
}

nlohmann::json VerificationJson(const CoverageVerification& v) {
  return {{"n_at_target_speed", v.n_at_target_speed},
          {"hardest_theta_rate", v.hardest_theta_rate},
          {"n_case_wide", v.n_case_wide},
          {"hardest_case_v_target", v.hardest_case_v_target},
          {"hardest_case_w", v.hardest_case_w},
          {"plan_worst_coverage", v.plan_worst_coverage},
          {"plan_worst_gap_rad", v.plan_worst_gap_rad}};
}

void PrintVerification(const SurveillanceInputs& in, const SurveillancePlan& p,
                       const CoverageVerification& v, const CoverageSearchOptions& o) {
  auto n_text = [&](int n) {
    return n == 0 ? "none up to " + std::to_string(o.max_agents) : std::to_string(n);
  };
  std::printf(
      "verify        smallest N with coverage 1 (uniform %s spacing, every phase exact, Theta' "
      "at %d points)\n",
      p.surveillance_case == SurveillanceCase::kCaseII ? "pi/N" : "2 pi/N", o.rate_samples);
  std::printf("  at v_t = %g over Theta' in [%.6g, %.6g]:  N = %s  (hardest Theta' = %.6g rad/s)\n",
              in.v_target, p.theta_rate_min, p.theta_rate_max, n_text(v.n_at_target_speed).c_str(),
              v.hardest_theta_rate);
  std::printf(
      "  over every (v_t, Theta' d) of case %s:     N = %s  (hardest v_t = %.6g, Theta' d "
      "= %.6g)\n",
      SurveillanceCaseName(p.surveillance_case), n_text(v.n_case_wide).c_str(),
      v.hardest_case_v_target, v.hardest_case_w);
  std::printf("  paper N*:                                 N = %d\n", p.n_star);
  std::printf("  the plan's %d slots at v_t: worst coverage %.6g, longest gap %.6g rad\n", p.n_star,
              v.plan_worst_coverage, v.plan_worst_gap_rad);
}

nlohmann::json BandAdviceJson(const BandAdvice& a) {
  nlohmann::json j = {{"theta_rate_cap", a.theta_rate_cap}, {"options", nlohmann::json::array()}};
  j["best_min_speed"] =
      std::isfinite(a.best_min_speed) ? nlohmann::json(a.best_min_speed) : nlohmann::json();
  for (const BandOption& o : a.options) {
    j["options"].push_back({{"n", o.n},
                            {"spacing", o.half_circle ? "pi/n" : "2pi/n"},
                            {"theta_rate", o.theta_rate},
                            {"coverage", o.coverage},
                            {"on_slot_fraction", o.on_slot_fraction},
                            {"longest_gap_rad", o.longest_gap_rad},
                            {"longest_gap_s", o.longest_gap_s}});
  }
  return j;
}

void PrintBandAdvice(const SurveillanceInputs& in, const BandAdvice& a) {
  if (a.options.empty()) {
    std::printf("no rigid circle helps: every Theta' asks some slot for more than V_max\n");
    return;
  }
  std::printf(
      "what can be done: |Theta'| <= (V_max - v_t)/d = %.6g rad/s keeps every speed <= V_max,\n"
      "  but at every such Theta' some slot is slower than V_min = %g (at best %.6g m/s).\n"
      "  Letting a UAV weave about its slot (counted blind) while the slot is too slow, the\n"
      "  best constant Theta' per N covers:\n",
      a.theta_rate_cap, in.v_min, a.best_min_speed);
  std::printf(
      "   N  spacing  Theta' [rad/s]  coverage  longest gap [rad]  [s, straight target]  "
      "on slot\n");
  for (const BandOption& o : a.options) {
    std::printf("  %2d  %-7s  %14.6g  %8.4f  %17.4f  %20.3f  %7.3f\n", o.n,
                o.half_circle ? "pi/N" : "2pi/N", o.theta_rate, o.coverage, o.longest_gap_rad,
                o.longest_gap_s, o.on_slot_fraction);
    if (o.coverage >= 1.0) {
      std::printf("  (coverage 1 from N = %d on; --json lists every N)\n", o.n);
      break;
    }
  }
}

int PlanSurveillanceCommand(const PlanSurveillanceArgs& args) {
  const char* me = "swarm-coordinator plan-surveillance";
  SurveillanceInputs in;
  std::vector<std::string> errors;
  std::vector<std::string> unparsed;  // options whose text was no number: not validated
  auto number = [&](const std::string& option, const std::string& text, double& out,
                    bool required) {
    if (text.empty() && required) {
      errors.push_back(option + " is required");
      unparsed.push_back(option.substr(0, option.find(' ')));
    } else if (!text.empty()) {
      if (auto why = ParseNumberArg(option, text, out)) {
        errors.push_back(*why);
        unparsed.push_back(option.substr(0, option.find(' ')));
      }
    }
  };
  number("--vmin", args.v_min, in.v_min, true);
  number("--vmax", args.v_max, in.v_max, true);
  number("--gamma", args.gamma, in.gamma, true);
  number("--vt", args.v_target, in.v_target, true);
  if (!args.range.empty()) {
    const auto colon = args.range.find(':');
    if (colon == std::string::npos || args.range.find(':', colon + 1) != std::string::npos) {
      errors.push_back("--range = '" + args.range + "': must be L_min:L_max, e.g. 8:12");
      unparsed.push_back("--range");
    } else {
      number("--range (L_min)", args.range.substr(0, colon), in.l_min, true);
      number("--range (L_max)", args.range.substr(colon + 1), in.l_max, true);
    }
  }
  if (!args.radius.empty()) {
    double d = 0.0;
    number("--radius", args.radius, d, false);
    in.radius = d;
  }
  if (!args.alpha_1.empty()) {
    double a = 0.0;
    number("--alpha1", args.alpha_1, a, false);
    in.alpha_1 = a;
  }
  for (std::string m : ValidateSurveillanceInputs(in, "")) {
    m.erase(0, 1);  // the '.' after the empty prefix
    const std::string option = OptionOfInputKey(m.substr(0, m.find(' ')));
    if (std::find(unparsed.begin(), unparsed.end(), option) == unparsed.end()) {
      errors.push_back(option + ": " + m);
    }
  }
  if (!errors.empty()) {
    for (const auto& e : errors) std::fprintf(stderr, "%s: %s\n", me, e.c_str());
    return 2;
  }

  const SurveillancePlanResult result = PlanSurveillance(in);
  nlohmann::json j = {{"case", SurveillanceCaseName(result.surveillance_case)},
                      {"inputs",
                       {{"v_min", in.v_min},
                        {"v_max", in.v_max},
                        {"gamma", in.gamma},
                        {"v_target", in.v_target},
                        {"l_min", in.l_min},
                        {"l_max", in.l_max}}}};
  if (!result.plan) {
    const BandAdvice advice = AdviseBand(in);
    j["error"] = result.error;
    j["remedies"] = result.remedies;
    j["band_advice"] = BandAdviceJson(advice);
    std::fprintf(stderr, "%s: no plan (case %s): %s\n", me,
                 SurveillanceCaseName(result.surveillance_case), result.error.c_str());
    for (const auto& r : result.remedies) std::fprintf(stderr, "  feasible if you %s\n", r.c_str());
    if (args.json) {
      std::cout << j.dump(2) << "\n";
    } else {
      PrintBandAdvice(in, advice);
    }
    return 1;
  }
  const SurveillancePlan& plan = *result.plan;
  j["plan"] = PlanJson(plan);
  const CoverageSearchOptions search;
  std::optional<CoverageVerification> verification;
  if (args.verify) {
    verification = VerifySurveillancePlan(in, plan, search);
    j["verify"] = VerificationJson(*verification);
  }
  if (args.json) {
    std::cout << j.dump(2) << "\n";
  } else {
    PrintPlan(in, plan);
    if (verification) PrintVerification(in, plan, *verification, search);
  }
  return 0;
}

int Main(int argc, char** argv) {
  CLI::App app{"swarm-coordinator: formation coordinator daemon (run) and its command line"};
  app.require_subcommand(1);
  ClientOptions client;

  shell::RunOptions run_options;
  std::string run_dir;
  bool manual = false;
  CLI::App* run = app.add_subcommand("run", "the daemon: publish slots, watch agents, record");
  shell::AddRunOptions(*run, run_options);
  run->add_option("--run-dir", run_dir, "write agents.csv, leaders.csv, summary.json, plots here");
  run->add_flag("--manual-reshapes", manual,
                "do not carry out the scenario's reshapes (the CLI will)");

  auto add_client = [&](CLI::App* sub) {
    shell::AddDomainOption(*sub, client.domain, client.discovery);
    sub->add_option("--timeout", client.timeout_s, "s to wait for the coordinator")
        ->check(CLI::Range(0.1, 600.0));
  };
  std::string target;
  std::int64_t at_tick = -1;
  CLI::App* reshape =
      app.add_subcommand("reshape", "change the formation (built-in name or YAML file)");
  reshape
      ->add_option("formation", target,
                   "hexagon, line, triangle, polygon (3D runs: also octahedron, two_ring), "
                   "or a file")
      ->required();
  reshape->add_option("--at-tick", at_tick, "lockstep: the leader tick the change lands on")
      ->check(CLI::NonNegativeNumber);
  add_client(reshape);
  double speed = 0.0, omega = 0.0;
  CLI::App* guide = app.add_subcommand("guide", "move the formation: speed and turn rate");
  guide->add_option("--speed", speed, "VS speed, m/s")->required();
  guide->add_option("--omega", omega, "VS turn rate, rad/s")->required();
  add_client(guide);
  bool json_out = false;
  CLI::App* status = app.add_subcommand("status", "the swarm's health table");
  status->add_flag("--json", json_out, "print JSON");
  add_client(status);
  CLI::App* stop = app.add_subcommand("stop", "end the run (the recording is written)");
  add_client(stop);
  PlanSurveillanceArgs plan_args;
  CLI::App* plan = app.add_subcommand(
      "plan-surveillance", "N*, slots and Theta' range for surveilling a moving target (ch. IV)");
  plan->add_option("--vmin", plan_args.v_min, "V_min, UAV speed floor, m/s (> 0)");
  plan->add_option("--vmax", plan_args.v_max, "V_max, UAV speed cap, m/s (> V_min)");
  plan->add_option("--gamma", plan_args.gamma, "sensor opening angle, rad, in (0, 2 pi)");
  plan->add_option("--vt", plan_args.v_target, "target speed v_t, m/s (>= 0)");
  plan->add_option("--range", plan_args.range, "sensor range L_min:L_max, m (default 8:12)");
  plan->add_option("--radius", plan_args.radius, "circle radius d, m (default mid-range)");
  plan->add_option("--alpha1", plan_args.alpha_1,
                   "first slot angle, rad (default 0 in case I, pi/4 in case II)");
  plan->add_flag("--json", plan_args.json, "print JSON");
  plan->add_flag("--verify", plan_args.verify,
                 "search the smallest N that covers every phase and print it beside N*");

  std::string config_role;
  std::optional<std::uint32_t> config_domain;
  std::optional<std::string> config_discovery;
  CLI::App* dds_config = app.add_subcommand(
      "dds-config",
      "print the Cyclone DDS configuration a process of ROLE uses (idl/discovery.h); exit 2 "
      "if the domain's ports would collide");
  dds_config->add_option("role", config_role, "coordinator, leader, target, agent or client")
      ->required()
      ->check(CLI::IsMember({"coordinator", "leader", "target", "agent", "client"}));
  shell::AddDomainOption(*dds_config, config_domain, config_discovery);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code != 0 && plan->parsed() ? 2 : code;  // plan-surveillance: bad arguments exit 2
  }
  if (*plan) return PlanSurveillanceCommand(plan_args);
  if (*dds_config) {
    const std::uint32_t domain = shell::ResolveDomain(config_domain);
    const dds::DiscoveryMode mode = shell::ResolveDiscovery(config_discovery);
    // Exactly what a process of the role hands to Cyclone ($SWARM_DDS_CONFIG_EXTRA too);
    // DdsConfigFor refuses a domain whose ports would collide (a usage error: exit 2).
    try {
      std::cout << shell::DdsConfigFor(dds::ParseProcessRole(config_role, "role"), domain, mode);
    } catch (const std::invalid_argument& e) {
      std::fprintf(stderr, "swarm-coordinator dds-config: %s\n", e.what());
      return 2;
    }
    return 0;
  }
  if (*run) {
    Coordinator coordinator(run_options, run_dir, manual);
    return coordinator.Run();
  }
  if (*reshape) {
    std::error_code ec;
    if (std::filesystem::is_regular_file(target, ec)) {
      std::ifstream in(target);
      std::stringstream text;
      text << in.rdbuf();
      if (!in) {
        std::fprintf(stderr, "swarm-coordinator reshape: cannot read %s\n", target.c_str());
        return 2;
      }
      return SendCommand(client, "reshape", text.str(), {1.0, static_cast<double>(at_tick), 0, 0},
                         false);
    }
    if (target.find('/') != std::string::npos || target.find(".yaml") != std::string::npos) {
      std::fprintf(stderr, "swarm-coordinator reshape: %s: no such file\n", target.c_str());
      return 2;
    }
    return SendCommand(client, "reshape", target, {0.0, static_cast<double>(at_tick), 0, 0}, false);
  }
  if (*guide) {
    if (!std::isfinite(speed) || !std::isfinite(omega)) {
      std::fprintf(stderr, "swarm-coordinator guide: --speed and --omega must be finite\n");
      return 2;
    }
    return SendCommand(client, "guide", "", {speed, omega, 0, 0}, false);
  }
  if (*status) return SendCommand(client, "status", "", {0, 0, 0, 0}, json_out);
  return SendCommand(client, "stop", "", {0, 0, 0, 0}, false);
}

}  // namespace
}  // namespace swarm

int main(int argc, char** argv) {
  return swarm::shell::RunMain("swarm-coordinator", [&] { return swarm::Main(argc, argv); });
}

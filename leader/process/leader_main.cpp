// swarm-leader: the virtual structure of the scenario and its two virtual leaders,
// published as LeaderState every tick. Lockstep: paced by the agents' reported ticks and
// held at scheduled reshape ticks until the coordinator names the epoch; realtime: on the
// wall clock at --rate. Serves the coordinator's requests: epoch switch, guide and stop
// (a CLI's guide and stop, relayed).

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <iterator>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "idl/command_line.h"
#include "idl/dds.h"
#include "idl/qos.h"
#include "idl/requests.h"
#include "idl/shell.h"
#include "idl/topics.h"
#include "idl/wire.h"
#include "leader/structure/epoch_schedule.h"
#include "leader/structure/virtual_structure.h"

namespace swarm {
namespace {

class LeaderProcess {
 public:
  LeaderProcess(const shell::RunOptions& options, int window, double start_timeout)
      : window_(window),
        start_timeout_(start_timeout),
        scenario_(shell::LoadRunScenario(options)),
        timing_(shell::TimingOf(options, scenario_)),
        vs_(scenario_.leader, scenario_.leader_initial),
        session_(dds::ProcessRole::kLeader, options, "swarm-leader"),
        leader_topic_(session_.participant),
        state_topic_(session_.participant),
        target_topic_(session_.participant),
        leader_writer_(leader_topic_, dds::LeaderStateQos(timing_.clock)),
        server_(session_.participant),
        epoch_inbox_(session_.participant),
        guide_inbox_(session_.participant, dds::kLeaderGuideTopic),
        stop_inbox_(session_.participant, dds::kLeaderStopTopic),
        waitset_(session_.participant),
        agent_ticks_(scenario_.AgentCount(), -1) {
    // Only a lockstep leader reads AgentState (the ticks, for pacing): a second reader of
    // it would double the agents' traffic in realtime for nothing.
    if (timing_.Lockstep()) {
      state_reader_.emplace(state_topic_, dds::AgentStateQos(timing_.clock));
      waitset_.Attach(*state_reader_);
    }
    // Surveillance: VL1 rides the ground target that swarm-target publishes.
    if (scenario_.surveillance.enabled) {
      target_reader_.emplace(target_topic_, dds::TargetStateQos(timing_.clock));
      waitset_.Attach(*target_reader_);
    }
    waitset_.Attach(epoch_inbox_.reader());
    waitset_.Attach(guide_inbox_.reader());
    waitset_.Attach(stop_inbox_.reader());
    waitset_.Attach(session_.stop_guard);
    std::vector<std::int64_t> holds;
    if (timing_.Lockstep()) {
      for (const auto& r : scenario_.reshapes) holds.push_back(timing_.TickOf(r.t));
    }
    schedule_ = EpochSchedule(holds);
  }

  int Run() {
    const auto n = static_cast<std::uint32_t>(scenario_.AgentCount());
    // Every agent and the coordinator (and the target) must be listening before tick 0.
    const std::uint32_t readers = n + 1 + (target_reader_ ? 1 : 0);
    const std::int64_t wait_start = shell::MonotonicNs();
    const auto deadline = wait_start + static_cast<std::int64_t>(start_timeout_ * 1e9);
    std::int64_t last_progress = wait_start;
    while (leader_writer_.PublicationMatchedCount() < readers ||
           (target_reader_ && target_reader_->SubscriptionMatchedCount() < 1)) {
      if (session_.signals.StopRequested()) return 0;
      if (shell::MonotonicNs() > deadline) {
        spdlog::error(
            "only {} of {} readers (agents + coordinator{}) matched after {:.0f} s; giving up",
            leader_writer_.PublicationMatchedCount(), readers, target_reader_ ? " + target" : "",
            start_timeout_);
        return 1;
      }
      if (shell::MonotonicNs() - last_progress > DDS_SECS(5)) {
        last_progress = shell::MonotonicNs();
        spdlog::info("{} of {} readers matched", leader_writer_.PublicationMatchedCount(), readers);
      }
      waitset_.Wait(DDS_MSECS(50));
      ServiceCommands(0);
    }
    spdlog::info("all {} readers matched after {:.2f} s; tick 0 goes out", readers,
                 static_cast<double>(shell::MonotonicNs() - wait_start) * 1e-9);
    const bool lockstep = timing_.Lockstep();
    // Surveillance: the target's first state fixes where VL1 starts; the clock starts
    // after it (else realtime ticks would fall due while waiting and then burst).
    while (target_reader_ &&
           !(lockstep ? target_ticks_.count(0) != 0 : latest_target_.has_value())) {
      if (session_.signals.StopRequested()) return 0;
      if (shell::MonotonicNs() > deadline) {
        spdlog::error("no target state after {:.0f} s; giving up", start_timeout_);
        return 1;
      }
      waitset_.Wait(DDS_MSECS(50));
      ServiceCommands(0);
      TakeTargets(lockstep);
    }
    const std::int64_t last = timing_.last_tick;
    const std::int64_t period_ns = timing_.period_ns;
    const std::int64_t start_ns = shell::MonotonicNs();
    std::int64_t last_warning = start_ns;
    for (std::int64_t k = 0; k <= last; ++k) {
      // Wait until tick k may go out, serving commands meanwhile.
      while (!session_.signals.StopRequested() && !stop_requested_) {
        ServiceCommands(k);
        TakeAgentTicks();
        TakeTargets(lockstep);
        const std::int64_t now = shell::MonotonicNs();
        std::int64_t wait_ns = 0;
        if (lockstep && lost_agent_) {
          spdlog::error(
              "agent {} is lost (its AgentState writer is gone) at tick {}: a lockstep run "
              "cannot go on without it; ending the run",
              *lost_agent_, k);
          stop_requested_ = true;
          break;
        }
        if (lockstep) {
          const bool held = schedule_.MustHold(k);
          const std::int64_t slowest = *std::min_element(agent_ticks_.begin(), agent_ticks_.end());
          const bool target_ready = !target_reader_ || target_ticks_.count(k) != 0;
          if (!held && target_ready && slowest >= k - 1 - window_) break;
          wait_ns = DDS_MSECS(100);
          if (now - last_warning > DDS_SECS(10)) {
            last_warning = now;
            spdlog::info("tick {} waits for {}", k,
                         held           ? "the epoch of a scheduled reshape"
                         : target_ready ? "the slowest agent"
                                        : "the target");
          }
        } else {
          const std::int64_t due = start_ns + k * period_ns;
          if (now >= due) break;
          wait_ns = now < due ? std::min<std::int64_t>(due - now, DDS_MSECS(100)) : DDS_MSECS(5);
        }
        waitset_.Wait(wait_ns);
      }
      const bool stop = session_.signals.StopRequested() || stop_requested_ || k == last;
      if (target_reader_) {
        RideTarget(k, lockstep, start_ns + k * period_ns, timing_.TimeOf(k));
      }
      const LeaderSnapshot snap = vs_.Snapshot();
      const double t = timing_.TimeOf(k);
      // Realtime: the stamp is the instant the state describes (tick k is due then), not
      // when it went out, so agents extrapolate it by its true age, publish delay included.
      const std::int64_t stamp = lockstep ? shell::MonotonicNs() : start_ns + k * period_ns;
      swarm_LeaderState sample =
          wire::LeaderStateToWire(snap, static_cast<std::uint64_t>(k), t, schedule_.EpochAt(k),
                                  static_cast<std::uint8_t>(timing_.clock), stop, stamp);
      sample.sent_ns = shell::MonotonicNs();
      leader_writer_.Write(sample);
      next_tick_ = k + 1;
      if (stop) break;
      vs_.Step(timing_.dt);
    }
    leader_writer_.WaitForAcks(DDS_SECS(2));
    ServiceCommands(next_tick_);  // acknowledge a stop that ended the run
    server_.WaitForAcks(DDS_SECS(1));
    spdlog::info("published ticks 0..{}; {} bad agent samples, {} bad target samples",
                 next_tick_ - 1, bad_agent_samples_, bad_target_samples_);
    if (lost_agent_) {
      spdlog::error("the run ended early at tick {}: agent {} was lost", next_tick_ - 1,
                    *lost_agent_);
      return 1;
    }
    return 0;
  }

 private:
  // Lockstep: the agents' ticks, and whether an agent's process is gone (its AgentState
  // instance has no live writer: the writer deleted, or its 1 s manual liveliness lease
  // expired after a SIGKILL). Such a run cannot go on: it would wait for that agent.
  void TakeAgentTicks() {
    if (!state_reader_) return;
    state_reader_->TakeEach(
        [&](const swarm_AgentState& s, const dds_sample_info_t& info) {
          if (wire::ValidateAgentState(s, static_cast<std::uint32_t>(agent_ticks_.size()))) {
            ++bad_agent_samples_;
            return;
          }
          agent_instances_[info.instance_handle] = static_cast<int>(s.agent_id);
          auto& tick = agent_ticks_[s.agent_id - 1];
          tick = std::max(tick, static_cast<std::int64_t>(s.tick));
        },
        [&](const dds_sample_info_t& info) {
          if (info.instance_state == DDS_IST_ALIVE) return;
          const auto a = agent_instances_.find(info.instance_handle);
          if (a != agent_instances_.end() && !lost_agent_) lost_agent_ = a->second;
        },
        256);
  }

  void TakeTargets(bool lockstep) {
    if (!target_reader_) return;
    target_reader_->Take(target_buffer_, 256);
    for (const auto& s : target_buffer_) {
      if (const auto why = wire::ValidateTargetState(s)) {
        ++bad_target_samples_;
        continue;
      }
      const wire::TargetObservation o = wire::TargetStateFromWire(s);
      if (lockstep) {
        target_ticks_[static_cast<std::int64_t>(o.tick)] = o;
      } else if (!latest_target_ || o.tick >= latest_target_->tick) {
        // By tick, not by stamp: one sample stamped in the future must not hide the
        // later ones.
        latest_target_ = o;
      }
    }
  }

  // VL1 = the target: lockstep takes the target's tick k (the same arithmetic as the
  // in-process path, so the run reproduces swarm-sim); realtime extrapolates the freshest
  // sample to the instant tick k describes.
  void RideTarget(std::int64_t k, bool lockstep, std::int64_t due_ns, double t) {
    wire::TargetObservation o;
    if (lockstep) {
      const auto it = target_ticks_.find(k);
      if (it == target_ticks_.end()) return;  // stopping early: nothing newer to ride
      o = it->second;
      target_ticks_.erase(target_ticks_.begin(), std::next(it));
    } else {
      const double age = static_cast<double>(due_ns - latest_target_->stamp_ns) * 1e-9;
      if (std::abs(age) > 1.0 && due_ns - last_stale_warning_ns_ > DDS_SECS(5)) {
        last_stale_warning_ns_ = due_ns;
        spdlog::warn("the target's latest sample is {:.1f} s old", age);
      }
      // Tick 0 is the target held at its start until this clock began: it describes t = 0
      // whatever its stamp, so its age at tick k is t. Otherwise extrapolate by the age.
      // Either way clamped to [0, 2 s]: a sample from the future, or one silent for long,
      // is not projected far.
      const double since = latest_target_->tick == 0 ? t : age;
      o = wire::ExtrapolateTarget(*latest_target_, std::clamp(since, 0.0, 2.0));
    }
    vs_.SetPathState(o.position, o.heading, o.speed);
  }

  // The coordinator's requests: an epoch switch for a reshape, and a CLI's guide and stop
  // relayed (CLI clients discover only the coordinator).
  void ServiceCommands(std::int64_t next_tick) {
    server_.Serve(epoch_inbox_, [&](const swarm_EpochSwitchRequest& r) {
      std::optional<std::string> why = wire::ValidateEpochSwitch(r);
      if (!why) why = schedule_.Request(r.epoch, r.at_tick, next_tick);
      Answer(r.header, "epoch switch", why);
    });
    server_.Serve(guide_inbox_,
                  [&](const swarm_GuideRequest& r) { Answer(r.header, "guide", Guide(r)); });
    server_.Serve(stop_inbox_, [&](const swarm_StopRequest& r) {
      stop_requested_ = true;
      Answer(r.header, "stop", std::nullopt);
    });
  }

  void Answer(const swarm_RequestHeader& header, const char* what,
              const std::optional<std::string>& refusal) {
    if (refusal) spdlog::warn("refused {}: {}", what, *refusal);
    server_.Answer(header, {!refusal, refusal.value_or(""), ""});
  }

  // Why the guide is refused, or nullopt once it is in force.
  std::optional<std::string> Guide(const swarm_GuideRequest& r) {
    if (target_reader_) return "guide: this is a surveillance run; the target drives the formation";
    if (auto why = wire::ValidateGuide(r.speed, r.omega)) return why;
    // The paper's guidance (eq. 3.13-3.17): the VS moves at v_VS and turns at Omega; the
    // frame keeps its present angle and rotates with the path.
    vs_.SetGuidance(Sinusoid::Constant(r.omega), Sinusoid{}, FrameMode::kRate,
                    Sinusoid::Constant(r.omega));
    vs_.SetSpeed(r.speed);
    return std::nullopt;
  }

  int window_;
  double start_timeout_;
  Scenario scenario_;
  shell::RunTiming timing_;
  VirtualStructure vs_;
  EpochSchedule schedule_;
  shell::ProcessSession session_;  ///< signals, domain, participant, stop guard
  dds::Topic<swarm_LeaderState> leader_topic_;
  dds::Topic<swarm_AgentState> state_topic_;
  dds::Topic<swarm_TargetState> target_topic_;
  dds::Writer<swarm_LeaderState> leader_writer_;
  dds::RequestServer server_;
  dds::RequestInbox<swarm_EpochSwitchRequest> epoch_inbox_;
  dds::RequestInbox<swarm_GuideRequest> guide_inbox_;
  dds::RequestInbox<swarm_StopRequest> stop_inbox_;
  std::optional<dds::Reader<swarm_TargetState>> target_reader_;
  std::vector<swarm_TargetState> target_buffer_;
  std::map<std::int64_t, wire::TargetObservation> target_ticks_;
  std::optional<wire::TargetObservation> latest_target_;
  std::int64_t last_stale_warning_ns_ = 0;
  long bad_target_samples_ = 0;
  std::optional<dds::Reader<swarm_AgentState>> state_reader_;
  dds::WaitSet waitset_;
  std::vector<std::int64_t> agent_ticks_;
  std::map<dds_instance_handle_t, int> agent_instances_;  ///< AgentState instance -> agent id
  std::optional<int> lost_agent_;                         ///< lockstep: an agent whose process is gone
  std::vector<swarm_AgentState> state_buffer_;
  std::int64_t next_tick_ = 0;
  bool stop_requested_ = false;
  long bad_agent_samples_ = 0;
};

}  // namespace
}  // namespace swarm

int main(int argc, char** argv) {
  return swarm::shell::RunMain("swarm-leader", [&] {
    CLI::App app{"swarm-leader: the virtual leaders of the formation"};
    swarm::shell::RunOptions options;
    int window = 16;
    double start_timeout = 60.0;
    swarm::shell::AddRunOptions(app, options);
    app.add_option("--window", window,
                   "lockstep: ticks the leader may run ahead of the slowest agent")
        ->check(CLI::Range(0, 200));
    app.add_option("--start-timeout", start_timeout, "s to wait for all agents and the coordinator")
        ->check(CLI::Range(0.1, 3600.0));
    if (auto exit_status = swarm::shell::ParseCommandLine(app, argc, argv)) return *exit_status;
    swarm::LeaderProcess process(options, window, start_timeout);
    return process.Run();
  });
}

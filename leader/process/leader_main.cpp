// swarm-leader: the virtual structure of the scenario and its two virtual leaders,
// published as LeaderState every tick. Lockstep: paced by the agents' reported ticks and
// held at scheduled reshape ticks until the coordinator names the epoch; realtime: on the
// wall clock at --rate. Serves the coordinator's requests: epoch switch, guide and stop
// (a CLI's guide and stop, relayed). With --checkpoint it saves its state before every
// realtime tick goes out (leader/checkpoint/), and --resume starts a realtime leader again
// from such a file after the previous one was lost.

#include <sys/stat.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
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
#include "leader/checkpoint/leader_checkpoint.h"
#include "leader/structure/epoch_schedule.h"
#include "leader/structure/virtual_structure.h"

namespace swarm {
namespace {

// The checkpoint of tick k is the state tick k describes, saved as soon as it is known:
// right after tick k - 1 went out and the structure stepped, so the write (measured on this
// machine's ext4: median 0.46 ms, p99 6.6 ms, max 28 ms, the rename included) falls into the
// wait for tick k's due time instead of delaying the tick. A realtime leader saves every
// tick, so a resumed one continues right after the last tick any agent saw (or skips one
// never sent, like a best-effort sample lost). A lockstep leader may run thousands of ticks
// a second: it saves once a second of wall time and at every epoch switch (it cannot be
// resumed anyway: see main).
constexpr std::int64_t kLockstepCheckpointNs = 1'000'000'000;
// A resumed leader waits for the coordinator, then this long for the agents still alive
// (or less, once all N have matched): an agent announces itself to the leader's fixed
// address every kSpokeSpdpIntervalS (2 s, idl/discovery.h), so by then each live one has
// been found. Agents lost with the old leader are not waited for.
constexpr std::int64_t kResumeSettleNs = 2'500'000'000;

class LeaderProcess {
 public:
  LeaderProcess(const shell::RunOptions& options, int window, double start_timeout,
                std::string checkpoint_path, std::string resume_file,
                std::optional<LeaderCheckpoint> resume)
      : window_(window),
        start_timeout_(start_timeout),
        checkpoint_path_(std::move(checkpoint_path)),
        resume_(std::move(resume)),
        resume_file_(std::move(resume_file)),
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
    if (resume_) Resume(options);
    // Saved at once: a checkpoint that cannot be written ends the leader (exit 1) before it
    // waits for anyone, and one exists from the start.
    SaveCheckpoint(resume_ ? resume_->tick + 1 : 0, true);
  }

  int Run() {
    // A resumed leader's structure is at this tick already (Resume).
    std::int64_t first = resume_ ? resume_->tick + 1 : 0;
    const auto n = static_cast<std::uint32_t>(scenario_.AgentCount());
    // Every agent and the coordinator (and the target) must be listening before tick 0.
    const std::uint32_t readers = n + 1 + (target_reader_ ? 1 : 0);
    const std::int64_t wait_start = shell::MonotonicNs();
    const auto deadline = wait_start + static_cast<std::int64_t>(start_timeout_ * 1e9);
    std::int64_t last_progress = wait_start;
    // Resumed: the coordinator (its request writer and its LeaderState reader), then the
    // settle time or all readers, whichever comes first.
    std::optional<std::int64_t> settled_at;
    const auto barrier_open = [&] {
      const std::uint32_t matched = leader_writer_.PublicationMatchedCount();
      const bool target_ok = !target_reader_ || target_reader_->SubscriptionMatchedCount() >= 1;
      if (!resume_) return matched >= readers && target_ok;
      if (!settled_at) {
        if (epoch_inbox_.reader().SubscriptionMatchedCount() < 1 || matched < 1 || !target_ok) {
          return false;
        }
        settled_at = shell::MonotonicNs() + kResumeSettleNs;
      }
      return matched >= readers || shell::MonotonicNs() >= *settled_at;
    };
    while (!barrier_open()) {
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
      ServiceCommands(first);
    }
    spdlog::info("{} of {} readers matched after {:.2f} s; tick {} goes out",
                 leader_writer_.PublicationMatchedCount(), readers,
                 static_cast<double>(shell::MonotonicNs() - wait_start) * 1e-9, first);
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
      ServiceCommands(first);
      TakeTargets(lockstep);
    }
    if (resume_) first = SkipTheOutage(first);
    SaveCheckpoint(first, true);  // with what the start wait changed
    const std::int64_t last = timing_.last_tick;
    const std::int64_t period_ns = timing_.period_ns;
    const std::int64_t start_ns = shell::MonotonicNs();
    std::int64_t last_warning = start_ns;
    next_tick_ = first;
    for (std::int64_t k = first; k <= last; ++k) {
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
          const std::int64_t due = start_ns + (k - first) * period_ns;
          if (now >= due) break;
          wait_ns = now < due ? std::min<std::int64_t>(due - now, DDS_MSECS(100)) : DDS_MSECS(5);
        }
        waitset_.Wait(wait_ns);
      }
      const bool stop = session_.signals.StopRequested() || stop_requested_ || k == last;
      if (target_reader_) {
        RideTarget(k, lockstep, start_ns + (k - first) * period_ns, timing_.TimeOf(k));
      }
      const LeaderSnapshot snap = vs_.Snapshot();
      const double t = timing_.TimeOf(k);
      // Realtime: the stamp is the instant the state describes (tick k is due then), not
      // when it went out, so agents extrapolate it by its true age, publish delay included.
      const std::int64_t stamp =
          lockstep ? shell::MonotonicNs() : start_ns + (k - first) * period_ns;
      const std::uint32_t epoch = schedule_.EpochAt(k);
      swarm_LeaderState sample =
          wire::LeaderStateToWire(snap, static_cast<std::uint64_t>(k), t, epoch,
                                  static_cast<std::uint8_t>(timing_.clock), stop, stamp);
      sample.sent_ns = shell::MonotonicNs();
      leader_writer_.Write(sample);
      next_tick_ = k + 1;
      if (stop) break;
      vs_.Step(timing_.dt);
      SaveCheckpoint(k + 1, false);  // before tick k + 1 goes out: see kLockstepCheckpointNs
    }
    leader_writer_.WaitForAcks(DDS_SECS(2));
    ServiceCommands(next_tick_);  // acknowledge a stop that ended the run
    server_.WaitForAcks(DDS_SECS(1));
    spdlog::info("published ticks {}..{}; {} bad agent samples, {} bad target samples", first,
                 next_tick_ - 1, bad_agent_samples_, bad_target_samples_);
    if (lost_agent_) {
      spdlog::error("the run ended early at tick {}: agent {} was lost", next_tick_ - 1,
                    *lost_agent_);
      return 1;
    }
    return 0;
  }

 private:
  // --resume: the checkpoint must come from this run (realtime, its tick length, its agent
  // count) and leave ticks to publish. Throws CheckpointError (exit 2).
  void Resume(const shell::RunOptions& options) {
    const LeaderCheckpoint& c = *resume_;
    const std::string& file = resume_file_;
    auto refuse = [&](const std::string& field, const std::string& rule) {
      throw CheckpointError(file + ": " + field + ": " + rule);
    };
    if (c.clock != "realtime") refuse("clock", "= " + c.clock + ": only a realtime run resumes");
    if (c.dt != timing_.dt) {
      refuse("dt", "= " + std::to_string(c.dt) + " s: this run's tick is " +
                       std::to_string(timing_.dt) + " s (--rate " +
                       std::to_string(options.rate_hz) + "); resume with the first leader's rate");
    }
    if (c.agent_count != scenario_.AgentCount()) {
      refuse("agents", "= " + std::to_string(c.agent_count) + ": this run has " +
                           std::to_string(scenario_.AgentCount()) + " agents");
    }
    if (c.tick >= timing_.last_tick) {
      refuse("tick", "= " + std::to_string(c.tick) + ": the run ended at tick " +
                         std::to_string(timing_.last_tick) + "; nothing to resume");
    }
    if (!c.epochs.holds.empty()) refuse("epochs.holds", "a realtime leader holds nowhere");
    // When the lost leader saved it (CLOCK_REALTIME: the file's time; the monotonic clock
    // of a process that is gone cannot be read back): where the outage began.
    struct stat st {};
    if (::stat(file.c_str(), &st) != 0) refuse("file", "cannot be read again");
    resume_written_ns_ =
        static_cast<std::int64_t>(st.st_mtim.tv_sec) * 1'000'000'000 + st.st_mtim.tv_nsec;
    vs_ = VirtualStructure(c.structure);
    schedule_ = EpochSchedule::FromState(c.epochs);
    last_guide_ = c.guide;
    // The checkpoint holds the structure at its tick, which may or may not have gone out:
    // the guide accepted while the lost leader waited for that tick, applied where it
    // applied it (again, if it came before the save: the same state, so the same result),
    // then the step to the tick after, the first this leader publishes.
    if (last_guide_ && last_guide_->after_tick == c.tick - 1) ApplyGuide(*last_guide_);
    vs_.Step(timing_.dt);
    spdlog::info("resuming from {} after tick {} (t = {:.3f} s), epoch {} in force{}", file, c.tick,
                 c.t, c.epochs.in_force,
                 c.epochs.pending.empty()
                     ? std::string()
                     : ", " + std::to_string(c.epochs.pending.size()) + " switch(es) pending");
  }

  // A resumed run's clock does not go back: the ticks that fell due while no leader ran
  // (from the lost leader's last save, the checkpoint file's time, to now) are skipped, and
  // the structure takes up its saved state at the tick now due, its profiles re-based by
  // the outage as a guide re-bases them: it paused, the run's time did not. (A paused t
  // would put every sample of the rest of the run behind the agents' and the recorder's
  // clocks, which ran on.) Returns the first tick to publish.
  std::int64_t SkipTheOutage(std::int64_t first) {
    const double outage_s =
        std::max(0.0, static_cast<double>(RealtimeNs() - resume_written_ns_) * 1e-9);
    // The save of tick k is written as tick k - 1 goes out: k fell due one period later.
    const auto skipped =
        static_cast<std::int64_t>(std::max(0.0, std::floor(outage_s / timing_.dt) - 1.0));
    if (skipped == 0) return first;
    const std::int64_t resumed =
        std::min<std::int64_t>(first + skipped, std::max<std::int64_t>(timing_.last_tick, first));
    const double shift = static_cast<double>(resumed - first) * timing_.dt;
    VirtualStructureFullState full = vs_.FullState();
    full.state.t += shift;
    full.profile_origin += shift;
    full.climb_origin += shift;
    vs_ = VirtualStructure(full);
    spdlog::info("{:.2f} s without a leader: ticks {}..{} skipped, tick {} (t = {:.3f} s) next",
                 outage_s, first, resumed - 1, resumed, timing_.TimeOf(resumed));
    return resumed;
  }

  static std::int64_t RealtimeNs() {
    timespec ts{};
    clock_gettime(CLOCK_REALTIME, &ts);
    return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
  }

  // The state tick k describes (the structure at k, the schedule before k's switches are
  // applied), written if a checkpoint is asked for and due: every realtime tick; in
  // lockstep once a second, after an epoch switch and when `force`d.
  void SaveCheckpoint(std::int64_t k, bool force) {
    if (checkpoint_path_.empty()) return;
    const std::int64_t now = shell::MonotonicNs();
    const bool due = !timing_.Lockstep() || force || !checkpoint_ ||
                     schedule_.in_force() != checkpoint_->epochs.in_force ||
                     now - last_checkpoint_ns_ >= kLockstepCheckpointNs;
    if (!due) return;
    LeaderCheckpoint c;
    c.clock = timing_.Lockstep() ? "lockstep" : "realtime";
    c.dt = timing_.dt;
    c.agent_count = scenario_.AgentCount();
    c.tick = k;
    c.t = timing_.TimeOf(k);
    c.structure = vs_.FullState();
    c.epochs = schedule_.State();
    c.guide = last_guide_;
    checkpoint_ = std::move(c);
    last_checkpoint_ns_ = now;
    WriteCheckpointFile();
  }

  // The checkpoint again after a command changed what it holds (an epoch switch requested,
  // a guide accepted): the structure stays as saved, before the guide.
  void UpdateCheckpoint() {
    // Before the first save (the start barrier) the first save includes it.
    if (checkpoint_path_.empty() || !checkpoint_) return;
    checkpoint_->epochs = schedule_.State();
    checkpoint_->guide = last_guide_;
    WriteCheckpointFile();
  }

  void WriteCheckpointFile() {
    try {
      WriteCheckpoint(checkpoint_path_, *checkpoint_);
    } catch (const std::runtime_error& e) {
      // The first write fails the leader (a bad path is a configuration error); a later
      // one (a full disk) is reported and the run goes on: the run matters more.
      if (!checkpoint_written_) throw;
      if (shell::MonotonicNs() - last_checkpoint_warning_ns_ > DDS_SECS(10)) {
        last_checkpoint_warning_ns_ = shell::MonotonicNs();
        spdlog::error("checkpoint not written: {}", e.what());
      }
      return;
    }
    checkpoint_written_ = true;
  }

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
      // VL1's acceleration, and the rates agents predict it with, from the target's own
      // turn rate: the scenario's script of it runs on the target's clock, not this one.
      vs_.RidePath(o.position, o.heading, o.speed, o.omega, o.omega_dot);
      return;
    }
    vs_.SetPathState(o.position, o.heading, o.speed);
  }

  // The coordinator's requests: an epoch switch for a reshape, and a CLI's guide and stop
  // relayed (CLI clients discover only the coordinator).
  void ServiceCommands(std::int64_t next_tick) {
    server_.Serve(epoch_inbox_, [&](const swarm_EpochSwitchRequest& r) {
      std::optional<std::string> why = wire::ValidateEpochSwitch(r);
      if (!why) why = schedule_.Request(r.epoch, r.at_tick, next_tick);
      if (!why) UpdateCheckpoint();  // saved before the coordinator hears it is accepted
      Answer(r.header, "epoch switch", why);
    });
    server_.Serve(guide_inbox_, [&](const swarm_GuideRequest& r) {
      const std::optional<std::string> why = Guide(r, next_tick - 1);
      if (!why) UpdateCheckpoint();
      Answer(r.header, "guide", why);
    });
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

  // Why the guide is refused, or nullopt once it is in force (`after_tick`: the last tick
  // published).
  std::optional<std::string> Guide(const swarm_GuideRequest& r, std::int64_t after_tick) {
    if (target_reader_) return "guide: this is a surveillance run; the target drives the formation";
    if (auto why = wire::ValidateGuide(r.speed, r.omega)) return why;
    last_guide_ = GuideCommand{r.speed, r.omega, after_tick};
    ApplyGuide(*last_guide_);
    return std::nullopt;
  }

  void ApplyGuide(const GuideCommand& g) {
    // The paper's guidance (eq. 3.13-3.17): the VS moves at v_VS and turns at Omega; the
    // frame keeps its present angle and rotates with the path.
    vs_.SetGuidance(Sinusoid::Constant(g.omega), Sinusoid{}, FrameMode::kRate,
                    Sinusoid::Constant(g.omega));
    vs_.SetSpeed(g.speed);
  }

  int window_;
  double start_timeout_;
  std::string checkpoint_path_;  ///< empty: no checkpoint
  std::optional<LeaderCheckpoint> resume_;
  std::string resume_file_;
  std::int64_t resume_written_ns_ = 0;          ///< CLOCK_REALTIME ns of the checkpoint resumed
  std::optional<LeaderCheckpoint> checkpoint_;  ///< the last one written
  std::int64_t last_checkpoint_ns_ = 0;
  std::int64_t last_checkpoint_warning_ns_ = 0;
  bool checkpoint_written_ = false;
  std::optional<GuideCommand> last_guide_;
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
  std::optional<int> lost_agent_;  ///< lockstep: an agent whose process is gone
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
    std::string checkpoint;
    std::string resume;
    swarm::shell::AddRunOptions(app, options);
    app.add_option("--window", window,
                   "lockstep: ticks the leader may run ahead of the slowest agent")
        ->check(CLI::Range(0, 200));
    app.add_option("--start-timeout", start_timeout, "s to wait for all agents and the coordinator")
        ->check(CLI::Range(0.1, 3600.0));
    app.add_option("--checkpoint", checkpoint,
                   "save the leader's state to FILE (written as FILE.tmp, then renamed): before "
                   "every realtime tick, in lockstep once a second and at epoch switches")
        ->type_name("FILE");
    app.add_option("--resume", resume,
                   "realtime only: continue the run from the checkpoint FILE (ticks after its "
                   "tick, t from its t, its epoch); waits for the coordinator, not every agent")
        ->type_name("FILE");
    if (auto exit_status = swarm::shell::ParseCommandLine(app, argc, argv)) return *exit_status;
    std::optional<swarm::LeaderCheckpoint> resumed;
    if (!resume.empty()) {
      // A lockstep run is swarm-sim's run tick for tick: its agents take ticks strictly in
      // order and its recording must equal swarm-sim's, which a gap of any length breaks.
      if (options.clock != "realtime") {
        std::cerr << "swarm-leader: --resume: only a realtime run can be resumed (--clock "
                     "realtime); a lockstep run must equal swarm-sim's tick for tick\n";
        return 2;
      }
      try {
        resumed = swarm::ReadCheckpoint(resume);
      } catch (const swarm::CheckpointError& e) {
        std::cerr << "swarm-leader: --resume: " << e.what() << '\n';
        return 2;
      }
    }
    try {
      swarm::LeaderProcess process(options, window, start_timeout, checkpoint, resume,
                                   std::move(resumed));
      return process.Run();
    } catch (const swarm::CheckpointError& e) {  // a checkpoint of another run
      std::cerr << "swarm-leader: --resume: " << e.what() << '\n';
      return 2;
    }
  });
}

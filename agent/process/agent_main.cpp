// swarm-agent: one robot as its own process. Reads the leaders (LeaderState) and only
// its own slot (FormationSlot filtered to its id), steps its AgentCore (the same object
// swarm-sim steps, made from the scenario by MakeAgentCore), publishes its AgentState. It
// never reads another agent's state. A 3D scenario (`--model 3d`) runs the 3D unicycle
// with FormationController3D: the slot is FormationSlot.slot_b, the leaders carry z.

#include <malloc.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <fstream>
#include <iostream>
#include <limits>
#include <mutex>
#include <stdexcept>
#include <vector>

#include "agent/control/agent_core.h"
#include "agent/control/leader_prediction.h"
#include "agent/setup/agent_factory.h"
#include "idl/command_line.h"
#include "idl/dds.h"
#include "idl/qos.h"
#include "idl/shell.h"
#include "idl/wire.h"

namespace swarm {
namespace {

constexpr double kLeaderTimeout = 1.0;  // s without a leader sample: brake (realtime)
// A realtime leader sample describing an instant further than this from now is refused:
// far beyond any delivery delay or leader lag seen (p99 35 ms at N = 500), so only wild
// stamps are caught.
constexpr std::int64_t kMaxStampSkewNs = 10'000'000'000;
constexpr std::int64_t kLivelinessAssertNs = 250'000'000;
constexpr std::int64_t kIdleCheckNs = 250'000'000;  // realtime main thread, leader streaming
// The longest gap from t = 0 a realtime agent's first step flies (kept samples: 10 s at
// 100 Hz is 1000 of them); a later start begins that far back, from the initial state.
constexpr std::int64_t kMaxCatchUpNs = 10'000'000'000;
// Waiting this long to start, the agent says what for.
constexpr std::int64_t kStartWaitNoteNs = 5'000'000'000;
// Leader->agent latencies kept for the exit report (a ring: memory stays bounded).
constexpr std::size_t kMaxLatencySamples = 1 << 16;

struct Counters {
  long bad_leader = 0;
  long bad_slot = 0;
  long stale_ticks = 0;
  long published = 0;
};

class AgentProcess {
 public:
  AgentProcess(const shell::RunOptions& options, int id, const std::string& latency_log,
               const std::string& model)
      : options_(options),
        id_(static_cast<std::uint32_t>(id)),
        latency_log_(latency_log),
        scenario_(shell::LoadRunScenario(options)),
        timing_(shell::TimingOf(options, scenario_)),
        session_(dds::ProcessRole::kAgent, options, "swarm-agent " + std::to_string(id)),
        leader_topic_(session_.participant),
        slot_topic_(session_.participant, dds::AgentIdFilter{id_}),
        state_topic_(session_.participant),
        slot_reader_(slot_topic_, dds::SlotQos()),
        state_writer_(state_topic_, dds::AgentStateQos(timing_.clock)),
        waitset_(session_.participant),
        participant_counter_(session_.participant) {
    if (!model.empty() && model != AgentModelName(scenario_.model)) {
      throw std::invalid_argument("--model " + model + ": the scenario " + options.scenario +
                                  " is model " + AgentModelName(scenario_.model));
    }
    if (id < 1 || static_cast<std::size_t>(id) > scenario_.AgentCount()) {
      throw std::invalid_argument("--id " + std::to_string(id) + ": the scenario has agents 1.." +
                                  std::to_string(scenario_.AgentCount()));
    }
    core_.emplace(MakeAgentCore(scenario_, id));
    waitset_.Attach(slot_reader_);
    waitset_.Attach(session_.stop_guard);
  }

  int Run() {
    if (!WaitForFirstSlot()) return 0;
    const int rc = timing_.Lockstep() ? RunLockstep() : RunRealtime();
    spdlog::info("{} states published, dropped {} bad leader samples, {} bad slots, {} stale ticks",
                 counters_.published, counters_.bad_leader, counters_.bad_slot,
                 counters_.stale_ticks);
    ReportLatency();
    return rc;
  }

 private:
  // The leader starts the run once every agent's LeaderState reader has matched: this
  // agent creates its reader only when it has its first slot from the coordinator, so
  // the run never starts with an agent that does not know its place. (Measured before:
  // slots a second behind the leader's first samples, the agent discovering the two hubs
  // apart; a UAV braking meanwhile started 7 m off its slot.) Nor before this agent's
  // AgentState writer knows the coordinator's reader (the recorder): the first report,
  // the initial state at t = 0, goes out with the run's first step, and a writer sends
  // only to the readers it knows when it writes. Seen once in CI: an agent's t = 0 row
  // missing from the recording and its first leader sample 0.96 s into the run (most
  // likely a discovery packet lost, repaired at the next heartbeat, 1 s).
  // False on a stop request.
  bool WaitForFirstSlot() {
    const std::int64_t since = shell::MonotonicNs();
    bool told = false;
    while (!core_->HasAnySlot() || !RecorderKnowsUs()) {
      if (session_.signals.StopRequested()) return false;
      if (!told && shell::MonotonicNs() - since > kStartWaitNoteNs) {
        spdlog::info(core_->HasAnySlot()
                         ? "have a slot; waiting for the coordinator's AgentState reader"
                         : "waiting for a slot from the coordinator");
        told = true;
      }
      // The waitset wakes on slots, not on matches: poll those more often.
      waitset_.Wait(core_->HasAnySlot() ? DDS_MSECS(10) : DDS_MSECS(100));
      TakeSlots();
    }
    leader_reader_.emplace(leader_topic_, dds::LeaderStateQos(timing_.clock));
    leader_reader_since_ = shell::MonotonicNs();
    waitset_.Attach(*leader_reader_);
    return true;
  }

  // Whether the participant that wrote this agent's slots (the coordinator) has an
  // AgentState reader this agent's writer is matched with.
  bool RecorderKnowsUs() { return slot_source_ && state_writer_.HasMatchedReaderIn(*slot_source_); }

  void TakeSlots() {
    slot_reader_.TakeEach([this](const swarm_FormationSlot& s, const dds_sample_info_t& info) {
      if (auto why = wire::ValidateSlot(s, id_, scenario_.model)) {
        ++counters_.bad_slot;
        spdlog::warn("dropped slot: {}", *why);
        return;
      }
      core_->OfferSlot(wire::SlotFromWire(s));
      if (auto source = slot_reader_.MatchedWriterParticipant(info.publication_handle)) {
        slot_source_ = source;
      }
    });
  }

  // Takes leader samples; appends valid ones to `out`. A sample of an epoch older than
  // the one this agent already runs cannot come from the current leader: dropped.
  void TakeLeaders(std::vector<std::pair<swarm_LeaderState, std::int64_t>>& out) {
    leader_reader_->Take(leader_buffer_);
    const std::int64_t now = shell::MonotonicNs();
    for (const auto& s : leader_buffer_) {
      std::optional<std::string> why = wire::ValidateLeaderState(s);
      if (!why && CurrentEpoch() && s.epoch < *CurrentEpoch()) {
        why = "epoch " + std::to_string(s.epoch) + " is older than the epoch in force (" +
              std::to_string(*CurrentEpoch()) + ")";
      }
      // Realtime agents extrapolate the leaders by now - stamp_ns: a wild stamp would put
      // the leaders at any distance (or overflow) into the law. Comparisons, not a
      // difference, so no overflow here.
      if (!why && !timing_.Lockstep() &&
          (s.stamp_ns > now + kMaxStampSkewNs || s.stamp_ns < now - kMaxStampSkewNs)) {
        why = "stamp_ns " + std::to_string(s.stamp_ns) + " is more than " +
              std::to_string(kMaxStampSkewNs / 1'000'000'000) + " s from this host's clock (" +
              std::to_string(now) + ")";
      }
      if (why) {
        ++counters_.bad_leader;
        if (counters_.bad_leader <= 10) {
          spdlog::warn("dropped leader sample: {}", *why);
        }
        continue;
      }
      out.emplace_back(s, now);
    }
  }

  std::optional<std::uint32_t> CurrentEpoch() const { return core_->current_epoch(); }
  bool HasSlotFor(std::uint32_t epoch) const { return core_->HasSlotFor(epoch); }
  // One control step against the leaders `tau` seconds after the sample `s` (0 in
  // lockstep: the sample itself), predicted along the structure's motion; returns the
  // AgentState of the step.
  swarm_AgentState StepWith(std::uint32_t epoch, const swarm_LeaderState& s, double tau,
                            std::uint64_t tick, double t, double dt) {
    const VirtualLeaders3D leaders = tau == 0.0
                                         ? wire::Leaders3DFromWire(s)
                                         : PredictLeaders(wire::LeaderMotionFromWire(s), tau);
    return wire::AgentStateToWire(id_, tick, t, core_->Step(epoch, leaders, t, dt));
  }
  swarm_AgentState BrakeWith(std::uint64_t tick, double t, double dt) {
    return wire::AgentStateToWire(id_, tick, t, core_->Brake(t, dt));
  }

  void Publish(swarm_AgentState state) {
    // Discovery as this process sees it, counted at most once a second (a read of the
    // built-in topic's cache; star discovery keeps it at 2: leader and coordinator).
    const std::int64_t now = shell::MonotonicNs();
    if (now - participants_counted_ns_ > DDS_SECS(1)) {
      participants_ = static_cast<std::uint16_t>(std::min<std::uint32_t>(
          participant_counter_.RemoteAlive(), std::numeric_limits<std::uint16_t>::max()));
      participants_counted_ns_ = now;
    }
    state.participants = participants_;
    state_writer_.Write(state);
    ++counters_.published;
    last_publish_ns_ = now;
  }

  void KeepAlive() {
    // AgentState has manual-by-topic liveliness: a lockstep agent waiting on its leader
    // must still show it is alive.
    if (shell::MonotonicNs() - last_publish_ns_ > kLivelinessAssertNs) {
      state_writer_.AssertLiveliness();
      last_publish_ns_ = shell::MonotonicNs();
    }
  }

  // Lockstep: every tick in order, exactly one dt each; wait for a slot of a new epoch.
  int RunLockstep() {
    std::deque<swarm_LeaderState> pending;
    std::vector<std::pair<swarm_LeaderState, std::int64_t>> fresh;
    std::uint64_t next_tick = 0;
    while (!session_.signals.StopRequested()) {
      waitset_.Wait(DDS_MSECS(200));
      TakeSlots();
      fresh.clear();
      TakeLeaders(fresh);
      for (const auto& [s, received] : fresh) {
        (void)received;
        const std::uint64_t expected = next_tick + pending.size();
        if (s.tick < expected) {
          ++counters_.stale_ticks;  // a duplicate (e.g. a restarted leader): ignore
        } else if (s.tick > expected) {
          spdlog::error(
              "lockstep tick {} arrived while {} was expected; the run cannot be "
              "reproduced",
              s.tick, expected);
          return 1;
        } else {
          pending.push_back(s);
        }
      }
      while (!pending.empty() && HasSlotFor(pending.front().epoch)) {
        const swarm_LeaderState& s = pending.front();
        Publish(StepWith(s.epoch, s, 0.0, s.tick, s.t, scenario_.dt));
        NoteLatency(s, shell::MonotonicNs());
        if (s.stop) {
          state_writer_.WaitForAcks(DDS_SECS(2));
          return 0;
        }
        pending.pop_front();
        ++next_tick;
      }
      KeepAlive();
    }
    return 0;
  }

  // Realtime: the agent steps when a leader sample arrives, on Cyclone's receive thread
  // (a data-available listener), so a tick costs one wake-up of one thread and uses the
  // sample at its freshest. Measured on 2 cores (scripts/bench_swarm, docs/processes.md):
  // the hand-offs between threads, not the control law, were most of an agent's CPU. The
  // main thread handles slots and signals, and steps on the agent's own clock when no
  // sample has come for 1.5 periods (the leaders extrapolated, then braking once they
  // have been silent for kLeaderTimeout).
  int RunRealtime() {
    rt_.period = timing_.period_ns;
    rt_.fallback = rt_.period * 3 / 2;
    rt_.last_step = shell::MonotonicNs() - rt_.period;
    // The listener takes the leader's samples; the main thread only wakes for slots, a
    // signal, the end of the run or a silent leader.
    waitset_.DetachHandle(leader_reader_->DataCondition());
    // While samples flow the main thread looks in every kIdleCheck only; once the leader
    // has been silent for 1.5 periods it steps every 1.5 periods until samples return.
    const std::int64_t idle_wait = std::max<std::int64_t>(rt_.fallback, kIdleCheckNs);
    std::int64_t wait = idle_wait;
    {
      dds::DataAvailableListener listener(leader_reader_->Handle(), [this] { OnLeaderData(); });
      while (!session_.signals.StopRequested()) {
        waitset_.Wait(wait);
        if (listener.Failed()) {
          throw std::runtime_error("leader sample handling failed: " + listener.FailureMessage());
        }
        std::lock_guard<std::mutex> lock(rt_mutex_);
        if (rt_.stop_seen) break;
        TakeSlots();
        const std::int64_t now = shell::MonotonicNs();
        if (now - rt_.last_step >= rt_.fallback) {
          StepRealtime(now);
          wait = rt_.fallback;
        } else {
          wait = idle_wait;
        }
      }
    }  // the listener is detached here (waits for a call in progress)
    if (rt_.stop_seen) state_writer_.WaitForAcks(DDS_SECS(2));
    return 0;
  }

  // On the receive thread: the leader's new samples, then one step to now.
  void OnLeaderData() {
    std::lock_guard<std::mutex> lock(rt_mutex_);
    if (rt_.stop_seen) return;
    fresh_.clear();
    TakeLeaders(fresh_);
    bool newer = false;
    for (const auto& [s, received] : fresh_) {
      NoteLatency(s, received);
      if (!rt_.latest || s.tick > rt_.latest->tick) {
        rt_.previous = rt_.latest;
        rt_.latest = s;
        rt_.latest_received = received;
        newer = true;
        if (!rt_.started) {
          rt_.before_start.push_back(s);
          while (rt_.before_start.front().stamp_ns < s.stamp_ns - kMaxCatchUpNs) {
            rt_.before_start.pop_front();
          }
        }
      }
      rt_.stop_seen = rt_.stop_seen || s.stop;
    }
    if (!newer && !rt_.stop_seen) return;
    StepRealtime(shell::MonotonicNs());
    if (rt_.stop_seen) session_.stop_guard.Trigger();  // the main thread waits for acks and exits
  }

  // One realtime step: the plant from where it is (the instant rt_.last_step) to `t_now`
  // (call with rt_mutex_ held).
  void StepRealtime(std::int64_t t_now) {
    // Before the leader's first sample the run has not begun: the robot holds its initial
    // state, as in lockstep, and the first step starts from the instant t = 0 describes.
    // Stepping it here would brake a ground robot, and fly a UAV on at v_min, for as long
    // as the processes take to come up: measured, a UAV started 8 m off its slot when the
    // leader matched its readers 1.1 s late.
    const std::optional<swarm_LeaderState>& latest = rt_.latest;
    if (!latest) {
      rt_.last_step = t_now;
      return;
    }
    std::deque<swarm_LeaderState> catch_up;
    if (!rt_.started) {
      // Nor does it move before it knows its slot: the coordinator's slots can come a
      // second or two after the leader's first samples (the agent discovers the two hubs
      // apart). Measured: an agent braking for that second started a UAV 7 m off its slot.
      if (!HasSlotFor(latest->epoch) && !CurrentEpoch()) {
        // Joining a running swarm (started again after a loss, or by `swarm add`): its
        // slot is of an older epoch than the leader's, the coordinator plans it one once it
        // hears the agent. So it stands where it is and reports that (once a period, mode
        // no_leaders), and its first step starts from now.
        if (t_now - rt_.last_hold_report >= rt_.period) {
          const double t_hold = latest->t + static_cast<double>(t_now - latest->stamp_ns) * 1e-9;
          Publish(BrakeWith(rt_.tick++, t_hold, 0.0));
          rt_.last_hold_report = t_now;
          rt_.joining = true;
        }
        rt_.last_step = t_now;
        return;
      }
      rt_.started = true;
      if (rt_.joining) {
        rt_.before_start.clear();  // flown from now, from where it stands
      } else {
        // An agent whose LeaderState reader existed when the run began was one the leader's
        // start waited for: from t = 0, however late its first sample came (the first
        // samples may be lost, best effort, and its reader may learn of the leader's writer
        // a discovery heartbeat, 1 s, after the leader learnt of it: seen in CI, 0.96 s,
        // where this rule used to be "a first sample more than 1 s into the run joined a
        // running swarm"). One whose reader came later (started again into a running
        // swarm, its slot still in force) flies from the first leader sample it took.
        const std::int64_t run_start =
            latest->stamp_ns - static_cast<std::int64_t>(std::llround(latest->t * 1e9));
        const std::int64_t first_seen =
            rt_.before_start.empty() ? run_start : rt_.before_start.front().stamp_ns;
        const bool at_the_start = leader_reader_since_ <= run_start;
        rt_.last_step = std::min(t_now, at_the_start ? run_start : first_seen);
        catch_up.swap(rt_.before_start);
      }
    }
    // Capped so one late step cannot integrate a long gap in one go (the rest of the gap is
    // dropped, not flown), but never below what the main thread may leave between steps
    // when the leader falls silent (kIdleCheckNs). The first step flies the whole way from
    // t = 0 (up to kMaxCatchUpNs) against the leader samples of that time.
    const std::int64_t max_step_ns = !catch_up.empty()
                                         ? kMaxCatchUpNs
                                         : std::max<std::int64_t>(5 * rt_.period, 2 * kIdleCheckNs);
    const std::int64_t t_start = std::clamp(rt_.last_step, t_now - max_step_ns, t_now);
    const double dt = static_cast<double>(t_now - t_start) * 1e-9;
    rt_.last_step = t_now;
    // The report describes the plant where the step starts, at t_start, and the law sees
    // the leaders at that same instant (predicted from the sample of that time): the
    // held input then drives the plant over [t_start, t_now]. Comparing the plant at
    // t_start with the leaders at t_now instead was a common lag of one period in every
    // agent's errors (about 1e-3 rad in e_theta at 20 Hz).
    const double tau = static_cast<double>(t_start - latest->stamp_ns) * 1e-9;
    const double t = latest->t + tau;
    const bool leader_fresh =
        static_cast<double>(t_now - rt_.latest_received) * 1e-9 < kLeaderTimeout;
    std::optional<std::uint32_t> epoch;
    if (leader_fresh) {
      if (HasSlotFor(latest->epoch)) {
        epoch = latest->epoch;
      } else if (CurrentEpoch()) {
        epoch = CurrentEpoch();  // the new slot is on its way: keep the old one
      }
    }
    swarm_AgentState r{};
    if (epoch) {
      // The robot's own control loop runs at the scenario's dt between messages (the
      // leaders predicted to each sub-step): the held-input error is O(dt) of the
      // control period, not of the message period. Each sub-step takes its leaders, and
      // the epoch in force, from the newest sample of its time: a step starts about one
      // period before the sample that wakes it describes, and tracking that sample's new
      // epoch from there put every reshape a period early (and its rows into the old
      // formation's segment). A catch-up likewise.
      const int substeps = std::max(1, static_cast<int>(std::ceil(dt / scenario_.dt - 1e-9)));
      const double h = dt / substeps;
      std::size_t k = 0;
      for (int i = 0; i < substeps; ++i) {
        const std::int64_t at = t_start + static_cast<std::int64_t>(std::llround(i * h * 1e9));
        const swarm_LeaderState* sample = &*latest;
        if (!catch_up.empty()) {
          while (k + 1 < catch_up.size() && catch_up[k + 1].stamp_ns <= at) ++k;
          if (catch_up[k].stamp_ns <= at || k == 0) sample = &catch_up[k];
        } else if (at < latest->stamp_ns && rt_.previous && rt_.previous->stamp_ns <= at &&
                   rt_.previous->tick + 1 == latest->tick) {
          sample = &*rt_.previous;
        }
        const double sample_tau = static_cast<double>(at - sample->stamp_ns) * 1e-9;
        const std::uint32_t step_epoch = HasSlotFor(sample->epoch) ? sample->epoch : *epoch;
        swarm_AgentState step =
            StepWith(step_epoch, *sample, sample_tau, rt_.tick, sample->t + sample_tau, h);
        if (i == 0) r = step;
      }
    } else {
      r = BrakeWith(rt_.tick, t, dt);
    }
    Publish(r);
    ++rt_.tick;
  }

  // One leader sample taken at `taken_ns`: its tick, when, and how old it was by the
  // leader's write time (transport) and by the instant it describes (due time).
  struct LatencySample {
    std::uint64_t tick;
    std::int64_t taken_ns;
    std::int64_t transport_ns;
    std::int64_t due_ns;
  };
  void NoteLatency(const swarm_LeaderState& s, std::int64_t taken_ns) {
    // Every sample only when a latency log was asked for (the benchmark); the exit report
    // keeps the latest kMaxLatencySamples.
    if (!latency_log_.empty()) {
      latency_samples_.push_back({s.tick, taken_ns, taken_ns - s.sent_ns, taken_ns - s.stamp_ns});
    }
    if (latencies_.size() < kMaxLatencySamples) {
      latencies_.push_back(taken_ns - s.sent_ns);
    } else {
      latencies_[latency_count_ % kMaxLatencySamples] = taken_ns - s.sent_ns;
    }
    ++latency_count_;
  }

  void ReportLatency() {
    if (latencies_.empty()) return;
    std::vector<std::int64_t> sorted = latencies_;
    std::sort(sorted.begin(), sorted.end());
    const auto at = [&](double q) {
      return static_cast<double>(
                 sorted[static_cast<std::size_t>(q * static_cast<double>(sorted.size() - 1))]) *
             1e-3;
    };
    spdlog::info("leader->agent latency median {:.1f} us, p99 {:.1f} us ({} samples)", at(0.5),
                 at(0.99), sorted.size());
    if (!latency_log_.empty()) {
      // One line per sample: tick, take time (CLOCK_MONOTONIC ns), transport latency and
      // age since the due time (ns). scripts/bench_swarm windows them by the take time.
      std::ofstream out(latency_log_);
      for (const LatencySample& l : latency_samples_) {
        out << l.tick << ' ' << l.taken_ns << ' ' << l.transport_ns << ' ' << l.due_ns << '\n';
      }
    }
  }

  shell::RunOptions options_;
  std::uint32_t id_;
  std::string latency_log_;
  Scenario scenario_;
  shell::RunTiming timing_;        ///< the leader's tick period, as the leader derives it
  shell::ProcessSession session_;  ///< signals, domain, participant, stop guard
  dds::Topic<swarm_LeaderState> leader_topic_;
  dds::Topic<swarm_FormationSlot> slot_topic_;
  dds::Topic<swarm_AgentState> state_topic_;
  // Created once the first slot is here (WaitForFirstSlot).
  std::optional<dds::Reader<swarm_LeaderState>> leader_reader_;
  std::int64_t leader_reader_since_ = 0;  ///< when it was created (CLOCK_MONOTONIC ns)
  dds::Reader<swarm_FormationSlot> slot_reader_;
  dds::Writer<swarm_AgentState> state_writer_;
  dds::WaitSet waitset_;
  dds::ParticipantCounter participant_counter_;
  std::uint16_t participants_ = 0;
  std::int64_t participants_counted_ns_ = 0;
  std::optional<AgentCore> core_;  // made once the id is checked
  std::vector<swarm_LeaderState> leader_buffer_;
  std::optional<dds_guid_t> slot_source_;  ///< the participant of the latest slot's writer
  // Realtime loop state, shared by the listener (receive thread) and the main thread.
  struct RealtimeState {
    std::int64_t period = 0;
    std::int64_t fallback = 0;
    std::int64_t last_step = 0;  // the instant the plant's state describes
    bool started = false;        // the first step (from t = 0) has been taken
    bool joining = false;        // it came into a running swarm and waited for a slot
    std::int64_t last_hold_report = 0;
    // Before that: the leader samples since t = 0, which the first step flies against.
    std::deque<swarm_LeaderState> before_start;
    std::optional<swarm_LeaderState> latest;
    // The sample before `latest`: the leaders (and the epoch in force) of the instants
    // before latest's own, which most of a step lies in.
    std::optional<swarm_LeaderState> previous;
    std::int64_t latest_received = 0;
    std::uint64_t tick = 0;
    bool stop_seen = false;
  };
  std::mutex rt_mutex_;
  RealtimeState rt_;
  std::vector<std::pair<swarm_LeaderState, std::int64_t>> fresh_;
  std::vector<std::int64_t> latencies_;  // transport latencies (ns), for the exit report
  std::vector<LatencySample> latency_samples_;
  std::size_t latency_count_ = 0;
  std::int64_t last_publish_ns_ = 0;
  Counters counters_;
};

}  // namespace
}  // namespace swarm

int main(int argc, char** argv) {
  // One malloc arena: the control step runs on Cyclone's receive thread (RunRealtime), and
  // glibc would give that thread an arena of its own (measured: +0.9 MB RSS per agent).
  mallopt(M_ARENA_MAX, 1);
  return swarm::shell::RunMain("swarm-agent", [&] {
    CLI::App app{"swarm-agent: one robot of the swarm"};
    swarm::shell::RunOptions options;
    int id = 0;
    std::string latency_log;
    std::string model;
    swarm::shell::AddRunOptions(app, options);
    app.add_option("--model", model,
                   "2d or 3d: the plant and control law; must match the scenario's model "
                   "(default: the scenario's)")
        ->check(CLI::IsMember({"2d", "3d"}));
    app.add_option("--id", id, "agent id, 1..N")->required()->check(CLI::PositiveNumber);
    app.add_option("--latency-log", latency_log,
                   "write leader->agent latencies (ns) here (default: "
                   "$SWARM_LATENCY_DIR/agent-ID.latency if that is set)");
    if (auto exit_status = swarm::shell::ParseCommandLine(app, argc, argv)) return *exit_status;
    if (const char* dir = std::getenv("SWARM_LATENCY_DIR"); latency_log.empty() && dir && *dir) {
      latency_log = std::string(dir) + "/agent-" + std::to_string(id) + ".latency";
    }
    swarm::AgentProcess process(options, id, latency_log, model);
    return process.Run();
  });
}

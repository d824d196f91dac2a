// swarm-target: the ground target of a surveillance run (chapter IV) as its own process.
// A unicycle at the scenario's speed with the scripted turn rate omega_t(t), integrated by
// the same virtual-structure path arithmetic swarm-sim uses for VL1, published as
// TargetState every tick. The leader puts VL1 on it.
//   lockstep: tick k has t = k dt; the target runs at most --window ticks ahead of the
//             leader's latest LeaderState (so its keep-all stream stays short);
//   realtime: it holds its initial state until the leader's first sample fixes t = 0,
//             then publishes on the wall clock at --rate, each sample stamped with the
//             instant it describes (the leader extrapolates it by its age).

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>
#include <vector>

#include "idl/command_line.h"
#include "idl/dds.h"
#include "idl/qos.h"
#include "idl/shell.h"
#include "idl/wire.h"
#include "leader/structure/virtual_structure.h"

namespace swarm {
namespace {

class TargetProcess {
 public:
  TargetProcess(const shell::RunOptions& options, int window, double start_timeout)
      : window_(window),
        start_timeout_(start_timeout),
        scenario_(shell::LoadRunScenario(options)),
        timing_(shell::TimingOf(options, scenario_)),
        session_(dds::ProcessRole::kTarget, options, "swarm-target"),
        target_topic_(session_.participant),
        leader_topic_(session_.participant),
        target_writer_(target_topic_, dds::TargetStateQos(timing_.clock)),
        leader_reader_(leader_topic_, dds::LeaderStateQos(timing_.clock)),
        waitset_(session_.participant) {
    if (!scenario_.surveillance.enabled) {
      throw std::invalid_argument("scenario " + options.scenario +
                                  " has no surveillance section: there is no target to fly");
    }
    vs_.emplace(scenario_.leader, scenario_.leader_initial);
    waitset_.Attach(leader_reader_);
    waitset_.Attach(session_.stop_guard);
  }

  int Run() {
    const auto deadline = shell::MonotonicNs() + static_cast<std::int64_t>(start_timeout_ * 1e9);
    while (target_writer_.PublicationMatchedCount() < 1) {
      if (session_.signals.StopRequested()) return 0;
      if (shell::MonotonicNs() > deadline) {
        spdlog::error("no leader matched after {:.0f} s; giving up", start_timeout_);
        return 1;
      }
      waitset_.Wait(DDS_MSECS(50));
    }
    const int rc = timing_.Lockstep() ? RunLockstep() : RunRealtime();
    target_writer_.WaitForAcks(DDS_SECS(2));
    spdlog::info("published ticks 0..{}; {} bad leader samples", published_ - 1, bad_leader_);
    return rc;
  }

 private:
  int RunLockstep() {
    const std::int64_t last = timing_.last_tick;
    for (std::int64_t k = 0; k <= last; ++k) {
      while (!session_.signals.StopRequested() && !leader_stopped_ && leader_tick_ < k - window_) {
        waitset_.Wait(DDS_MSECS(100));
        TakeLeaders();
      }
      TakeLeaders();
      if (session_.signals.StopRequested() || leader_stopped_) return 0;
      Publish(k, timing_.TimeOf(k), shell::MonotonicNs());
      if (k < last) vs_->Step(timing_.dt);
    }
    return 0;
  }

  int RunRealtime() {
    const std::int64_t period_ns = timing_.period_ns;
    // Before the run starts: the initial state, repeated, so the leader has tick 0.
    while (!session_.signals.StopRequested() && !leader_start_ns_) {
      Publish(0, 0.0, shell::MonotonicNs());
      waitset_.Wait(period_ns);
      TakeLeaders();
    }
    if (!leader_start_ns_) return 0;
    // One tick beyond the leader's last, so the leader's last tick has a sample to ride.
    const std::int64_t last = timing_.last_tick + 1;
    for (std::int64_t k = 1; k <= last && !leader_stopped_; ++k) {
      vs_->Step(timing_.dt);
      const std::int64_t due = *leader_start_ns_ + k * period_ns;
      for (std::int64_t now = shell::MonotonicNs(); now < due && !session_.signals.StopRequested();
           now = shell::MonotonicNs()) {
        waitset_.Wait(due - now);
        TakeLeaders();
      }
      if (session_.signals.StopRequested()) return 0;
      Publish(k, timing_.TimeOf(k), due);
    }
    return 0;
  }

  void Publish(std::int64_t k, double t, std::int64_t stamp_ns) {
    const VirtualStructureState& s = vs_->state();
    wire::TargetObservation o;
    o.tick = static_cast<std::uint64_t>(k);
    o.t = t;
    o.position = s.position;
    o.heading = s.path_heading;
    o.speed = s.speed;
    o.omega = scenario_.leader.path_rate.Value(s.t);
    o.omega_dot = scenario_.leader.path_rate.Derivative(s.t);
    o.stamp_ns = stamp_ns;
    target_writer_.Write(wire::TargetStateToWire(o));
    published_ = std::max(published_, k + 1);
  }

  void TakeLeaders() {
    leader_reader_.Take(leader_buffer_, 256);
    for (const swarm_LeaderState& s : leader_buffer_) {
      if (wire::ValidateLeaderState(s)) {
        ++bad_leader_;
        continue;
      }
      leader_tick_ = std::max(leader_tick_, static_cast<std::int64_t>(s.tick));
      if (!leader_start_ns_) leader_start_ns_ = s.stamp_ns - std::llround(s.t * 1e9);
      leader_stopped_ = leader_stopped_ || s.stop;
    }
  }

  int window_;
  double start_timeout_;
  Scenario scenario_;
  shell::RunTiming timing_;
  std::optional<VirtualStructure> vs_;
  shell::ProcessSession session_;  ///< signals, domain, participant, stop guard
  dds::Topic<swarm_TargetState> target_topic_;
  dds::Topic<swarm_LeaderState> leader_topic_;
  dds::Writer<swarm_TargetState> target_writer_;
  dds::Reader<swarm_LeaderState> leader_reader_;
  dds::WaitSet waitset_;
  std::vector<swarm_LeaderState> leader_buffer_;
  std::int64_t leader_tick_ = -1;
  std::optional<std::int64_t> leader_start_ns_;
  bool leader_stopped_ = false;
  std::int64_t published_ = 0;
  long bad_leader_ = 0;
};

}  // namespace
}  // namespace swarm

int main(int argc, char** argv) {
  return swarm::shell::RunMain("swarm-target", [&] {
    CLI::App app{"swarm-target: the ground target of a surveillance run"};
    swarm::shell::RunOptions options;
    int window = 16;
    double start_timeout = 60.0;
    swarm::shell::AddRunOptions(app, options);
    app.add_option("--window", window, "lockstep: ticks the target may run ahead of the leader")
        ->check(CLI::Range(1, 200));
    app.add_option("--start-timeout", start_timeout, "s to wait for the leader")
        ->check(CLI::Range(0.1, 3600.0));
    if (auto exit_status = swarm::shell::ParseCommandLine(app, argc, argv)) return *exit_status;
    swarm::TargetProcess process(options, window, start_timeout);
    return process.Run();
  });
}

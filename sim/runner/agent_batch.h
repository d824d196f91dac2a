#pragma once
// The in-process runner's fast path for large 2D studies (many agents, parameter sweeps):
// every agent's plant and law state laid out by field (a structure of arrays) and stepped
// four agents at a time on the vector unit (AVX2 + FMA), on one or more threads.
//
// It computes what AgentCore / FormationController2D compute for each agent, in the same
// order of operations, but with the vector sin, cos and atan2 of glibc's libmvec and with
// fused multiply-adds, so it equals the per-agent path to about 1e-12, not to the bit
// (tests/agent_batch_test.cpp compares every reported field). Runs compared byte for byte
// with the agent processes stay on the per-agent path (Simulation's default).
//
// The vector kernel covers the regular mode: the law designed for the hold (docs/math.md
// section 8) or eq. 2.9 held, the robust term (eq. 3.6-3.12), the input limits, the input
// disturbance and the sensor. An agent that needs anything else this tick (the standstill
// hysteresis in or into polar mode, the at-leader or low-speed fallback, no leaders, a
// prediction that ends on VL1) is stepped by FormationController2D itself on its state
// gathered from the arrays, so those cases are the per-agent code, not a second copy.
//
// The leaders' samples and their trend (math.md 8.4) are the same for every agent of an
// in-process run: they are kept once, not per agent.

#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <exception>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "agent/control/agent_core.h"
#include "config/scenario/scenario.h"

namespace swarm {

/// Why the batch cannot run `scenario` (empty: it can). Only 2D runs are laid out for the
/// vector unit; a 3D run takes the per-agent path.
std::string AgentBatchRefusal(const Scenario& scenario);

/// True when this CPU has the vector unit the kernel is compiled for (AVX2 and FMA).
/// Without it every agent takes the per-agent law (the same results, at its speed).
bool AgentBatchVectorized();

class AgentBatch2D {
 public:
  /// The scenario's agents with its controller options, disturbance and sensor, stepped on
  /// `threads` threads (>= 1; the calling thread is one of them). Throws
  /// std::invalid_argument when AgentBatchRefusal(scenario) is not empty or threads < 1.
  AgentBatch2D(const Scenario& scenario, int threads);
  ~AgentBatch2D();
  AgentBatch2D(const AgentBatch2D&) = delete;
  AgentBatch2D& operator=(const AgentBatch2D&) = delete;

  std::size_t size() const { return count_; }

  /// Every agent tracks its slot of `formation` (agent i: slots[i-1]) from the next step
  /// on, as epoch `epoch`: the first call starts the laws, later ones reshape
  /// (FormationController2D::Start / Reslot). Throws std::invalid_argument for a slot
  /// count other than size() or a slot the law cannot track.
  void Track(std::uint32_t epoch, const std::vector<Slot>& slots);

  /// One step at run time t against `leaders` (their planar geometry), each agent's input
  /// held over dt. With `report` each agent's AgentTickReport is kept for Report(); without
  /// it only what the next step needs is written. Requires a Track first.
  void Step(const StepLeaders& leaders, double t, double dt, bool report);

  /// Agent i's (0-based) report of the latest Step(..., report = true).
  const AgentTickReport& Report(std::size_t i) const { return reports_[i]; }

  /// Agent i's (0-based) plant state now.
  UnicycleState State(std::size_t i) const;

  /// How many agent-steps the vector kernel took and how many the per-agent law (the
  /// cases named in the file comment), since construction.
  struct LaneCounts {
    std::uint64_t vector = 0;
    std::uint64_t per_agent = 0;
  };
  LaneCounts lane_counts() const;

  /// What one step needs to know besides the agents (public for the kernel's file only).
  struct Tick;

 private:
  void StepRange(const Tick& tick, std::size_t begin, std::size_t end, LaneCounts& counts);
  void StepPerAgent(const Tick& tick, std::size_t i);
  void Worker(std::size_t index);

  std::size_t count_ = 0;   // agents
  std::size_t padded_ = 0;  // count_ rounded up to the vector width
  FormationController2D law_;
  InputDisturbance disturbance_;
  bool disturbed_ = false;
  std::optional<SensorParams> sensor_;
  bool vectorized_ = false;
  std::uint32_t epoch_ = 0;
  bool tracking_ = false;

  // Per agent, by field (padded_ long, 32-byte aligned through AlignedArray).
  struct Arrays;
  std::unique_ptr<Arrays> a_;
  std::vector<AgentTickReport> reports_;

  // What every agent's law remembers alike (math.md 8.4, 8.2): the leaders' samples and
  // the channels' designs for the hold.
  ControllerState::Hold shared_;

  // Worker threads: thread w steps range w + 1 of ranges_; the caller steps range 0.
  std::vector<std::pair<std::size_t, std::size_t>> ranges_;
  std::vector<std::thread> workers_;
  std::vector<LaneCounts> counts_;  // per range
  std::mutex mutex_;
  std::condition_variable wake_, done_;
  std::uint64_t generation_ = 0;
  std::size_t pending_ = 0;
  bool stopping_ = false;
  const Tick* tick_ = nullptr;
  std::exception_ptr failure_;
};

}  // namespace swarm

#pragma once
// The live view's model (docs/processes.md, "The view"): what the page draws, kept apart
// from DDS and HTTP so it is tested alone. The coordinator feeds it every agent and leader
// sample it takes; the view server asks it for a frame at its own rate and encodes it as
// compact JSON (view_json.h).
//
// A frame is one coherent tick in lockstep: the newest tick every live agent and the
// leader have reported, with each agent's state of that very tick (kept in a short ring
// per agent; the lockstep leader runs at most its window ahead of the slowest agent), so
// agents, slots and leaders on the page belong together and equal the recording's row of
// that tick. Realtime agents count their own ticks: a realtime frame is the leader's
// newest tick with each agent's newest state.
//
// Trails and the pos_err sparklines come from history rows: every agent's position and
// pos_err at ticks spaced `history_period` apart in run time, kept for the last
// kMaxHistoryRows rows, each numbered so a page that joins late gets the retained rows
// once and then only new ones.

#include <cstdint>
#include <deque>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "agent/control/sensor_footprint.h"
#include "coordinator/plan/formation.h"
#include "leader/structure/virtual_structure.h"

namespace swarm::view {

/// What the page needs to know of the run once.
struct ViewSetup {
  std::string scenario;
  AgentModel model = AgentModel::k2D;
  int agent_count = 0;
  double dt = 0.0;        ///< s per leader tick
  double duration = 0.0;  ///< s
  bool lockstep = true;
  /// Surveillance runs: the sensor whose footprints the page draws (VL1 is the target).
  std::optional<SensorParams> sensor;
  /// An agent not heard for this long is shown lost (in lockstep, unless it has answered
  /// the leader's newest tick: then it waits for the leader).
  std::int64_t lease_ns = 1'500'000'000;
  /// Run time between history rows (trails, sparklines), s.
  double history_period = 0.25;
};

/// One agent on the page.
struct AgentView {
  bool heard = false;  ///< false: no sample yet (the rest is meaningless)
  bool alive = false;
  bool detected = false;  ///< surveillance: the target is in its footprint
  std::uint64_t tick = 0;
  double t = 0.0;
  double x = 0.0;
  double y = 0.0;
  double theta = 0.0;
  double pos_err = 0.0;
};

/// The leaders and the virtual structure of one tick, as the page draws them.
struct LeaderView {
  std::uint64_t tick = 0;
  double t = 0.0;
  std::uint32_t epoch = 0;
  Eigen::Vector2d vl1 = Eigen::Vector2d::Zero();
  Eigen::Vector2d vl2 = Eigen::Vector2d::Zero();
  double frame_angle = 0.0;   ///< Theta_B, rad
  double path_heading = 0.0;  ///< psi, rad
  double speed = 0.0;         ///< v_VS, m/s (the guide speed)
  double turn_rate = 0.0;     ///< psi', rad/s (the guide turn rate)
};

/// LeaderView of a leader snapshot; the turn rate is psi' = (v1 x a1) / |v1|^2 of VL1
/// (0 at standstill, where the path has no heading rate).
LeaderView LeaderViewOf(std::uint64_t tick, std::uint32_t epoch, const LeaderSnapshot& s);

/// Everything the page draws at one instant.
struct ViewFrame {
  std::optional<LeaderView> leader;  ///< none before the first leader sample
  std::uint64_t tick = 0;            ///< the frame's tick (the leader's)
  double t = 0.0;                    ///< its run time, s
  std::uint32_t epoch = 0;
  std::string formation;
  std::vector<Slot> slots;  ///< the epoch's slots, agent i at slots[i-1]
  std::vector<AgentView> agents;
  double wall_s = 0.0;  ///< wall time since the view started
};

/// One history row: run time t and per agent {x, y, pos_err} (NaN: not heard yet).
struct HistoryRow {
  std::uint64_t index = 0;  ///< the row's number since the start of the run
  double t = 0.0;
  std::vector<float> values;  ///< 3 per agent: x, y, pos_err
};

/// The live run's model. Not thread-safe: the view server guards it with a mutex.
class ViewModel {
 public:
  static constexpr std::size_t kRingTicks = 64;  ///< > the lockstep leader's window (16)
  static constexpr std::size_t kMaxHistoryRows = 480;

  /// Throws std::invalid_argument for agent_count < 1, dt <= 0 or history_period <= 0.
  explicit ViewModel(ViewSetup setup);

  const ViewSetup& setup() const { return setup_; }

  /// The slots of an epoch (a later call for the same epoch replaces them).
  void ObserveFormation(std::uint32_t epoch, const Formation& formation);
  void ObserveLeader(const LeaderView& leader);
  /// `sample.tick`, `t`, pose, pos_err and detected; `id` 1-based, others are ignored.
  void ObserveAgent(int id, const AgentView& sample, std::int64_t now_ns);
  /// After a batch of samples: moves the coherent tick on and appends the history rows
  /// it passed.
  void Advance(std::int64_t now_ns);

  /// The current frame (alive flags as of now_ns).
  ViewFrame Frame(std::int64_t now_ns, double wall_s) const;
  /// Retained history rows with index >= first.
  std::vector<HistoryRow> HistorySince(std::uint64_t first) const;
  /// The index the next history row will get.
  std::uint64_t HistoryEnd() const { return next_row_; }

 private:
  struct AgentTrack {
    std::vector<AgentView> ring;  ///< by tick % kRingTicks (lockstep)
    AgentView latest;
    std::int64_t heard_ns = 0;
  };

  bool Alive(const AgentTrack& a, std::int64_t now_ns) const;
  /// The agent's state at `tick` (the newest one up to it if the ring lost it).
  const AgentView& AgentAt(const AgentTrack& a, std::uint64_t tick) const;
  std::optional<std::uint64_t> CoherentTick(std::int64_t now_ns) const;
  void AppendHistory(std::uint64_t tick, double t);

  ViewSetup setup_;
  std::int64_t history_ticks_;  ///< history_period in ticks (>= 1)
  std::vector<AgentTrack> agents_;
  std::vector<std::optional<LeaderView>> leader_ring_;
  std::optional<LeaderView> latest_leader_;
  std::map<std::uint32_t, Formation> formations_;
  std::optional<std::uint64_t> coherent_tick_;
  std::optional<std::uint64_t> last_history_tick_;
  std::deque<HistoryRow> history_;
  std::uint64_t next_row_ = 0;
};

}  // namespace swarm::view

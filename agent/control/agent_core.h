#pragma once
// One robot's life, middleware-free: its plant state, its controller's state, and the
// slots it has been given per formation epoch. Both runners drive these objects: the
// process shell (swarm-agent) feeds one of them leader samples and slots from the wire,
// the in-process Simulation (swarm-sim) feeds one per agent from the scenario, so a
// lockstep run reproduces swarm-sim by construction.
//
// 2D and 3D agents sit behind the one AgentCore: the epoch bookkeeping is common, the
// model (plant, law, what it reports) is an AgentDynamics chosen once, when the core is
// made (MakeAgentCore2D / MakeAgentCore3D; from a Scenario: agent/setup/agent_factory.h).

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>

#include "agent/control/formation_controller.h"
#include "agent/control/formation_controller3d.h"
#include "agent/control/input_disturbance.h"
#include "agent/control/sensor_footprint.h"
#include "agent/control/unicycle.h"
#include "agent/control/unicycle3d.h"
#include "agent/control/virtual_leaders.h"

namespace swarm {

/// A slot as the coordinator assigns it: which formation epoch it belongs to.
struct SlotAssignment {
  std::uint32_t epoch = 0;
  std::string formation;
  Slot slot;
  /// The slot vector in frame B that a 3D agent tracks (as received: FormationSlot.slot_b).
  Eigen::Vector3d slot_b = Eigen::Vector3d::Zero();
};

/// The assignment of `slot` for `epoch` with slot_b = SlotVector3D(slot), as the
/// coordinator publishes it (wire::SlotToWire): what the in-process runner offers.
SlotAssignment AssignSlot(std::uint32_t epoch, const std::string& formation, const Slot& slot);

/// The slots an agent holds per formation epoch: newer epochs may arrive ahead of the
/// leader naming them; once an epoch is in force, older ones can never be needed again.
class EpochSlots {
 public:
  /// Stores the assignment for its epoch (a newer one for the same epoch replaces it);
  /// epochs older than the one in force are ignored.
  void Offer(const SlotAssignment& assignment);
  bool Has(std::uint32_t epoch) const { return slots_.count(epoch) != 0; }
  /// Some slot has been offered (for any epoch).
  bool Any() const { return !slots_.empty(); }
  std::optional<std::uint32_t> current() const { return current_; }
  /// Puts `epoch` in force (requires Has(epoch)); `changed` is true when it was not.
  struct Activation {
    const SlotAssignment& assignment;
    bool changed;
  };
  Activation Activate(std::uint32_t epoch) {
    // The epoch in force is the oldest one kept (older ones are erased, never re-offered).
    return current_ == epoch ? Activation{slots_.begin()->second, false} : Switch(epoch);
  }

 private:
  Activation Switch(std::uint32_t epoch);

  std::optional<std::uint32_t> current_;
  std::map<std::uint32_t, SlotAssignment> slots_;
};

/// What an agent reports for one tick: its state before the step and the control it
/// applied over the step. One type for both models, the union of what AgentState carries:
/// a 2D agent fills `state`, `control` and `detected`, a 3D agent `state_3d` and
/// `control_3d` (the other model's fields keep their defaults). It is also the row a run
/// records (sim/record/run_samples.h: AgentSample).
struct AgentTickReport {
  int id = 0;  ///< 1-based
  // 2D agents (model == AgentModel::k2D).
  UnicycleState state;
  ControlOutput control;
  /// Surveillance runs: the target (VL1) lay in this agent's sensor footprint.
  bool detected = false;
  // 3D agents (model == AgentModel::k3D). Every member has a default initializer, so
  // a 2D row can be written {id, state, control, detected}.
  Unicycle3DState state_3d{};
  ControlOutput3D control_3d{};
  AgentModel model = AgentModel::k2D;
  /// The formation epoch whose slot the law tracked (the one in force when braking).
  std::uint32_t epoch = 0;
};

/// The leaders of one step as both models' laws read them: VL1 and VL2 as 3D point
/// kinematics, their horizontal parts (all a 2D agent tracks; 2D runs carry z = 0) and each
/// law's leader geometry. Computed once and shared by every agent stepping against the
/// same leaders (the in-process runner's tick): the geometry is the same for all.
struct StepLeaders {
  StepLeaders() = default;
  explicit StepLeaders(const VirtualLeaders3D& leaders);

  VirtualLeaders3D spatial;
  VirtualLeaders planar;
  LeaderGeometry geometry;       ///< ComputeLeaderGeometry(planar)
  LeaderGeometry3D geometry_3d;  ///< equal to ComputeLeaderGeometry3D(spatial)
};

/// One agent model: a plant with its state, its formation law with the law's state, and
/// how a step of them is reported. AgentCore owns one and does the epoch bookkeeping.
class AgentDynamics {
 public:
  virtual ~AgentDynamics() = default;
  virtual AgentModel model() const = 0;
  /// Throws std::invalid_argument for a slot this model cannot track.
  virtual void CheckSlot(const SlotAssignment& assignment) const = 0;
  /// The slot of `assignment` comes into force (the first one, or a reshape).
  virtual void Track(const SlotAssignment& assignment) = 0;
  /// Evaluates the law at run time t against `leaders` and advances the plant by dt. Sets
  /// every field of `report` its model fills (the state before the step and the control)
  /// and no other (AgentCore sets id, model and epoch). Called only after Track.
  virtual void Step(const StepLeaders& leaders, double t, double dt, AgentTickReport& report) = 0;
  /// No usable leader: brakes (see AgentCore::Brake), reported likewise.
  virtual void Brake(double t, double dt, AgentTickReport& report) = 0;
};

class AgentCore {
 public:
  /// `dynamics` must not be null.
  AgentCore(int id, std::unique_ptr<AgentDynamics> dynamics);

  int id() const { return id_; }
  AgentModel model() const { return model_; }

  /// Stores a slot for its epoch (a newer assignment for the same epoch replaces it).
  /// Epochs older than the one in force are ignored. Throws std::invalid_argument for a
  /// slot the model cannot track (2D: not finite with d > 0; 3D: slot_b not finite; the
  /// shell validates first).
  void OfferSlot(const SlotAssignment& assignment);
  bool HasSlotFor(std::uint32_t epoch) const { return slots_.Has(epoch); }
  bool HasAnySlot() const { return slots_.Any(); }
  /// Epoch the controller currently tracks (nullopt before the first tick).
  std::optional<std::uint32_t> current_epoch() const { return slots_.current(); }

  /// One step at run time t: evaluates the law on the current state against `leaders`
  /// with the slot of `epoch` (switching slot if the epoch changed), then advances the
  /// plant by dt with the disturbance at t. Requires HasSlotFor(epoch), else throws
  /// std::logic_error. The step's report goes to `report`: id, model, epoch and every
  /// field of this core's model are set, the other model's fields are left as they are
  /// (the in-process runner reuses one report for all its agents, of one model).
  void Step(std::uint32_t epoch, const StepLeaders& leaders, double t, double dt,
            AgentTickReport& report) {
    if (slots_.current() != epoch) dynamics_->Track(slots_.Activate(epoch).assignment);
    Label(report, epoch);
    dynamics_->Step(leaders, t, dt, report);
  }
  /// The same against leaders given as 3D point kinematics (a 2D agent uses their
  /// horizontal parts), the report returned.
  AgentTickReport Step(std::uint32_t epoch, const VirtualLeaders3D& leaders, double t, double dt) {
    AgentTickReport report;
    Step(epoch, StepLeaders(leaders), t, dt, report);
    return report;
  }

  /// No usable leader: brake to a standstill (design: an agent that loses the leader
  /// stops instead of driving on), 2D along the heading within the input limits, 3D by
  /// FormationController3D's no-leaders fallback. Reported as no_leaders, with the epoch
  /// in force (0 before the first).
  AgentTickReport Brake(double t, double dt);

 private:
  void Label(AgentTickReport& report, std::uint32_t epoch) const {
    report.id = id_;
    report.model = model_;
    report.epoch = epoch;
  }

  int id_;
  AgentModel model_;
  std::unique_ptr<AgentDynamics> dynamics_;
  EpochSlots slots_;
};

/// A 2D agent (eq. 2.5, FormationController2D). `disturbance` is what this robot's plant
/// adds to the commands [omega, u] (the simulated world; its tau channel is not used);
/// with a `sensor` (surveillance runs) each
/// step reports whether VL1, the target, lies in the sensor footprint (eq. 4.6) of the
/// state before the step. Throws std::invalid_argument for invalid options.
AgentCore MakeAgentCore2D(int id, const UnicycleState& initial, const ControllerOptions& options,
                          const InputDisturbance& disturbance = {},
                          const std::optional<SensorParams>& sensor = std::nullopt);

/// A 3D agent (eq. 2.10, FormationController3D), the slot taken as the vector slot_b in
/// frame B. `disturbance` is what this robot's plant adds to the commands
/// [omega, tau, u] (DisturbanceAt3D). No sensor (the scenario loader refuses surveillance
/// for 3D runs). Throws std::invalid_argument for invalid options.
AgentCore MakeAgentCore3D(int id, const Unicycle3DState& initial,
                          const ControllerOptions3D& options,
                          const InputDisturbance& disturbance = {});

}  // namespace swarm

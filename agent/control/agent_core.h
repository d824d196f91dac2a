#pragma once
// One robot's life, middleware-free: its plant state, its controller, and the slots it
// has been given per formation epoch. The process shell (swarm-agent) feeds it leader
// samples and slots from the wire; the same arithmetic as the in-process Simulation, so
// a lockstep run reproduces swarm-sim to rounding.

#include <cstdint>
#include <map>
#include <optional>
#include <string>

#include "agent/control/formation_controller.h"
#include "agent/control/formation_controller3d.h"
#include "agent/control/input_disturbance.h"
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

/// The slots an agent holds per formation epoch: newer epochs may arrive ahead of the
/// leader naming them; once an epoch is in force, older ones can never be needed again.
class EpochSlots {
 public:
  /// Stores the assignment for its epoch (a newer one for the same epoch replaces it);
  /// epochs older than the one in force are ignored.
  void Offer(const SlotAssignment& assignment);
  bool Has(std::uint32_t epoch) const { return slots_.count(epoch) != 0; }
  std::optional<std::uint32_t> current() const { return current_; }
  /// Puts `epoch` in force (requires Has(epoch)); `changed` is true when it was not.
  struct Activation {
    const SlotAssignment& assignment;
    bool changed;
  };
  Activation Activate(std::uint32_t epoch);

 private:
  std::optional<std::uint32_t> current_;
  std::map<std::uint32_t, SlotAssignment> slots_;
};

/// What the agent reports for one tick: its state before the step and the control it
/// applied over the step.
struct AgentTickReport {
  std::uint32_t epoch = 0;
  UnicycleState state;
  ControlOutput control;
  /// Surveillance runs: the target lay in the sensor footprint (set by the shell).
  bool detected = false;
};

class AgentCore {
 public:
  /// `disturbance` is what this robot's plant adds to the commands (the simulated world).
  AgentCore(int id, const UnicycleState& initial, const ControllerOptions& options,
            const InputDisturbance& disturbance = {});

  int id() const { return id_; }
  const UnicycleState& state() const { return state_; }

  /// Stores a slot for its epoch (a newer assignment for the same epoch replaces it).
  /// Epochs older than the one in force are ignored. Throws std::invalid_argument for a
  /// slot that is not finite with d > 0 (the shell validates first).
  void OfferSlot(const SlotAssignment& assignment);
  bool HasSlotFor(std::uint32_t epoch) const { return slots_.Has(epoch); }
  /// Epoch the controller currently tracks (nullopt before the first tick).
  std::optional<std::uint32_t> current_epoch() const { return slots_.current(); }

  /// One step at run time t: evaluates the law on the current state against `leaders`
  /// with the slot of `epoch` (switching slot if the epoch changed), then advances the
  /// plant by dt (with the disturbance at t). Requires HasSlotFor(epoch).
  AgentTickReport Step(std::uint32_t epoch, const VirtualLeaders& leaders, double t, double dt);

  /// No usable leader: brake to a standstill along the heading (design: an agent that
  /// loses the leader stops instead of driving on). Reported as kNoLeaders.
  AgentTickReport Brake(double t, double dt);

 private:
  UnicycleInput Executed(const UnicycleInput& command, double t) const;

  int id_;
  UnicycleState state_;
  ControllerOptions options_;
  InputDisturbance disturbance_;
  std::optional<FormationController2D> controller_;
  EpochSlots slots_;
};

/// What a 3D agent reports for one tick.
struct AgentTickReport3D {
  std::uint32_t epoch = 0;
  Unicycle3DState state;
  ControlOutput3D control;
};

/// AgentCore for the 3D unicycle (eq. 2.10) and FormationController3D: the same epoch
/// bookkeeping, the slot taken as the vector slot_b in frame B. No input disturbance (the
/// scenario loader refuses one for 3D runs).
class AgentCore3D {
 public:
  AgentCore3D(int id, const Unicycle3DState& initial, const ControllerOptions3D& options);

  int id() const { return id_; }
  const Unicycle3DState& state() const { return state_; }

  /// As AgentCore::OfferSlot; throws std::invalid_argument for a slot_b that is not finite.
  void OfferSlot(const SlotAssignment& assignment);
  bool HasSlotFor(std::uint32_t epoch) const { return slots_.Has(epoch); }
  std::optional<std::uint32_t> current_epoch() const { return slots_.current(); }

  /// One step against the 3D leaders with the slot of `epoch`; requires HasSlotFor(epoch).
  AgentTickReport3D Step(std::uint32_t epoch, const VirtualLeaders3D& leaders, double dt);

  /// No usable leader: the no-leaders fallback of FormationController3D (braking along the
  /// velocity), reported as kNoLeaders.
  AgentTickReport3D Brake(double dt);

 private:
  int id_;
  Unicycle3DState state_;
  ControllerOptions3D options_;
  std::optional<FormationController3D> controller_;
  EpochSlots slots_;
};

}  // namespace swarm

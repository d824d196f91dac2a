#pragma once
// One robot's life, middleware-free: its plant state, its controller, and the slots it
// has been given per formation epoch. The process shell (swarm-agent) feeds it leader
// samples and slots from the wire; the same arithmetic as the in-process Simulation, so
// a lockstep run reproduces swarm-sim to rounding.

#include <cstdint>
#include <map>
#include <optional>
#include <string>

#include "agent/formation_controller.h"
#include "agent/input_disturbance.h"
#include "agent/unicycle.h"
#include "agent/virtual_leaders.h"

namespace swarm {

/// A slot as the coordinator assigns it: which formation epoch it belongs to.
struct SlotAssignment {
  std::uint32_t epoch = 0;
  std::string formation;
  Slot slot;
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
  bool HasSlotFor(std::uint32_t epoch) const;
  /// Epoch the controller currently tracks (nullopt before the first tick).
  std::optional<std::uint32_t> current_epoch() const { return current_epoch_; }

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
  std::optional<std::uint32_t> current_epoch_;
  std::map<std::uint32_t, SlotAssignment> slots_;
};

}  // namespace swarm

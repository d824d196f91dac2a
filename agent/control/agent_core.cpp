#include "agent/control/agent_core.h"

#include <cmath>
#include <new>
#include <stdexcept>
#include <type_traits>
#include <utility>

namespace swarm {
namespace {

// The steps build the law's output in the report in place (a placement new of the returned
// prvalue over the previous output), not copied in once per agent and tick.
static_assert(std::is_trivially_destructible_v<ControlOutput>);
static_assert(std::is_trivially_destructible_v<ControlOutput3D>);

// The horizontal parts of 3D leaders: what a 2D agent tracks (2D runs carry z = 0).
PointKinematics Planar(const PointKinematics3D& k) {
  return {k.p.head<2>(), k.v.head<2>(), k.a.head<2>()};
}
VirtualLeaders Planar(const VirtualLeaders3D& l) { return {Planar(l.vl1), Planar(l.vl2)}; }

// The 2D unicycle with acceleration (eq. 2.5) under FormationController2D.
class Dynamics2D final : public AgentDynamics {
 public:
  Dynamics2D(int id, const UnicycleState& initial, const ControllerOptions& options,
             const InputDisturbance& disturbance, const std::optional<SensorParams>& sensor)
      : id_(id),
        plant_(initial),
        law_(options),
        disturbance_(disturbance),
        disturbed_(!disturbance.Zero()),
        sensor_(sensor) {}

  AgentModel model() const override { return AgentModel::k2D; }

  void CheckSlot(const SlotAssignment& a) const override {
    if (!std::isfinite(a.slot.d) || a.slot.d <= 0.0 || !std::isfinite(a.slot.alpha)) {
      throw std::invalid_argument("AgentCore::OfferSlot: slot must be finite with d > 0");
    }
  }

  void Track(const SlotAssignment& a) override {
    law_state_ = law_state_ ? FormationController2D::Reslot(*law_state_, a.slot)
                            : FormationController2D::Start(a.slot);
  }

  void Step(const StepLeaders& leaders, double t, double dt, AgentTickReport& report) override {
    report.state = plant_;
    new (&report.control) ControlOutput(
        law_.Compute(*law_state_, plant_, leaders.geometry, HoldInterval{t, dt}, &*law_state_));
    // Surveillance runs: VL1 is the target; is it in this UAV's sensor footprint (eq. 4.6)?
    report.detected =
        sensor_ && Detects(plant_.Position(), plant_.theta, leaders.planar.vl1.p, *sensor_);
    plant_ = StepUnicycleRk4(plant_, Executed(report.control.input, t), dt);
  }

  void Brake(double t, double dt, AgentTickReport& report) override {
    ControlOutput control;
    control.mode = ControlMode::kNoLeaders;
    control.input = StoppingInput(plant_, law_.options(), dt);
    // A UAV cannot brake below v_min: the robot's limits bind here too.
    control.saturated = ApplyInputLimits(law_.options().limits, plant_, control.input);
    report.state = plant_;
    report.control = control;
    report.detected = false;
    plant_ = StepUnicycleRk4(plant_, Executed(control.input, t), dt);
  }

 private:
  UnicycleInput Executed(const UnicycleInput& command, double t) const {
    return disturbed_ ? Disturbed(command, DisturbanceAt(disturbance_, id_, t)) : command;
  }

  int id_;
  UnicycleState plant_;
  FormationController2D law_;
  std::optional<ControllerState> law_state_;  // from the first slot on
  InputDisturbance disturbance_;
  bool disturbed_;  // !disturbance_.Zero()
  std::optional<SensorParams> sensor_;
};

// The 3D unicycle (eq. 2.10) under FormationController3D; the plant executes the command
// plus this robot's disturbance [delta_omega, delta_tau, delta_u] at the step's time.
class Dynamics3D final : public AgentDynamics {
 public:
  Dynamics3D(int id, const Unicycle3DState& initial, const ControllerOptions3D& options,
             const InputDisturbance& disturbance)
      : id_(id),
        plant_(initial),
        law_(options),
        disturbance_(disturbance),
        disturbed_(!disturbance.Zero()) {}

  AgentModel model() const override { return AgentModel::k3D; }

  void CheckSlot(const SlotAssignment& a) const override {
    if (!a.slot_b.allFinite()) {
      throw std::invalid_argument("AgentCore::OfferSlot: slot_b must be finite");
    }
  }

  void Track(const SlotAssignment& a) override {
    law_state_ = law_state_ ? FormationController3D::Reslot(*law_state_, a.slot_b)
                            : FormationController3D::Start(a.slot_b);
  }

  void Step(const StepLeaders& leaders, double t, double dt, AgentTickReport& report) override {
    report.state_3d = plant_;
    new (&report.control_3d) ControlOutput3D(
        law_.Compute(*law_state_, plant_, leaders.geometry_3d, HoldInterval{t, dt}, &*law_state_));
    plant_ = StepUnicycle3DRk4(plant_, Executed(report.control_3d.input, t), dt);
  }

  void Brake(double t, double dt, AgentTickReport& report) override {
    // An invalid leader geometry selects the law's no-leaders fallback (braking along the
    // velocity), which does not use the slot: before any slot, a zero one stands in.
    report.state_3d = plant_;
    report.control_3d =
        law_.Compute(law_state_.value_or(ControllerState3D{}), plant_, LeaderGeometry3D{});
    plant_ = StepUnicycle3DRk4(plant_, Executed(report.control_3d.input, t), dt);
  }

 private:
  Unicycle3DInput Executed(const Unicycle3DInput& command, double t) const {
    return disturbed_ ? Disturbed(command, DisturbanceAt3D(disturbance_, id_, t)) : command;
  }

  int id_;
  Unicycle3DState plant_;
  FormationController3D law_;
  std::optional<ControllerState3D> law_state_;  // from the first slot on
  InputDisturbance disturbance_;
  bool disturbed_;  // !disturbance_.Zero()
};

}  // namespace

StepLeaders::StepLeaders(const VirtualLeaders3D& leaders)
    : spatial(leaders), planar(Planar(leaders)), geometry(ComputeLeaderGeometry(planar)) {
  // Frame B only yaws: ComputeLeaderGeometry3D takes phi_v and its derivatives from the
  // horizontal parts of q = r_v2 - r_v1 with the 2D formulas, so they are the planar ones
  // (the same operations on the same numbers; agent_core_test checks it bit for bit).
  geometry_3d.vl1 = spatial.vl1;
  geometry_3d.phi_v = geometry.phi_v;
  geometry_3d.phi_v_dot = geometry.phi_v_dot;
  geometry_3d.phi_v_ddot = geometry.phi_v_ddot;
  geometry_3d.valid = geometry.valid;
}

SlotAssignment AssignSlot(std::uint32_t epoch, const std::string& formation, const Slot& slot) {
  SlotAssignment a;
  a.epoch = epoch;
  a.formation = formation;
  a.slot = slot;
  a.slot_b = SlotVector3D(slot);
  return a;
}

void EpochSlots::Offer(const SlotAssignment& a) {
  if (current_ && a.epoch < *current_) return;
  slots_[a.epoch] = a;
}

EpochSlots::Activation EpochSlots::Switch(std::uint32_t epoch) {
  const auto it = slots_.find(epoch);
  if (it == slots_.end()) throw std::logic_error("EpochSlots::Activate: no slot for the epoch");
  current_ = epoch;
  slots_.erase(slots_.begin(), it);  // older epochs can never be needed again
  return {it->second, true};
}

AgentCore::AgentCore(int id, std::unique_ptr<AgentDynamics> dynamics)
    : id_(id), model_(AgentModel::k2D), dynamics_(std::move(dynamics)) {
  if (!dynamics_) throw std::invalid_argument("AgentCore: no dynamics");
  model_ = dynamics_->model();
}

void AgentCore::OfferSlot(const SlotAssignment& a) {
  dynamics_->CheckSlot(a);
  slots_.Offer(a);
}

AgentTickReport AgentCore::Brake(double t, double dt) {
  AgentTickReport report;
  Label(report, slots_.current().value_or(0));
  dynamics_->Brake(t, dt, report);
  return report;
}

AgentCore MakeAgentCore2D(int id, const UnicycleState& initial, const ControllerOptions& options,
                          const InputDisturbance& disturbance,
                          const std::optional<SensorParams>& sensor) {
  return AgentCore(id, std::make_unique<Dynamics2D>(id, initial, options, disturbance, sensor));
}

AgentCore MakeAgentCore3D(int id, const Unicycle3DState& initial,
                          const ControllerOptions3D& options, const InputDisturbance& disturbance) {
  return AgentCore(id, std::make_unique<Dynamics3D>(id, initial, options, disturbance));
}

}  // namespace swarm

#include "agent/control/agent_core.h"

#include <cmath>
#include <stdexcept>

namespace swarm {

AgentCore::AgentCore(int id, const UnicycleState& initial, const ControllerOptions& options,
                     const InputDisturbance& disturbance)
    : id_(id), state_(initial), options_(options), disturbance_(disturbance) {}

UnicycleInput AgentCore::Executed(const UnicycleInput& command, double t) const {
  return disturbance_.Zero() ? command : Disturbed(command, DisturbanceAt(disturbance_, id_, t));
}

void EpochSlots::Offer(const SlotAssignment& a) {
  if (current_ && a.epoch < *current_) return;
  slots_[a.epoch] = a;
}

EpochSlots::Activation EpochSlots::Activate(std::uint32_t epoch) {
  const auto it = slots_.find(epoch);
  if (it == slots_.end()) throw std::logic_error("EpochSlots::Activate: no slot for the epoch");
  const bool changed = current_ != epoch;
  if (changed) {
    current_ = epoch;
    slots_.erase(slots_.begin(), it);  // older epochs can never be needed again
  }
  return {it->second, changed};
}

void AgentCore::OfferSlot(const SlotAssignment& a) {
  if (!std::isfinite(a.slot.d) || a.slot.d <= 0.0 || !std::isfinite(a.slot.alpha)) {
    throw std::invalid_argument("AgentCore::OfferSlot: slot must be finite with d > 0");
  }
  slots_.Offer(a);
}

AgentTickReport AgentCore::Step(std::uint32_t epoch, const VirtualLeaders& leaders, double t,
                                double dt) {
  const EpochSlots::Activation in_force = slots_.Activate(epoch);
  if (!controller_) {
    controller_.emplace(options_, in_force.assignment.slot);
  } else if (in_force.changed) {
    controller_->SetSlot(in_force.assignment.slot);
  }
  AgentTickReport report;
  report.epoch = epoch;
  report.state = state_;
  report.control = controller_->Compute(state_, ComputeLeaderGeometry(leaders));
  state_ = StepUnicycleRk4(state_, Executed(report.control.input, t), dt);
  return report;
}

AgentTickReport AgentCore::Brake(double t, double dt) {
  AgentTickReport report;
  report.epoch = slots_.current().value_or(0);
  report.state = state_;
  report.control.mode = ControlMode::kNoLeaders;
  report.control.input = BrakingInput(state_, options_);
  // A UAV cannot brake below v_min: the robot's limits bind here too.
  report.control.saturated = ApplyInputLimits(options_.limits, state_, report.control.input);
  state_ = StepUnicycleRk4(state_, Executed(report.control.input, t), dt);
  return report;
}

AgentCore3D::AgentCore3D(int id, const Unicycle3DState& initial, const ControllerOptions3D& options)
    : id_(id), state_(initial), options_(options) {}

void AgentCore3D::OfferSlot(const SlotAssignment& a) {
  if (!a.slot_b.allFinite()) {
    throw std::invalid_argument("AgentCore3D::OfferSlot: slot_b must be finite");
  }
  slots_.Offer(a);
}

AgentTickReport3D AgentCore3D::Step(std::uint32_t epoch, const VirtualLeaders3D& leaders,
                                    double dt) {
  const EpochSlots::Activation in_force = slots_.Activate(epoch);
  if (!controller_) {
    controller_.emplace(options_, in_force.assignment.slot_b);
  } else if (in_force.changed) {
    controller_->SetSlot(in_force.assignment.slot_b);
  }
  AgentTickReport3D report;
  report.epoch = epoch;
  report.state = state_;
  report.control = controller_->Compute(state_, ComputeLeaderGeometry3D(leaders));
  state_ = StepUnicycle3DRk4(state_, report.control.input, dt);
  return report;
}

AgentTickReport3D AgentCore3D::Brake(double dt) {
  // An invalid leader geometry selects the controller's no-leaders fallback; before any
  // slot the controller is built on a zero slot (the fallback does not use it).
  if (!controller_) controller_.emplace(options_, Eigen::Vector3d::Zero());
  AgentTickReport3D report;
  report.epoch = slots_.current().value_or(0);
  report.state = state_;
  report.control = controller_->Compute(state_, LeaderGeometry3D{});
  state_ = StepUnicycle3DRk4(state_, report.control.input, dt);
  return report;
}

}  // namespace swarm

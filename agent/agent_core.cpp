#include "agent/agent_core.h"

#include <cmath>
#include <stdexcept>

namespace swarm {

AgentCore::AgentCore(int id, const UnicycleState& initial, const ControllerOptions& options,
                     const InputDisturbance& disturbance)
    : id_(id), state_(initial), options_(options), disturbance_(disturbance) {}

UnicycleInput AgentCore::Executed(const UnicycleInput& command, double t) const {
  return disturbance_.Zero() ? command : Disturbed(command, DisturbanceAt(disturbance_, id_, t));
}

void AgentCore::OfferSlot(const SlotAssignment& a) {
  if (!std::isfinite(a.slot.d) || a.slot.d <= 0.0 || !std::isfinite(a.slot.alpha)) {
    throw std::invalid_argument("AgentCore::OfferSlot: slot must be finite with d > 0");
  }
  if (current_epoch_ && a.epoch < *current_epoch_) return;
  slots_[a.epoch] = a;
}

bool AgentCore::HasSlotFor(std::uint32_t epoch) const { return slots_.count(epoch) != 0; }

AgentTickReport AgentCore::Step(std::uint32_t epoch, const VirtualLeaders& leaders, double t,
                                double dt) {
  const auto it = slots_.find(epoch);
  if (it == slots_.end()) throw std::logic_error("AgentCore::Step: no slot for the epoch");
  if (!controller_) {
    controller_.emplace(options_, it->second.slot);
  } else if (current_epoch_ != epoch) {
    controller_->SetSlot(it->second.slot);
  }
  if (current_epoch_ != epoch) {
    current_epoch_ = epoch;
    slots_.erase(slots_.begin(), it);  // older epochs can never be needed again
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
  report.epoch = current_epoch_.value_or(0);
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
  if (current_epoch_ && a.epoch < *current_epoch_) return;
  slots_[a.epoch] = a;
}

bool AgentCore3D::HasSlotFor(std::uint32_t epoch) const { return slots_.count(epoch) != 0; }

AgentTickReport3D AgentCore3D::Step(std::uint32_t epoch, const VirtualLeaders3D& leaders,
                                    double dt) {
  const auto it = slots_.find(epoch);
  if (it == slots_.end()) throw std::logic_error("AgentCore3D::Step: no slot for the epoch");
  if (!controller_) {
    controller_.emplace(options_, it->second.slot_b);
  } else if (current_epoch_ != epoch) {
    controller_->SetSlot(it->second.slot_b);
  }
  if (current_epoch_ != epoch) {
    current_epoch_ = epoch;
    slots_.erase(slots_.begin(), it);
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
  report.epoch = current_epoch_.value_or(0);
  report.state = state_;
  report.control = controller_->Compute(state_, LeaderGeometry3D{});
  state_ = StepUnicycle3DRk4(state_, report.control.input, dt);
  return report;
}

}  // namespace swarm

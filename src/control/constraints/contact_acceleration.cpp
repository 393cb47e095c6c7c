#include "control/constraints/contact_acceleration.hpp"

#include <limits>
#include <stdexcept>

namespace frugal::control {

void check(const ContactAccelerationConfig& c, ConfigChecker checker) { checker.in_range("gain", c.gain, 0, kMaxGain, "1/s^2"); }

ContactAcceleration::ContactAcceleration(const ContactAccelerationConfig& config)
    : config_(config), gains_(critically_damped(config.gain)) {}

void ContactAcceleration::set_target(const FrameReference& target) {
  if (!target.pose.R.allFinite() || !target.pose.p.allFinite() || !target.velocity.allFinite() ||
      !target.acceleration.allFinite())
    throw std::invalid_argument("frugal::control: a contact target contains NaN or Inf");
  target_ = target;
}

void ContactAcceleration::hold(const model::Model& model, const model::Data& data, const Contact& contact) {
  target_ = FrameReference{};
  target_.pose = model::frame_pose(model, data, contact.frame());
}

void ContactAcceleration::update_rows(const Contact& contact, Eigen::Ref<model::Matrix6X> rows) const {
  rows.leftCols(contact.frame_jacobian().cols()) = contact.frame_jacobian();
}

void ContactAcceleration::update_bounds(const model::Model& model, model::Data& data, const Contact& contact,
                                        Eigen::Ref<Eigen::VectorXd> lower, Eigen::Ref<Eigen::VectorXd> upper) const {
  if (!contact.active()) {
    lower.setConstant(-std::numeric_limits<double>::infinity());
    upper.setConstant(std::numeric_limits<double>::infinity());
    return;
  }
  const model::FrameId frame = contact.frame();
  const PoseError err =
      pose_error(model::frame_pose(model, data, frame), model::frame_velocity(model, data, frame), target_.pose, target_.velocity);
  const model::Vector6 s = pose_row_target(err, target_.acceleration, model::frame_drift(model, data, frame), gains_, gains_);
  lower = s;
  upper = s;
}

}  // namespace frugal::control

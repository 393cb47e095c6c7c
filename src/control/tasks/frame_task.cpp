#include "control/tasks/frame_task.hpp"

#include <stdexcept>

namespace frugal::control {

model::FrameId resolve_frame(const model::Model& model, const std::string& name) {
  // The description's named frames first (the scenario speaks of hands and feet), then MJCF sites.
  const std::pair<const char*, model::FrameId> named[] = {{"left_hand", model.left_hand()},
                                                          {"right_hand", model.right_hand()},
                                                          {"left_foot", model.left_foot()},
                                                          {"right_foot", model.right_foot()},
                                                          {"torso", model.torso()}};
  for (const auto& [key, id] : named) {
    if (name != key) continue;
    if (id < 0) throw std::invalid_argument("the robot description " + model.description().path + " gives no frame '" + name + "'");
    return id;
  }
  try {
    return model.frame(name);
  } catch (const std::invalid_argument&) {
    throw std::invalid_argument("no frame '" + name +
                                "' (neither a frame of the robot description: left_hand, right_hand, left_foot, "
                                "right_foot, torso, nor a site of " + model.description().model_path + ")");
  }
}

void check(const FrameTaskConfig& c, ConfigChecker checker) {
  if (c.frame.empty()) checker.fail("frame", "must name a frame (e.g. \"left_hand\" or an MJCF site)");
  checker.in_range("gain", c.gain, 0, kMaxGain, "1/s^2");
  checker.in_range("position_weight", c.position_weight, 0, kMaxWeight, "");
  checker.in_range("orientation_weight", c.orientation_weight, 0, kMaxWeight, "");
}

void check(const FrameTaskConfig& c, const model::Model& model, ConfigChecker checker) {
  if (c.frame.empty()) return;  // reported by the range check
  try {
    resolve_frame(model, c.frame);
  } catch (const std::invalid_argument& e) {
    checker.fail("frame", e.what());
  }
}

FrameTask::FrameTask(const model::Model& model, const FrameTaskConfig& config)
    : config_(config), frame_(resolve_frame(model, config.frame)), gains_(critically_damped(config.gain)) {}

void FrameTask::set_target(const FrameReference& target) {
  if (!target.pose.R.allFinite() || !target.pose.p.allFinite() || !target.velocity.allFinite() ||
      !target.acceleration.allFinite())
    throw std::invalid_argument("frugal::control: the target of the frame task on '" + config_.frame +
                                "' contains NaN or Inf");
  target_ = target;
}

void FrameTask::hold(const model::Model& model, const model::Data& data) {
  target_ = FrameReference{};
  target_.pose = model::frame_pose(model, data, frame_);
}

void FrameTask::update_rows(const model::Model& model, model::Data& data, Eigen::Ref<model::Matrix6X> rows,
                            Eigen::Ref<Eigen::VectorXd> weights) const {
  model::frame_jacobian(model, data, frame_, rows);
  weights.head<3>().setConstant(config_.position_weight);
  weights.tail<3>().setConstant(config_.orientation_weight);
}

void FrameTask::update_targets(const model::Model& model, model::Data& data, Eigen::Ref<Eigen::VectorXd> s) const {
  const PoseError err = pose_error(model::frame_pose(model, data, frame_), model::frame_velocity(model, data, frame_),
                                   target_.pose, target_.velocity);
  s = pose_row_target(err, target_.acceleration, model::frame_drift(model, data, frame_), gains_, gains_);
}

}  // namespace frugal::control

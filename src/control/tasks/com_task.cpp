#include "control/tasks/com_task.hpp"

#include <stdexcept>

namespace frugal::control {

void check(const ComTaskConfig& c, ConfigChecker checker) {
  checker.in_range("gain", c.gain, 0, kMaxGain, "1/s^2");
  checker.in_range("weight_xy", c.weight_xy, 0, kMaxWeight, "");
  checker.in_range("weight_z", c.weight_z, 0, kMaxWeight, "");
}

ComTask::ComTask(const ComTaskConfig& config) : config_(config), gains_(critically_damped(config.gain)) {}

void ComTask::set_target(const PointReference& target) {
  if (!target.position.allFinite() || !target.velocity.allFinite() || !target.acceleration.allFinite())
    throw std::invalid_argument("frugal::control: the CoM target contains NaN or Inf");
  target_ = target;
}

void ComTask::hold(const model::Data& data) {
  target_ = PointReference{};
  target_.position = data.com;
}

void ComTask::update_rows(const model::Data& data, Eigen::Ref<model::Matrix3X> rows, Eigen::Ref<Eigen::VectorXd> weights) const {
  rows = data.J_com;
  weights << config_.weight_xy, config_.weight_xy, config_.weight_z;
}

void ComTask::update_targets(const model::Data& data, const Eigen::Ref<const Eigen::VectorXd>& v,
                             Eigen::Ref<Eigen::VectorXd> s) const {
  Eigen::Vector3d velocity;
  velocity.noalias() = data.J_com * v;
  s = target_.acceleration - gains_.k * (data.com - target_.position) - gains_.d * (velocity - target_.velocity) -
      data.com_drift;
}

}  // namespace frugal::control

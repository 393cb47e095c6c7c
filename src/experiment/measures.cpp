#include "experiment/measures.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace frugal::experiment {

Measures::Measures(const model::Model& model, const Eigen::Ref<const Eigen::VectorXd>& q_desired)
    : model_(&model), data_(model), desired_joints_(3, model.nj()), joints_(3, model.nj()) {
  if (q_desired.size() != model.nq())
    throw std::invalid_argument("Measures: desired configuration has size " + std::to_string(q_desired.size()) +
                                ", expected nq = " + std::to_string(model.nq()));
  if (!q_desired.allFinite()) throw std::invalid_argument("Measures: desired configuration is not finite");
  // The left arm: its group, and the mimic followers of its joints (a gripper's coupled fingers move
  // with the hand whether or not the group lists them).
  const std::vector<int> left_arm = model.group("left_arm");
  const auto in_arm = [&](int j) { return std::find(left_arm.begin(), left_arm.end(), j) != left_arm.end(); };
  for (int j = 0; j < model.nj(); ++j) {
    const model::Joint& joint = model.joints()[j];
    if (!in_arm(j) && !(joint.kind == model::JointKind::mimic && in_arm(joint.driver))) posture_joints_.push_back(j);
  }
  if (posture_joints_.empty()) throw std::invalid_argument("Measures: every joint is in the left arm");
  const Eigen::VectorXd v0 = Eigen::VectorXd::Zero(model.nv());
  model::compute_terms(model, data_, q_desired, v0);
  model::joint_positions(model, data_, desired_joints_);
}

const Errors& Measures::evaluate(const Eigen::Ref<const Eigen::VectorXd>& q, const Eigen::Ref<const Eigen::VectorXd>& v,
                                 const model::Pose& hand_reference, const Eigen::Vector3d& com_target_m) {
  const model::Model& m = *model_;
  model::compute_terms(m, data_, q, v);
  hand_ = model::frame_pose(m, data_, m.left_hand());
  errors_.hand_position_m = (hand_.p - hand_reference.p).norm();
  errors_.hand_orientation_rad = model::log3(hand_.R.transpose() * hand_reference.R).norm();
  errors_.com_m = (data_.com - com_target_m).norm();
  com_velocity_.noalias() = data_.J_com * v;
  model::joint_positions(m, data_, joints_);
  double sum = 0;
  for (int j : posture_joints_) sum += (joints_.col(j) - desired_joints_.col(j)).norm();
  errors_.posture_m = sum / static_cast<double>(posture_joints_.size());
  return errors_;
}

}  // namespace frugal::experiment

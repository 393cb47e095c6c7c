#include "control/tasks.hpp"

namespace frugal::control {

PoseError pose_error(const model::Pose& pose, const model::Vector6& velocity, const model::Pose& target,
                     const model::Vector6& target_velocity) {
  PoseError err;
  err.e.head<3>() = pose.p - target.p;
  err.e.tail<3>() = model::log3(pose.R * target.R.transpose());
  err.e_dot = velocity - target_velocity;
  return err;
}

void posture_row_targets(const model::Model& model, const Eigen::Ref<const Eigen::VectorXd>& q,
                         const Eigen::Ref<const Eigen::VectorXd>& v,
                         const Eigen::Ref<const Eigen::VectorXd>& q_target, const PdGains& gains,
                         Eigen::Ref<Eigen::VectorXd> s_joint) {
  const auto& joints = model.joints();
  for (int j = 0; j < static_cast<int>(joints.size()); ++j) {
    const int iq = joints[j].q_index, iv = joints[j].v_index;
    s_joint[j] = -gains.k * (q[iq] - q_target[iq]) - gains.d * v[iv];
  }
}

}  // namespace frugal::control

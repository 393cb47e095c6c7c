#include "control/pd.hpp"

namespace frugal::control {

PoseError pose_error(const model::Pose& pose, const model::Vector6& velocity, const model::Pose& target,
                     const model::Vector6& target_velocity) {
  PoseError err;
  err.e.head<3>() = pose.p - target.p;
  err.e.tail<3>() = model::log3(pose.R * target.R.transpose());
  err.e_dot = velocity - target_velocity;
  return err;
}

}  // namespace frugal::control

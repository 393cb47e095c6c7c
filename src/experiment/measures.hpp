#pragma once
// The accuracy measures of the paper's Table I, evaluated on a state of the SIMULATED robot with
// the experiment's own model::Data (never the controller's):
//   e_x    = ‖x_lh − x_lh*‖                      hand position [m]
//   e_r    = ‖log(R_lhᵀ R_lh*)‖                   hand orientation [rad]
//   e_CoM  = ‖x_CoM − x_CoM*‖                    centre of mass [m]
//   e_post = (1/h) Σ_{j∉left arm} ‖x_j − x_j*‖   joint centres versus the desired configuration [m]
#include <Eigen/Core>
#include <cmath>
#include <limits>
#include <vector>

#include "experiment/run.hpp"
#include "model/model.hpp"

namespace frugal::experiment {

struct Errors {
  double hand_position_m = 0, hand_orientation_rad = 0, com_m = 0, posture_m = 0;
};

class Measures {
 public:
  // q_desired (nq): the desired configuration q̂* whose joint centres x_j* the posture measure uses.
  // The joints of the description's "left_arm" group and the mimic followers of its joints are
  // excluded. Throws std::invalid_argument on a wrong size or when no joint remains.
  Measures(const model::Model& model, const Eigen::Ref<const Eigen::VectorXd>& q_desired);

  // All four errors at the measured state (q, v) against the hand reference pose and CoM target.
  // No heap allocation.
  const Errors& evaluate(const Eigen::Ref<const Eigen::VectorXd>& q, const Eigen::Ref<const Eigen::VectorXd>& v,
                         const model::Pose& hand_reference, const Eigen::Vector3d& com_target_m);

  // Of the last evaluate():
  const Errors& errors() const { return errors_; }
  const model::Pose& hand_pose() const { return hand_; }
  const Eigen::Vector3d& com() const { return data_.com; }
  const Eigen::Vector3d& com_velocity() const { return com_velocity_; }   // J_com v [m/s], world
  const std::vector<int>& posture_joints() const { return posture_joints_; }
  const model::Matrix3X& desired_joint_positions() const { return desired_joints_; }

 private:
  const model::Model* model_;
  model::Data data_;
  std::vector<int> posture_joints_;   // the set H: joints outside the left arm
  model::Matrix3X desired_joints_;    // x_j* for all nj joints (3×nj)
  model::Matrix3X joints_;            // x_j at the measured state
  model::Pose hand_;
  Eigen::Vector3d com_velocity_ = Eigen::Vector3d::Zero();
  Errors errors_;
};

// Mean and maximum of a series, accumulated one value at a time (a NaN makes both NaN).
class RunningStat {
 public:
  void add(double x) {
    if (std::isnan(x)) nan_ = true;
    sum_ += x;
    if (n_ == 0 || x > max_) max_ = x;
    ++n_;
  }
  Stat stat() const {
    if (n_ == 0) return {};
    if (nan_) return {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN()};
    return {sum_ / n_, max_};
  }
  long count() const { return n_; }

 private:
  double sum_ = 0, max_ = 0;
  long n_ = 0;
  bool nan_ = false;
};

}  // namespace frugal::experiment

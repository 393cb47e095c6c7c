#pragma once
// Mimic couplings as equality rows (ControllerConfig::mimic_joints = constrain; joint_coordinates.hpp):
// per follower f of driver d with multiplier m (q_f = o + m q_d), one row of C,
//     v̇_f − m v̇_d = 0
// (the coupling is linear, so its acceleration has no drift term). The couplings' constraint forces
// J_eqᵀλ are eliminated from the equations of motion by Tᵀ (floating_base_dynamics, torque_limits),
// so no multiplier is a variable.
//   matrix part: constant (+1, −m);  vector part: l = u = 0.
#include "control/joint_coordinates.hpp"
#include "control/layout.hpp"

namespace frugal::control {

class MimicCoupling {
 public:
  explicit MimicCoupling(const JointCoordinates& coordinates);

  // One row per follower when the followers are variables of the QP, none when they are eliminated.
  int row_count() const { return static_cast<int>(rows_of_.size()); }
  Slot rows() const { return rows_; }
  void place(Slot rows) { rows_ = rows; }

  // Matrix part: its rows of C (followers × n).
  void update_rows(Eigen::Ref<Eigen::MatrixXd> rows) const;
  // Vector part: its bounds (0).
  void update_bounds(Eigen::Ref<Eigen::VectorXd> lower, Eigen::Ref<Eigen::VectorXd> upper) const;

 private:
  std::vector<JointCoordinates::Follower> rows_of_;
  Slot rows_;
};

}  // namespace frugal::control

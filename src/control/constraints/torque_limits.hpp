#pragma once
// Torque limits: the joint rows of the equations of motion give the torques the solution implies
// (paper eq. (12), torques eliminated from x),
//     τ = M_l v̇ + h_l − J_c,lᵀ f_c ,
// and one row of C per joint with a torque bounds them:  −τ_max − h_l ≤ M_l v̇ − J_c,lᵀ f_c ≤ τ_max − h_l.
// The joints with a torque are the servoed and the passive ones (JointCoordinates::torque_joints());
// with mimic joints the rows are those of Tᵀ(M v̇ + h − J_cᵀ f), so a driver's row carries its
// followers' load and followers have none. A passive joint has τ = 0: its row is an equality,
// except while it rests on a position limit (within joint_limits.damper_security_rad of it), where
// the limit pushes it back with a torque of one sign (τ ≤ 0 at its upper limit, ≥ 0 at its lower)
// and JointAccelerationLimits keeps it from moving further into the limit.
// The same rows give the feed-forward torque sent to the servos (joint_torques), so that it is
// the torque of the (possibly frozen) rows the QP bounded.
//   matrix part: M_l (rows × nv) and −J_c,lᵀ on every contact's force columns;  vector part: the bounds.
#include <vector>

#include "control/config_problem.hpp"
#include "control/contact.hpp"
#include "control/joint_coordinates.hpp"
#include "control/layout.hpp"
#include "model/model.hpp"

namespace frugal::control {

struct TorqueLimitsConfig {
  // The rows use scale × the robot's torque limits (< 1 keeps a margin below the servos' clamp).
  double scale = 1.0;
};

// Ranges: scale finite and > 0.
void check(const TorqueLimitsConfig& config, ConfigChecker checker);

class TorqueLimits {
 public:
  // limit_rest_rad: how close to a position limit a passive joint rests on it (damper_security_rad).
  TorqueLimits(const model::Model& model, const JointCoordinates& coordinates, const TorqueLimitsConfig& config,
               double limit_rest_rad);

  const TorqueLimitsConfig& config() const { return config_; }
  const Eigen::VectorXd& limits() const { return limit_; }  // τ_max per row [N·m] (0: passive)
  const std::vector<int>& joints() const { return joints_; }  // model.joints() index of each row
  Slot rows() const { return rows_; }
  void place(Slot rows) { rows_ = rows; }

  // Matrix part: its rows of C (rows × n), from the joint rows of M (the QP's coordinates).
  void update_rows(const Eigen::Ref<const Eigen::MatrixXd>& M, const std::vector<Contact>& contacts,
                   Eigen::Ref<Eigen::MatrixXd> rows) const;
  // Vector part: its bounds, from the joint rows of h and the measured configuration q (nq).
  void update_bounds(const Eigen::Ref<const Eigen::VectorXd>& h, const Eigen::Ref<const Eigen::VectorXd>& q,
                     Eigen::Ref<Eigen::VectorXd> lower, Eigen::Ref<Eigen::VectorXd> upper) const;
  // τ (one per row) of a solution x with its rows of C (as the QP saw them) and the current h.
  void joint_torques(const Eigen::Ref<const Eigen::MatrixXd>& rows, const Eigen::VectorXd& x,
                     const Eigen::Ref<const Eigen::VectorXd>& h, Eigen::Ref<Eigen::VectorXd> tau) const;

 private:
  const model::Model* model_;
  TorqueLimitsConfig config_;
  double limit_rest_rad_;
  std::vector<int> joints_;
  std::vector<char> passive_;
  Eigen::VectorXd limit_;
  Slot rows_;
};

}  // namespace frugal::control

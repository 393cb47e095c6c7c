#pragma once
// Torque limits: the joint rows of the equations of motion give the torques the solution implies
// (paper eq. (12), torques eliminated from x),
//     τ = M_l v̇ + h_l − J_c,lᵀ f_c ,
// and nj rows of C bound them:  −τ_max − h_l ≤ M_l v̇ − J_c,lᵀ f_c ≤ τ_max − h_l.
// The same rows give the feed-forward torque sent to the servos (joint_torques), so that it is
// the torque of the (possibly frozen) rows the QP bounded.
//   matrix part: M_l (nj×nv) and −J_c,lᵀ on every contact's force columns;  vector part: the bounds.
#include <vector>

#include "control/config_problem.hpp"
#include "control/contact.hpp"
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
  TorqueLimits(const model::Model& model, const TorqueLimitsConfig& config);

  const TorqueLimitsConfig& config() const { return config_; }
  const Eigen::VectorXd& limits() const { return limit_; }  // τ_max per joint [N·m]
  Slot rows() const { return rows_; }
  void place(Slot rows) { rows_ = rows; }

  // Matrix part: its rows of C (nj×n).
  void update_rows(const model::Data& data, const std::vector<Contact>& contacts, Eigen::Ref<Eigen::MatrixXd> rows) const;
  // Vector part: its bounds (nj each).
  void update_bounds(const model::Data& data, Eigen::Ref<Eigen::VectorXd> lower, Eigen::Ref<Eigen::VectorXd> upper) const;
  // τ (nj) of a solution x with its rows of C (as the QP saw them) and the current h.
  void joint_torques(const Eigen::Ref<const Eigen::MatrixXd>& rows, const Eigen::VectorXd& x, const model::Data& data,
                     Eigen::Ref<Eigen::VectorXd> tau) const;

 private:
  TorqueLimitsConfig config_;
  Eigen::VectorXd limit_;
  Slot rows_;
};

}  // namespace frugal::control

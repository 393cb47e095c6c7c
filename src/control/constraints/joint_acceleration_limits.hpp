#pragma once
// Joint acceleration limits: bounds on each joint's v̇ that keep its velocity within its limits
// over one control period and slow it down near a position limit (velocity damper, Vaillant et
// al. 2016):
//   velocity bounds: −v_max ≤ q̇ ≤ v_max, and when the distance d to a position limit is below the
//   influence distance d_i, the velocity toward that limit is bounded by ξ (d − d_s)/(d_i − d_s)
//   (negative inside the security distance d_s: the joint is pushed back out);
//   acceleration bounds: (q̇_lo − q̇)/dt ≤ v̇ ≤ (q̇_hi − q̇)/dt.
// Variable bounds only (no rows of C), all vector part: they follow the measured state every period.
#include "control/config_problem.hpp"
#include "control/layout.hpp"
#include "model/model.hpp"

namespace frugal::control {

struct JointLimitsConfig {
  double damper_influence_rad = 0.1;   // d_i [rad]
  double damper_security_rad = 0.01;   // d_s [rad], 0 ≤ d_s < d_i
  double damper_xi = 1.0;              // ξ [rad/s]
};

// Ranges: 0 <= security < influence, both finite; xi finite and > 0.
void check(const JointLimitsConfig& config, ConfigChecker checker);

struct AccelerationBounds {
  double lower = 0, upper = 0;  // rad/s²
};
// One joint's bounds at (q, q̇) for a period dt [s]. An unlimited joint has position limits ±∞
// (model::Joint): its distances to them are infinite, so the damper never engages on it.
AccelerationBounds joint_acceleration_bounds(const model::Joint& joint, double q, double q_dot, double dt,
                                             const JointLimitsConfig& damper);

class JointAccelerationLimits {
 public:
  JointAccelerationLimits(const JointLimitsConfig& config, double dt) : config_(config), dt_(dt) {}

  const JointLimitsConfig& config() const { return config_; }
  // Its variables: the joint accelerations (assigned by the controller).
  Slot variables() const { return variables_; }
  void place(Slot variables) { variables_ = variables; }

  // Vector part: the bounds of the joint accelerations (nj each) at the measured state (q: nq, v: nv).
  void update_bounds(const model::Model& model, const Eigen::Ref<const Eigen::VectorXd>& q,
                     const Eigen::Ref<const Eigen::VectorXd>& v, Eigen::Ref<Eigen::VectorXd> lower,
                     Eigen::Ref<Eigen::VectorXd> upper) const;

 private:
  JointLimitsConfig config_;
  double dt_;
  Slot variables_;
};

}  // namespace frugal::control

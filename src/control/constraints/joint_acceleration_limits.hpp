#pragma once
// Joint acceleration limits: bounds on each joint's v̇ that keep its velocity within its limits
// over one control period and slow it down near a position limit (velocity damper, Vaillant et
// al. 2016):
//   velocity bounds: −v_max ≤ q̇ ≤ v_max, and when the distance d to a position limit is below the
//   influence distance d_i, the velocity toward that limit is bounded by ξ (d − d_s)/(d_i − d_s)
//   (negative inside the security distance d_s: the joint is pushed back out);
//   acceleration bounds: (q̇_lo − q̇)/dt ≤ v̇ ≤ (q̇_hi − q̇)/dt.
// The joints are the QP's joint variables (JointCoordinates::variable_joints()). With mimic joints
// eliminated, each follower's own bounds (from its own limits and measured state) bound its driver
// through v̇_f = m v̇_d: the same feasible set as with the followers kept as variables. A passive
// joint cannot be steered: no damper, no velocity bound, except while it rests on a position limit
// (within d_s of it), where it may not move further into the limit over the period (the limit's
// reaction is in TorqueLimits).
// Variable bounds only (no rows of C), all vector part: they follow the measured state every period.
#include <vector>

#include "control/config_problem.hpp"
#include "control/joint_coordinates.hpp"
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

// Whether a joint at q rests on its lower or upper position limit (within rest_rad of it).
struct LimitRest {
  bool lower = false, upper = false;
};
LimitRest limit_rest(const model::Joint& joint, double q, double rest_rad);

// A passive joint's bounds: free, except that it does not move further into a limit it rests on.
AccelerationBounds passive_joint_bounds(const model::Joint& joint, double q, double q_dot, double dt, double rest_rad);

class JointAccelerationLimits {
 public:
  JointAccelerationLimits(const model::Model& model, const JointCoordinates& coordinates, const JointLimitsConfig& config,
                          double dt);

  const JointLimitsConfig& config() const { return config_; }
  // Its variables: the joint accelerations (assigned by the controller).
  Slot variables() const { return variables_; }
  void place(Slot variables) { variables_ = variables; }
  const std::vector<int>& joints() const { return joints_; }  // model.joints() index of each variable

  // Vector part: the bounds of the joint accelerations (one per variable) at the measured state (q: nq, v: nv).
  void update_bounds(const Eigen::Ref<const Eigen::VectorXd>& q, const Eigen::Ref<const Eigen::VectorXd>& v,
                     Eigen::Ref<Eigen::VectorXd> lower, Eigen::Ref<Eigen::VectorXd> upper) const;

 private:
  AccelerationBounds bounds(const model::Joint& joint, const Eigen::Ref<const Eigen::VectorXd>& q,
                            const Eigen::Ref<const Eigen::VectorXd>& v) const;

  const model::Model* model_;
  JointLimitsConfig config_;
  double dt_;
  Slot variables_;
  std::vector<int> joints_;
  struct Follower {
    int joint, variable;  // the follower, its driver's joint variable
    double multiplier;
  };
  std::vector<Follower> followers_;  // eliminated followers only
};

}  // namespace frugal::control

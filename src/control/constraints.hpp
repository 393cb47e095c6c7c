#pragma once
// Constraint primitives of the controller (paper section II-C). Free functions writing into
// preallocated blocks; the row/column placement comes from layout.hpp.
#include <Eigen/Core>

#include "model/model.hpp"

namespace frugal::control {

using Matrix6x12 = Eigen::Matrix<double, 6, 12>;

// The 4 corner forces of one foot (world, N, ground on robot) as the wrench they exert at the
// foot frame origin p_foot: [Σ f_i; Σ (p_i − p_foot) × f_i] = A f_foot. Because a corner is rigidly
// attached to the foot, its point Jacobian is J_lin − [r_i]× J_ang, hence J_cᵀ f = J_footᵀ A f:
// the force columns of the dynamics and torque rows are −J_footᵀ A without any corner Jacobian.
Matrix6x12 contact_wrench_map(const Eigen::Vector3d& foot_position, const Eigen::Vector3d* corner_positions);

// Friction pyramid of one contact with a world-vertical normal (flat floor): 4 rows of C over its
// force (f_x, f_y, f_z), each one-sided:
//   f_x − μ f_z ≤ 0,  f_x + μ f_z ≥ 0,  f_y − μ f_z ≤ 0,  f_y + μ f_z ≥ 0;   f_z ≥ 0 is a variable bound.
// Writes the 4×3 coefficients and their bounds.
void friction_pyramid_rows(double mu, Eigen::Ref<Eigen::Matrix<double, 4, 3>> rows, Eigen::Ref<Eigen::Vector4d> lower,
                           Eigen::Ref<Eigen::Vector4d> upper);

// Velocity damper (Vaillant et al. 2016) plus velocity limits turned into bounds on the joint
// acceleration over one control period dt:
//   velocity bounds: −v_max ≤ q̇ ≤ v_max, and when the distance d to a position limit is below the
//   influence distance d_i, the velocity toward that limit is bounded by ξ (d − d_s)/(d_i − d_s)
//   (negative inside the security distance d_s: the joint is pushed back out);
//   acceleration bounds: (q̇_lo − q̇)/dt ≤ v̇ ≤ (q̇_hi − q̇)/dt.
struct DamperSettings {
  double influence = 0.1;   // d_i [rad]
  double security = 0.01;   // d_s [rad]
  double xi = 1.0;          // ξ [rad/s]
};
struct AccelerationBounds {
  double lower = 0, upper = 0;  // rad/s²
};
AccelerationBounds joint_acceleration_bounds(const model::Joint& joint, double q, double q_dot, double dt,
                                             const DamperSettings& damper);

}  // namespace frugal::control

#pragma once
// The task-space PD law every task and the contact rows share (paper section II-B/II-D): a task
// asks its acceleration ë = J v̇ + J̇v to equal the critically damped target
//     ë* = g̈* − k e − 2√k ė      (the paper's eq. (4) omits the signs)
// so that its rows read
//     J v̇ = g̈* − k e − 2√k ė − J̇v   =: s.
// Plain value types and free functions; no allocation, no virtual dispatch.
#include <cmath>

#include "model/model.hpp"

namespace frugal::control {

struct PdGains {
  double k = 0;  // stiffness [1/s²]
  double d = 0;  // damping [1/s], 2√k for critical damping
};
inline PdGains critically_damped(double k) { return {k, 2.0 * std::sqrt(k)}; }

// Error of a frame pose with respect to a target, both world-aligned:
//   e = [p − p*; log(R R*ᵀ)]  (log(R R*ᵀ) = R* log(R*ᵀR): the rotation vector of R*ᵀR mapped to world,
//                             the same axes as the angular rows of a frugal Jacobian)
//   ė = [ṗ − ṗ*; ω − ω*]     (first-order: the Jacobian of log is ≈ I at small errors)
struct PoseError {
  model::Vector6 e = model::Vector6::Zero();
  model::Vector6 e_dot = model::Vector6::Zero();
};
PoseError pose_error(const model::Pose& pose, const model::Vector6& velocity, const model::Pose& target,
                     const model::Vector6& target_velocity);

// s of a 6-D pose row block: g̈* − k e − 2√k ė − J̇v (world, [p̈; ω̇]).
inline model::Vector6 pose_row_target(const PoseError& err, const model::Vector6& target_acceleration,
                                      const model::Vector6& drift, const PdGains& position,
                                      const PdGains& orientation) {
  model::Vector6 s;
  s.head<3>() = target_acceleration.head<3>() - position.k * err.e.head<3>() -
                position.d * err.e_dot.head<3>() - drift.head<3>();
  s.tail<3>() = target_acceleration.tail<3>() - orientation.k * err.e.tail<3>() -
                orientation.d * err.e_dot.tail<3>() - drift.tail<3>();
  return s;
}

}  // namespace frugal::control

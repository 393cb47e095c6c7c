#include "control/constraints.hpp"

#include <algorithm>
#include <limits>

namespace frugal::control {

Matrix6x12 contact_wrench_map(const Eigen::Vector3d& foot_position, const Eigen::Vector3d* corner_positions) {
  Matrix6x12 A;
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector3d r = corner_positions[i] - foot_position;
    A.block<3, 3>(0, 3 * i).setIdentity();
    // [r]×: the moment of f about the foot origin.
    A.block<3, 3>(3, 3 * i) << 0, -r.z(), r.y(), r.z(), 0, -r.x(), -r.y(), r.x(), 0;
  }
  return A;
}

void friction_pyramid_rows(double mu, Eigen::Ref<Eigen::Matrix<double, 4, 3>> rows, Eigen::Ref<Eigen::Vector4d> lower,
                           Eigen::Ref<Eigen::Vector4d> upper) {
  constexpr double inf = std::numeric_limits<double>::infinity();
  rows << 1, 0, -mu,  //
      1, 0, mu,       //
      0, 1, -mu,      //
      0, 1, mu;
  lower << -inf, 0, -inf, 0;
  upper << 0, inf, 0, inf;
}

AccelerationBounds joint_acceleration_bounds(const model::Joint& joint, double q, double q_dot, double dt,
                                             const DamperSettings& damper) {
  double v_lo = -joint.velocity_limit, v_hi = joint.velocity_limit;
  const double span = damper.influence - damper.security;
  const bool limited = joint.upper > joint.lower;  // an MJCF joint without range has lower == upper == 0
  if (limited) {
    const double d_lo = q - joint.lower, d_hi = joint.upper - q;
    if (d_lo < damper.influence) v_lo = std::max(v_lo, -damper.xi * (d_lo - damper.security) / span);
    if (d_hi < damper.influence) v_hi = std::min(v_hi, damper.xi * (d_hi - damper.security) / span);
    // Both dampers active and contradicting (range narrower than the margins): stay still in between.
    if (v_lo > v_hi) v_lo = v_hi = 0.5 * (v_lo + v_hi);
  }
  return {(v_lo - q_dot) / dt, (v_hi - q_dot) / dt};
}

}  // namespace frugal::control

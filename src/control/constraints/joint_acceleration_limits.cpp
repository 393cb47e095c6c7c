#include "control/constraints/joint_acceleration_limits.hpp"

#include <algorithm>
#include <cmath>

namespace frugal::control {

void check(const JointLimitsConfig& c, ConfigChecker checker) {
  checker.non_negative("damper_security_rad", c.damper_security_rad, "rad");
  if (!(std::isfinite(c.damper_influence_rad) && c.damper_influence_rad > c.damper_security_rad))
    checker.fail("damper_influence_rad", "must be finite and > damper_security_rad (" + format_number(c.damper_security_rad) +
                                             " rad), got " + format_number(c.damper_influence_rad));
  checker.positive("damper_xi", c.damper_xi, "rad/s");
}

AccelerationBounds joint_acceleration_bounds(const model::Joint& joint, double q, double q_dot, double dt,
                                             const JointLimitsConfig& damper) {
  double v_lo = -joint.velocity_limit, v_hi = joint.velocity_limit;
  const double span = damper.damper_influence_rad - damper.damper_security_rad;
  const double d_lo = q - joint.lower, d_hi = joint.upper - q;
  if (d_lo < damper.damper_influence_rad) v_lo = std::max(v_lo, -damper.damper_xi * (d_lo - damper.damper_security_rad) / span);
  if (d_hi < damper.damper_influence_rad) v_hi = std::min(v_hi, damper.damper_xi * (d_hi - damper.damper_security_rad) / span);
  // Both dampers active and contradicting (range narrower than the margins): stay still in between.
  if (v_lo > v_hi) v_lo = v_hi = 0.5 * (v_lo + v_hi);
  return {(v_lo - q_dot) / dt, (v_hi - q_dot) / dt};
}

void JointAccelerationLimits::update_bounds(const model::Model& model, const Eigen::Ref<const Eigen::VectorXd>& q,
                                            const Eigen::Ref<const Eigen::VectorXd>& v, Eigen::Ref<Eigen::VectorXd> lower,
                                            Eigen::Ref<Eigen::VectorXd> upper) const {
  const auto& joints = model.joints();
  for (int j = 0; j < static_cast<int>(joints.size()); ++j) {
    const AccelerationBounds b = joint_acceleration_bounds(joints[j], q[joints[j].q_index], v[joints[j].v_index], dt_, config_);
    lower[j] = b.lower;
    upper[j] = b.upper;
  }
}

}  // namespace frugal::control

#include "control/constraints/joint_acceleration_limits.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace frugal::control {

void check(const JointLimitsConfig& c, ConfigChecker checker) {
  checker.in_range("damper_security_rad", c.damper_security_rad, 0, kPi, "rad", ConfigChecker::End::Closed,
                   ConfigChecker::End::Open);
  if (!(std::isfinite(c.damper_influence_rad) && c.damper_influence_rad > c.damper_security_rad &&
        c.damper_influence_rad <= kPi))
    checker.fail("damper_influence_rad", "must be finite, > damper_security_rad (" + format_number(c.damper_security_rad) +
                                             " rad) and <= pi rad, got " + format_number(c.damper_influence_rad));
  checker.in_range("damper_xi", c.damper_xi, 0, 1e3, "rad/s", ConfigChecker::End::Open);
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

LimitRest limit_rest(const model::Joint& joint, double q, double rest_rad) {
  return {q - joint.lower <= rest_rad, joint.upper - q <= rest_rad};
}

AccelerationBounds passive_joint_bounds(const model::Joint& joint, double q, double q_dot, double dt, double rest_rad) {
  constexpr double inf = std::numeric_limits<double>::infinity();
  AccelerationBounds b{-inf, inf};
  const LimitRest rest = limit_rest(joint, q, rest_rad);
  if (rest.upper) b.upper = -q_dot / dt;  // at most at rest on the limit by the period's end
  if (rest.lower) b.lower = -q_dot / dt;
  if (b.lower > b.upper) b.lower = b.upper = -q_dot / dt;
  return b;
}

JointAccelerationLimits::JointAccelerationLimits(const model::Model& model, const JointCoordinates& coordinates,
                                                 const JointLimitsConfig& config, double dt)
    : model_(&model), config_(config), dt_(dt), joints_(coordinates.variable_joints()) {
  if (coordinates.eliminated())
    for (const JointCoordinates::Follower& f : coordinates.followers())
      followers_.push_back({f.joint, f.driver_variable - Layout::kBaseDofs, f.multiplier});
}

AccelerationBounds JointAccelerationLimits::bounds(const model::Joint& joint, const Eigen::Ref<const Eigen::VectorXd>& q,
                                                   const Eigen::Ref<const Eigen::VectorXd>& v) const {
  const double qi = q[joint.q_index], vi = v[joint.v_index];
  return joint.kind == model::JointKind::passive ? passive_joint_bounds(joint, qi, vi, dt_, config_.damper_security_rad)
                                                 : joint_acceleration_bounds(joint, qi, vi, dt_, config_);
}

void JointAccelerationLimits::update_bounds(const Eigen::Ref<const Eigen::VectorXd>& q, const Eigen::Ref<const Eigen::VectorXd>& v,
                                            Eigen::Ref<Eigen::VectorXd> lower, Eigen::Ref<Eigen::VectorXd> upper) const {
  const auto& joints = model_->joints();
  for (int i = 0; i < static_cast<int>(joints_.size()); ++i) {
    const AccelerationBounds b = bounds(joints[joints_[static_cast<std::size_t>(i)]], q, v);
    lower[i] = b.lower;
    upper[i] = b.upper;
  }
  // v̇_f = m v̇_d within the follower's bounds: v̇_d within them divided by m.
  for (const Follower& f : followers_) {
    if (f.multiplier == 0) continue;
    const AccelerationBounds b = bounds(joints[f.joint], q, v);
    double lo = b.lower / f.multiplier, hi = b.upper / f.multiplier;
    if (f.multiplier < 0) std::swap(lo, hi);
    lower[f.variable] = std::max(lower[f.variable], lo);
    upper[f.variable] = std::min(upper[f.variable], hi);
    // Contradicting bounds (driver and follower dampers at once): the middle, as the damper does.
    if (lower[f.variable] > upper[f.variable]) lower[f.variable] = upper[f.variable] = 0.5 * (lower[f.variable] + upper[f.variable]);
  }
}

}  // namespace frugal::control

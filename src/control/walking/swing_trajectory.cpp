#include "control/walking/swing_trajectory.hpp"

#include <cmath>
#include <stdexcept>

namespace frugal::control::walking {

Profile lift_profile(double tau) {
  if (!(tau > 0) || tau >= 1) return {0, 0, 0};
  const double s = tau * (1 - tau);
  return {64 * s * s * s,                                 // 64τ³(1 − τ)³
          192 * s * s * (1 - 2 * tau),                    // 192τ²(1 − τ)²(1 − 2τ)
          384 * s * (1 - 5 * tau + 5 * tau * tau)};       // 384τ(1 − τ)(1 − 5τ + 5τ²)
}

SwingTrajectory::SwingTrajectory(const model::Pose& from, const model::Pose& to, double t0_s, double t1_s, double apex_m)
    : from_(from), to_(to), t0_(t0_s), t1_(t1_s), apex_(apex_m) {
  if (!(std::isfinite(t0_s) && std::isfinite(t1_s) && t1_s > t0_s))
    throw std::invalid_argument("frugal::control::walking: a swing needs finite times with touch-down after lift-off");
  if (!(std::isfinite(apex_m) && apex_m >= 0))
    throw std::invalid_argument("frugal::control::walking: the swing apex height must be finite and >= 0 m");
  if (!from.p.allFinite() || !from.R.allFinite() || !to.p.allFinite() || !to.R.allFinite())
    throw std::invalid_argument("frugal::control::walking: the swing's end poses must be finite");
  w_ = model::log3(from.R.transpose() * to.R);
}

FrameReference SwingTrajectory::at(double t) const {
  const double T = t1_ - t0_;
  const double tau = (t - t0_) / T;
  const Profile s = minimum_jerk(tau), b = lift_profile(tau);
  const Eigen::Vector3d d = to_.p - from_.p, up = Eigen::Vector3d::UnitZ() * apex_;
  const Eigen::Vector3d w_world = from_.R * w_;
  FrameReference ref;
  ref.pose.p = from_.p + s.s * d + b.s * up;
  ref.pose.R = from_.R * model::exp3(s.s * w_);
  ref.velocity.head<3>() = (s.ds * d + b.ds * up) / T;
  ref.velocity.tail<3>() = w_world * (s.ds / T);
  ref.acceleration.head<3>() = (s.dds * d + b.dds * up) / (T * T);
  ref.acceleration.tail<3>() = w_world * (s.dds / (T * T));
  return ref;
}

}  // namespace frugal::control::walking

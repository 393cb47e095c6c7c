#include "experiment/square.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "control/minimum_jerk.hpp"

namespace frugal::experiment {

Profile side_profile(double tau, bool sharp) {
  if (tau <= 0) return {0, 0, 0};
  if (tau >= 1) return {1, 0, 0};
  if (sharp) return {tau, 1, 0};
  const control::Profile p = control::minimum_jerk(tau);
  return {p.s, p.ds, p.dds};
}

SquareTrajectory::SquareTrajectory(const model::Pose& start, const SquareConfig& config)
    : config_(config), start_(start) {
  if (!(std::isfinite(config.side_m) && config.side_m > 0))
    throw std::invalid_argument("square side must be a positive length in m, got " + std::to_string(config.side_m));
  if (!(std::isfinite(config.lap_s) && config.lap_s > 0))
    throw std::invalid_argument("square lap time must be positive in s, got " + std::to_string(config.lap_s));
  if (!start.p.allFinite() || !start.R.allFinite())
    throw std::invalid_argument("square start pose must be finite");
  const Eigen::Vector3d y = Eigen::Vector3d::UnitY() * config.side_m, z = Eigen::Vector3d::UnitZ() * config.side_m;
  corners_ = {start.p, start.p + z, start.p + z + y, start.p + y};
}

control::FrameReference SquareTrajectory::at(double t) const {
  control::FrameReference ref;
  ref.pose.R = start_.R;
  if (!(t > 0)) {  // also catches NaN: rest at the start
    ref.pose.p = corners_[0];
    return ref;
  }
  const double T = side_duration_s();
  const double in_lap = std::fmod(t, config_.lap_s);
  int side = static_cast<int>(in_lap / T);
  if (side > 3) side = 3;  // guards rounding at in_lap ≈ lap
  const double tau = (in_lap - side * T) / T;
  const Eigen::Vector3d& from = corners_[static_cast<std::size_t>(side)];
  const Eigen::Vector3d d = corners_[static_cast<std::size_t>((side + 1) % 4)] - from;
  const Profile pr = side_profile(tau, config_.sharp);
  ref.pose.p = from + pr.s * d;
  ref.velocity.head<3>() = (pr.ds / T) * d;
  ref.acceleration.head<3>() = (pr.dds / (T * T)) * d;
  return ref;
}

std::vector<Eigen::Vector3d> SquareTrajectory::polyline(int points_per_side) const {
  if (points_per_side < 1) throw std::invalid_argument("polyline needs at least one point per side");
  std::vector<Eigen::Vector3d> out;
  out.reserve(static_cast<std::size_t>(4 * points_per_side + 1));
  for (int side = 0; side < 4; ++side) {
    const Eigen::Vector3d& a = corners_[static_cast<std::size_t>(side)];
    const Eigen::Vector3d& b = corners_[static_cast<std::size_t>((side + 1) % 4)];
    for (int k = 0; k < points_per_side; ++k) out.push_back(a + (b - a) * (double(k) / points_per_side));
  }
  out.push_back(corners_[0]);
  return out;
}

}  // namespace frugal::experiment

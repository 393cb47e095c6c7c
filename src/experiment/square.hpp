#pragma once
// The left hand's reference of the paper's experiment: a vertical square in the world y–z plane,
// travelled at the hand's initial orientation, one corner being the hand's initial position.
//
// Corners (world frame, s = side): c0 = p0, c1 = p0 + s·ẑ, c2 = p0 + s·ẑ + s·ŷ, c3 = p0 + s·ŷ
// (up first, then outward along +y: for the left hand that is away from the torso), back to c0.
// Each side lasts lap/4. Smooth variant: quintic minimum-jerk rest-to-rest profile
// σ(τ) = 10τ³ − 15τ⁴ + 6τ⁵, so velocity and acceleration vanish at every corner and the reference
// is C² everywhere. Sharp variant: constant speed s/(lap/4) along each side (velocity jumps at the
// corners, acceleration zero). Before t = 0 the reference rests at c0; it repeats with period lap.
#include <Eigen/Core>
#include <array>
#include <vector>

#include "control/controller.hpp"
#include "experiment/run.hpp"

namespace frugal::experiment {

class SquareTrajectory {
 public:
  // Throws std::invalid_argument for a non-positive or non-finite side or lap time.
  SquareTrajectory(const model::Pose& start, const SquareConfig& config);

  // Pose, velocity and acceleration at time t [s] (world frame). No heap allocation.
  control::FrameReference at(double t) const;

  const Eigen::Vector3d& corner(int i) const { return corners_.at(static_cast<std::size_t>(i)); }
  const SquareConfig& config() const { return config_; }
  double side_duration_s() const { return config_.lap_s / 4; }

  // The path for drawing: points_per_side points along each side (≥ 1), closed (the last point is c0).
  std::vector<Eigen::Vector3d> polyline(int points_per_side = 1) const;

 private:
  SquareConfig config_;
  model::Pose start_;
  std::array<Eigen::Vector3d, 4> corners_;
};

// Rest-to-rest profile on τ ∈ [0, 1]: σ, dσ/dτ, d²σ/dτ² (quintic minimum jerk, or linear when sharp).
struct Profile { double s, ds, dds; };
Profile side_profile(double tau, bool sharp);

}  // namespace frugal::experiment

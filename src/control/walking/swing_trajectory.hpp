#pragma once
// The swing foot's SE(3) reference between lift-off (t0) and touch-down (t1), τ = (t − t0)/(t1 − t0):
//   p(τ) = p0 + σ(τ) (p1 − p0) + h·b(τ) ẑ        σ(τ) = 10τ³ − 15τ⁴ + 6τ⁵   (minimum jerk)
//                                                  b(τ) = 64 τ³ (1 − τ)³      (the lift: b(½) = 1)
//   R(τ) = R0 exp(σ(τ) w),  w = log(R0ᵀ R1)      so ω = R0 w σ̇ and ω̇ = R0 w σ̈ (world)
// σ and b have zero first and second derivatives at τ = 0 and 1, so the foot leaves and reaches the
// ground with zero velocity and acceleration, and the reference is C² in between. h is the apex
// height above the straight line from p0 to p1, reached at mid-swing. Before t0 and after t1 the
// reference rests at the end poses.
#include "control/minimum_jerk.hpp"
#include "control/tasks/frame_task.hpp"
#include "model/model.hpp"

namespace frugal::control::walking {

// b, db/dτ, d²b/dτ² of the lift profile 64 τ³ (1 − τ)³ (zero outside [0, 1]).
Profile lift_profile(double tau);

class SwingTrajectory {
 public:
  // Throws std::invalid_argument unless t1 > t0, apex_m ≥ 0 and everything is finite.
  SwingTrajectory(const model::Pose& from, const model::Pose& to, double t0_s, double t1_s, double apex_m);

  // Pose, velocity [ṗ; ω] and acceleration [p̈; ω̇] at t (world). No heap allocation.
  FrameReference at(double t) const;

  const model::Pose& from() const { return from_; }
  const model::Pose& to() const { return to_; }
  double t0() const { return t0_; }
  double t1() const { return t1_; }
  double apex_m() const { return apex_; }

 private:
  model::Pose from_, to_;
  double t0_, t1_, apex_;
  Eigen::Vector3d w_;  // log(R0ᵀ R1)
};

}  // namespace frugal::control::walking

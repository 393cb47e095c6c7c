// The swing foot's reference: at rest at lift-off and touch-down, the apex at mid-swing, and its
// velocities and accelerations (linear and angular) the finite differences of its poses.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "control/walking/swing_trajectory.hpp"

namespace frugal::control::walking {
namespace {

model::Pose pose(double x, double y, double z, double yaw, double roll) {
  model::Pose p;
  p.p << x, y, z;
  p.R = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX())).toRotationMatrix();
  return p;
}

const model::Pose kFrom = pose(0.03, -0.096, 0.0, 0.0, 0.02), kTo = pose(0.43, -0.1, 0.01, 0.3, 0.0);
constexpr double kT0 = 1.0, kT1 = 1.6, kApex = 0.05;

TEST(SwingTrajectory, LeavesAndLandsAtRest) {
  const SwingTrajectory s(kFrom, kTo, kT0, kT1, kApex);
  for (double t : {kT0 - 0.5, kT0, kT1, kT1 + 0.5}) {
    const FrameReference r = s.at(t);
    const model::Pose& end = t <= kT0 ? kFrom : kTo;
    EXPECT_LT((r.pose.p - end.p).norm(), 1e-12) << t;
    EXPECT_LT((r.pose.R - end.R).norm(), 1e-12) << t;
    EXPECT_LT(r.velocity.norm(), 1e-12) << t;
    EXPECT_LT(r.acceleration.norm(), 1e-12) << t;
  }
  // Just inside the ends the velocity grows like τ² and the acceleration like τ.
  const double eps = 1e-4;
  EXPECT_LT(s.at(kT0 + eps).velocity.norm(), 1e-5);
  EXPECT_LT(s.at(kT1 - eps).acceleration.norm(), 1e-1);
}

TEST(SwingTrajectory, ReachesTheApexAtMidSwing) {
  const SwingTrajectory s(kFrom, kTo, kT0, kT1, kApex);
  const FrameReference mid = s.at(0.5 * (kT0 + kT1));
  EXPECT_NEAR(mid.pose.p.z(), 0.5 * (kFrom.p.z() + kTo.p.z()) + kApex, 1e-12);
  EXPECT_NEAR(mid.velocity[2], (kTo.p.z() - kFrom.p.z()) * 1.875 / (kT1 - kT0), 1e-12);  // σ'(½) = 15/8
  // Nowhere higher above the straight line than the apex.
  double highest = 0;
  for (double t = kT0; t <= kT1; t += 1e-3) {
    const double tau = (t - kT0) / (kT1 - kT0);
    const double line = kFrom.p.z() + minimum_jerk(tau).s * (kTo.p.z() - kFrom.p.z());
    highest = std::max(highest, s.at(t).pose.p.z() - line);
  }
  EXPECT_NEAR(highest, kApex, 1e-9);
}

TEST(SwingTrajectory, VelocityAndAccelerationAreTheFiniteDifferences) {
  const SwingTrajectory s(kFrom, kTo, kT0, kT1, kApex);
  const double h = 1e-5;
  double worst[4] = {0, 0, 0, 0};
  for (double t = kT0 + 0.013; t < kT1; t += 0.0277) {
    const FrameReference r = s.at(t), lo = s.at(t - h), hi = s.at(t + h);
    const Eigen::Vector3d v = (hi.pose.p - lo.pose.p) / (2 * h);
    const Eigen::Vector3d w = model::log3(hi.pose.R * lo.pose.R.transpose()) / (2 * h);  // world angular velocity
    const model::Vector6 a = (hi.velocity - lo.velocity) / (2 * h);
    worst[0] = std::max(worst[0], (v - r.velocity.head<3>()).norm());
    worst[1] = std::max(worst[1], (w - r.velocity.tail<3>()).norm());
    worst[2] = std::max(worst[2], (a.head<3>() - r.acceleration.head<3>()).norm());
    worst[3] = std::max(worst[3], (a.tail<3>() - r.acceleration.tail<3>()).norm());
  }
  EXPECT_LT(worst[0], 1e-7);
  EXPECT_LT(worst[1], 1e-7);
  EXPECT_LT(worst[2], 1e-5);
  EXPECT_LT(worst[3], 1e-5);
}

TEST(SwingTrajectory, LiftProfileDerivatives) {
  const double h = 1e-6;
  for (double tau = 0.05; tau < 1; tau += 0.1) {
    const Profile p = lift_profile(tau), lo = lift_profile(tau - h), hi = lift_profile(tau + h);
    EXPECT_NEAR((hi.s - lo.s) / (2 * h), p.ds, 1e-6) << tau;
    EXPECT_NEAR((hi.ds - lo.ds) / (2 * h), p.dds, 1e-5) << tau;
  }
  EXPECT_DOUBLE_EQ(lift_profile(0.5).s, 1.0);
  EXPECT_EQ(lift_profile(0).ds, 0.0);
  EXPECT_EQ(lift_profile(1).dds, 0.0);
}

TEST(SwingTrajectory, RejectsBadInput) {
  EXPECT_THROW(SwingTrajectory(kFrom, kTo, 1.0, 1.0, kApex), std::invalid_argument);
  EXPECT_THROW(SwingTrajectory(kFrom, kTo, 1.0, 2.0, -0.01), std::invalid_argument);
  model::Pose bad = kTo;
  bad.p.x() = std::nan("");
  EXPECT_THROW(SwingTrajectory(kFrom, bad, 1.0, 2.0, kApex), std::invalid_argument);
}

}  // namespace
}  // namespace frugal::control::walking

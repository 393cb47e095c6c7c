// The square reference: corners, continuity, derivatives against finite differences, periodicity.
#include <gtest/gtest.h>

#include <cmath>

#include "experiment/square.hpp"
#include "model/model.hpp"

namespace frugal::experiment {
namespace {

model::Pose start_pose() {
  model::Pose p;
  p.p = Eigen::Vector3d(0.3, 0.25, 1.1);
  p.R = Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  return p;
}

TEST(SideProfile, EndpointsAndDerivativesByFiniteDifferences) {
  for (bool sharp : {false, true}) {
    EXPECT_EQ(side_profile(0, sharp).s, 0);
    EXPECT_EQ(side_profile(1, sharp).s, 1);
    EXPECT_NEAR(side_profile(0.5, sharp).s, 0.5, 1e-15);  // both profiles are point-symmetric
    const double h = 1e-6;
    for (double tau = 0.05; tau < 1; tau += 0.05) {
      const Profile p = side_profile(tau, sharp);
      EXPECT_NEAR(p.ds, (side_profile(tau + h, sharp).s - side_profile(tau - h, sharp).s) / (2 * h), 1e-7);
      EXPECT_NEAR(p.dds, (side_profile(tau + h, sharp).ds - side_profile(tau - h, sharp).ds) / (2 * h), 1e-6);
    }
  }
  // Minimum jerk: rest to rest, peak speed 15/8 at mid-side.
  EXPECT_NEAR(side_profile(1e-9, false).ds, 0, 1e-12);
  EXPECT_NEAR(side_profile(1 - 1e-9, false).ds, 0, 1e-12);
  EXPECT_NEAR(side_profile(1e-9, false).dds, 0, 1e-6);
  EXPECT_NEAR(side_profile(1 - 1e-9, false).dds, 0, 1e-6);
  EXPECT_NEAR(side_profile(0.5, false).ds, 15.0 / 8, 1e-12);
}

TEST(Square, CornersLieInTheVerticalYZPlane) {
  const SquareConfig cfg;  // 0.15 m, 4 s per lap
  const SquareTrajectory sq(start_pose(), cfg);
  const Eigen::Vector3d p0 = start_pose().p;
  const double s = cfg.side_m;
  EXPECT_TRUE(sq.corner(0).isApprox(p0));
  EXPECT_TRUE((sq.corner(1) - p0).isApprox(Eigen::Vector3d(0, 0, s)));
  EXPECT_TRUE((sq.corner(2) - p0).isApprox(Eigen::Vector3d(0, s, s)));
  EXPECT_TRUE((sq.corner(3) - p0).isApprox(Eigen::Vector3d(0, s, 0)));
  for (bool sharp : {false, true}) {
    SquareConfig c = cfg;
    c.sharp = sharp;
    const SquareTrajectory t(start_pose(), c);
    for (int i = 0; i <= 8; ++i)  // two laps: corner i at t = i · lap/4
      EXPECT_LT((t.at(i * 1.0).pose.p - t.corner(i % 4)).norm(), 1e-12) << "corner " << i << " sharp " << sharp;
  }
}

TEST(Square, OrientationFixedAndPathOnTheSquare) {
  const SquareConfig cfg;
  const SquareTrajectory sq(start_pose(), cfg);
  const Eigen::Vector3d p0 = start_pose().p;
  for (double t = -1; t < 9; t += 0.0137) {
    const control::FrameReference r = sq.at(t);
    EXPECT_TRUE(r.pose.R.isApprox(start_pose().R, 1e-15));
    EXPECT_EQ(r.velocity.tail<3>().norm(), 0);
    EXPECT_EQ(r.acceleration.tail<3>().norm(), 0);
    const Eigen::Vector3d d = r.pose.p - p0;
    EXPECT_NEAR(d.x(), 0, 1e-15);
    // On the boundary of [0, s]²: inside the box and on one of its edges.
    const double s = cfg.side_m, y = d.y(), z = d.z();
    EXPECT_GE(y, -1e-12);
    EXPECT_LE(y, s + 1e-12);
    EXPECT_GE(z, -1e-12);
    EXPECT_LE(z, s + 1e-12);
    const double to_edge = std::min({std::abs(y), std::abs(y - s), std::abs(z), std::abs(z - s)});
    EXPECT_LT(to_edge, 1e-12) << "t = " << t;
  }
  EXPECT_TRUE(sq.at(-0.5).pose.p.isApprox(p0));  // rests at the start before t = 0
}

TEST(Square, DerivativesMatchFiniteDifferences) {
  for (bool sharp : {false, true}) {
    SquareConfig cfg;
    cfg.sharp = sharp;
    cfg.side_m = 0.2;
    cfg.lap_s = 3.0;
    const SquareTrajectory sq(start_pose(), cfg);
    const double T = sq.side_duration_s();
    const double vmax = (sharp ? 1.0 : 15.0 / 8) * cfg.side_m / T;
    const double h = 1e-5;
    double max_speed = 0;
    for (double t = 0.001; t < 2 * cfg.lap_s; t += 0.0071) {
      const control::FrameReference r = sq.at(t);
      // Continuity: no jump larger than the peak speed allows.
      EXPECT_LE((sq.at(t + 1e-4).pose.p - r.pose.p).norm(), vmax * 1e-4 * (1 + 1e-9) + 1e-15);
      max_speed = std::max(max_speed, r.velocity.head<3>().norm());
      const double in_side = std::fmod(t, T);
      if (in_side < 2 * h || in_side > T - 2 * h) continue;  // central differences straddle a corner
      const Eigen::Vector3d v_fd = (sq.at(t + h).pose.p - sq.at(t - h).pose.p) / (2 * h);
      const Eigen::Vector3d a_fd = (sq.at(t + h).velocity.head<3>() - sq.at(t - h).velocity.head<3>()) / (2 * h);
      EXPECT_LT((v_fd - r.velocity.head<3>()).norm(), 1e-7) << "t = " << t;
      EXPECT_LT((a_fd - r.acceleration.head<3>()).norm(), 1e-5) << "t = " << t;
    }
    EXPECT_NEAR(max_speed, vmax, vmax * (sharp ? 1e-12 : 1e-3));
    if (!sharp) {  // smooth: at rest at every corner, so velocity is continuous across it too
      for (int i = 1; i < 8; ++i) {
        EXPECT_LT(sq.at(i * T).velocity.norm(), 1e-12);
        EXPECT_LT(sq.at(i * T - 1e-6).velocity.norm(), 1e-8);
        EXPECT_LT(sq.at(i * T + 1e-6).velocity.norm(), 1e-8);
        EXPECT_LT(sq.at(i * T + 1e-6).acceleration.norm(), 1e-2);
      }
    }
  }
}

TEST(Square, Periodic) {
  const SquareTrajectory sq(start_pose(), SquareConfig{});
  for (double t = 0; t < 4; t += 0.173) {
    EXPECT_LT((sq.at(t).pose.p - sq.at(t + 4).pose.p).norm(), 1e-12);
    EXPECT_LT((sq.at(t).velocity - sq.at(t + 8).velocity).norm(), 1e-10);
  }
}

TEST(Square, PolylineIsTheClosedSquare) {
  const SquareTrajectory sq(start_pose(), SquareConfig{});
  const auto corners = sq.polyline();
  ASSERT_EQ(corners.size(), 5u);
  for (int i = 0; i < 5; ++i) EXPECT_TRUE(corners[static_cast<std::size_t>(i)].isApprox(sq.corner(i % 4)));
  const auto dense = sq.polyline(10);
  ASSERT_EQ(dense.size(), 41u);
  for (std::size_t i = 1; i < dense.size(); ++i) EXPECT_NEAR((dense[i] - dense[i - 1]).norm(), 0.015, 1e-12);
  EXPECT_THROW(sq.polyline(0), std::invalid_argument);
}

TEST(Square, RejectsBadConfiguration) {
  SquareConfig c;
  c.side_m = 0;
  EXPECT_THROW(SquareTrajectory(start_pose(), c), std::invalid_argument);
  c = {};
  c.lap_s = -1;
  EXPECT_THROW(SquareTrajectory(start_pose(), c), std::invalid_argument);
  c = {};
  c.lap_s = std::nan("");
  EXPECT_THROW(SquareTrajectory(start_pose(), c), std::invalid_argument);
}

}  // namespace
}  // namespace frugal::experiment

// The support polygon and the ZMP margin: hulls of known point sets (interior, duplicate and
// collinear points dropped, counter-clockwise), signed distances against hand-computed values
// inside, on and outside, and the two-feet polygon of a stance.
#include <gtest/gtest.h>

#include <cmath>

#include "experiment/support_polygon.hpp"

namespace frugal::experiment {
namespace {

using V = Eigen::Vector2d;

double signed_area(const std::vector<V>& p) {
  double a = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const V& u = p[i];
    const V& w = p[(i + 1) % p.size()];
    a += u.x() * w.y() - u.y() * w.x();
  }
  return a / 2;
}

TEST(ConvexHull, DropsInteriorDuplicateAndCollinearPointsCounterClockwise) {
  const std::vector<V> hull = convex_hull({V(0, 0), V(2, 0), V(1, 0), V(2, 1), V(0, 1), V(1, 0.5), V(2, 0), V(0, 0.5)});
  ASSERT_EQ(hull.size(), 4u);
  EXPECT_DOUBLE_EQ(signed_area(hull), 2.0);  // positive: counter-clockwise; the 2 × 1 rectangle
  for (const V& corner : {V(0, 0), V(2, 0), V(2, 1), V(0, 1)}) {
    bool found = false;
    for (const V& h : hull) found = found || h == corner;
    EXPECT_TRUE(found) << corner.transpose();
  }
}

TEST(ConvexHull, FewerThanThreeDistinctPointsComeBackSorted) {
  EXPECT_EQ(convex_hull({}).size(), 0u);
  const std::vector<V> two = convex_hull({V(1, 1), V(0, 0), V(1, 1)});
  ASSERT_EQ(two.size(), 2u);
  EXPECT_EQ(two[0], V(0, 0));
  EXPECT_EQ(two[1], V(1, 1));
  // Collinear points have no area: the two ends only.
  EXPECT_EQ(convex_hull({V(0, 0), V(1, 1), V(2, 2)}).size(), 2u);
}

TEST(SignedDistance, InsideIsTheNearestEdgeOutsideTheNearestPointNegated) {
  const std::vector<V> rect = convex_hull({V(0, 0), V(0.22, 0), V(0.22, 0.12), V(0, 0.12)});  // a sole
  EXPECT_NEAR(signed_distance_inside(rect, V(0.11, 0.06)), 0.06, 1e-15);  // centre: half the width
  EXPECT_NEAR(signed_distance_inside(rect, V(0.02, 0.06)), 0.02, 1e-15);  // near the heel
  EXPECT_NEAR(signed_distance_inside(rect, V(0.22, 0.05)), 0.0, 1e-15);   // on an edge
  EXPECT_NEAR(signed_distance_inside(rect, V(0.25, 0.06)), -0.03, 1e-15);  // beyond the toe
  // Outside past a corner: the distance to the corner, not to the edges' lines.
  EXPECT_NEAR(signed_distance_inside(rect, V(0.25, 0.16)), -0.05, 1e-15);
  EXPECT_TRUE(std::isnan(signed_distance_inside({V(0, 0), V(1, 0)}, V(0, 0))));
  EXPECT_TRUE(std::isnan(signed_distance_inside(rect, V(NAN, 0))));
}

TEST(SignedDistance, TwoFeetMakeOneHullBetweenThem) {
  // Two 0.2 × 0.1 soles 0.2 m apart (centres at y = ±0.1), the right one 0.1 m ahead.
  std::vector<V> corners;
  for (const V& c : {V(0, 0.1), V(0.1, -0.1)})
    for (const V& d : {V(0.1, 0.05), V(0.1, -0.05), V(-0.1, -0.05), V(-0.1, 0.05)}) corners.push_back(c + d);
  const std::vector<V> hull = convex_hull(corners);
  EXPECT_EQ(hull.size(), 6u);  // the inner corners of the staggered soles are inside
  // Midway between the feet the nearest edges are the two slanted sides joining the soles, e.g.
  // from (−0.1, 0.05) to (0, −0.15): |(0.1, −0.2) × (0.15, −0.05)| / ‖(0.1, −0.2)‖ = 0.025/√0.05.
  EXPECT_NEAR(signed_distance_inside(hull, V(0.05, 0)), 0.025 / std::sqrt(0.05), 1e-15);
  // Beside the soles but outside the slanted side from (0.2, −0.05) to (0.1, 0.15): its foot point
  // lies on that edge, at 0.015/√0.05.
  EXPECT_NEAR(signed_distance_inside(hull, V(0.19, 0.12)), -0.015 / std::sqrt(0.05), 1e-15);
}

}  // namespace
}  // namespace frugal::experiment

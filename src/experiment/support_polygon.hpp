#pragma once
// The support polygon of walking: the convex hull of the supporting feet's sole corners in the
// ground plane, and how far a point (the measured ZMP) lies inside it.
#include <Eigen/Core>
#include <vector>

namespace frugal::experiment {

// Convex hull of points in the plane, counter-clockwise, without collinear points (Andrew's
// monotone chain). Fewer than three distinct points give them as they are (sorted).
std::vector<Eigen::Vector2d> convex_hull(std::vector<Eigen::Vector2d> points);

// Signed distance from p to the boundary of a convex polygon given counter-clockwise: positive
// inside (the distance to the nearest edge), negative outside (minus the distance to the polygon).
// NaN for a polygon of fewer than three vertices or a non-finite p.
double signed_distance_inside(const std::vector<Eigen::Vector2d>& polygon, const Eigen::Vector2d& p);

}  // namespace frugal::experiment

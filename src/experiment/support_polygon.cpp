#include "experiment/support_polygon.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace frugal::experiment {

namespace {
double cross(const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
}
}  // namespace

std::vector<Eigen::Vector2d> convex_hull(std::vector<Eigen::Vector2d> p) {
  std::sort(p.begin(), p.end(), [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  p.erase(std::unique(p.begin(), p.end()), p.end());
  if (p.size() < 3) return p;
  std::vector<Eigen::Vector2d> hull(2 * p.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {  // lower chain
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], p[i]) <= 0) --k;
    hull[k++] = p[i];
  }
  for (std::size_t i = p.size() - 1, lower = k + 1; i-- > 0;) {  // upper chain
    while (k >= lower && cross(hull[k - 2], hull[k - 1], p[i]) <= 0) --k;
    hull[k++] = p[i];
  }
  hull.resize(k - 1);  // the last point is the first
  return hull;
}

double signed_distance_inside(const std::vector<Eigen::Vector2d>& polygon, const Eigen::Vector2d& p) {
  const std::size_t n = polygon.size();
  if (n < 3 || !p.allFinite()) return std::numeric_limits<double>::quiet_NaN();
  bool inside = true;
  double to_edge_line = std::numeric_limits<double>::infinity(), to_segment = to_edge_line;
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d& a = polygon[i];
    const Eigen::Vector2d& b = polygon[(i + 1) % n];
    const Eigen::Vector2d e = b - a;
    const double side = cross(a, b, p) / e.norm();  // > 0: on the inner side of this edge
    if (side < 0) inside = false;
    to_edge_line = std::min(to_edge_line, side);
    const double s = std::clamp((p - a).dot(e) / e.squaredNorm(), 0.0, 1.0);
    to_segment = std::min(to_segment, (a + s * e - p).norm());
  }
  return inside ? to_edge_line : -to_segment;
}

}  // namespace frugal::experiment

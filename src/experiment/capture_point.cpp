#include "experiment/capture_point.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "model/model.hpp"
#include "sim/simulator.hpp"

namespace frugal::experiment {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

}  // namespace

double distance_to_boundary(const std::vector<Eigen::Vector2d>& polygon, const Eigen::Vector2d& p,
                            const Eigen::Vector2d& u) {
  if (polygon.size() < 3 || !(std::abs(u.norm() - 1) < 1e-9)) return kNaN;
  double t_exit = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < polygon.size(); ++i) {
    const Eigen::Vector2d& a = polygon[i];
    const Eigen::Vector2d edge = polygon[(i + 1) % polygon.size()] - a;
    const Eigen::Vector2d n = Eigen::Vector2d(edge.y(), -edge.x()).normalized();  // outward for counter-clockwise
    const double inside = n.dot(a - p);                                           // ≥ 0 when p is inside
    if (inside < -1e-12) return kNaN;
    const double toward = n.dot(u);
    if (toward > 0) t_exit = std::min(t_exit, std::max(0.0, inside) / toward);
  }
  return t_exit;
}

double Pendulum::omega0() const { return std::sqrt(gravity_mps2 / com_height_m); }

double capture_force_limit_N(const Pendulum& p, double d_m, double duration_s, double height_ratio) {
  if (!(p.mass_kg > 0 && p.com_height_m > 0 && p.gravity_mps2 > 0 && d_m >= 0 && duration_s >= 0 && height_ratio > 0))
    throw std::invalid_argument("capture_force_limit_N: mass, CoM height, gravity and height ratio must be > 0, "
                                "the edge distance and the duration >= 0");
  const double w = p.omega0();
  if (duration_s == 0) return std::numeric_limits<double>::infinity();
  return p.mass_kg * w * w * d_m / (-std::expm1(-w * duration_s)) / height_ratio;
}

double capture_impulse_limit_Ns(const Pendulum& p, double d_m, double duration_s, double height_ratio) {
  if (duration_s == 0) {
    capture_force_limit_N(p, d_m, 0, height_ratio);  // the same argument checks
    return p.mass_kg * p.omega0() * d_m / height_ratio;
  }
  return capture_force_limit_N(p, d_m, duration_s, height_ratio) * duration_s;
}

Pendulum StandingGeometry::pendulum() const { return {mass_kg, com_m.z() - support_height_m, gravity_mps2}; }

double StandingGeometry::push_height_ratio() const {
  return (push_point_m.z() - support_height_m) / (com_m.z() - support_height_m);
}

double StandingGeometry::edge_distance_m(const Eigen::Vector2d& u) const {
  return distance_to_boundary(support_polygon, com_m.head<2>(), u);
}

StandingGeometry measure_standing_geometry(const std::string& robot_path) {
  const model::Model model = model::Model::load(robot_path.empty() ? model::default_robot_path() : robot_path);
  sim::Simulator simulator(model.description());
  simulator.reset_to_nominal();
  model::Data data(model);
  model::compute_terms(model, data, simulator.q(), Eigen::VectorXd::Zero(model.nv()));
  StandingGeometry g;
  g.mass_kg = model.total_mass();
  g.gravity_mps2 = model.gravity().norm();
  g.com_m = data.com;
  g.push_point_m = simulator.body_com();
  g.contact_points_m = simulator.contact_points();
  std::vector<Eigen::Vector2d> xy;
  for (const auto& c : g.contact_points_m) {
    g.support_height_m += c.z() / static_cast<double>(g.contact_points_m.size());
    xy.push_back(c.head<2>());
  }
  g.support_polygon = convex_hull(xy);
  return g;
}

}  // namespace frugal::experiment

#pragma once
// The capture-point bound on a horizontal push: how large an impulse a robot standing on its support
// polygon can take without stepping, by the linear inverted pendulum (LIP). With the CoM c at constant
// height z_c, ω0 = √(g / z_c), the instantaneous capture point is ξ = c + ċ / ω0, and the robot can come
// to rest without a step while ξ stays inside the support polygon. For a constant force F during T on a
// robot at rest, with the centre of pressure held at the polygon's edge at distance d along the push,
//   F_max = m ω0² d / (1 − e^(−ω0 T)),   J_max = F_max T = m ω0 d · ω0 T / (1 − e^(−ω0 T)),
// which tends to the impulsive bound m ω0 d as T → 0. A force applied at height z_f rather than through
// the CoM acts, for a robot that keeps its centroidal angular momentum constant, like z_f / z_c times
// that force (F_max scales by z_c / z_f). Derivation and its assumptions: docs/pushes.md.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "experiment/support_polygon.hpp"  // convex_hull: the polygon the bound is measured in

namespace frugal::experiment {

// Distance [m] from p along the unit direction u to the boundary of a convex polygon (counter-clockwise,
// as convex_hull gives it); 0 on the boundary, NaN when p is outside or the polygon is degenerate.
double distance_to_boundary(const std::vector<Eigen::Vector2d>& polygon, const Eigen::Vector2d& p,
                            const Eigen::Vector2d& u);

// The LIP of a standing robot.
struct Pendulum {
  double mass_kg = 0;
  double com_height_m = 0;      // z_c above the support surface
  double gravity_mps2 = 9.81;   // |g|
  double omega0() const;        // √(g / z_c) [1/s]
};

// Largest constant force [N] during duration_s after which the capture point is still within d_m of
// the CoM's starting projection (the centre of pressure at the edge throughout). height_ratio = z_f / z_c
// of the force's point of application (1: through the CoM). duration 0: +inf (see the impulse).
double capture_force_limit_N(const Pendulum& p, double d_m, double duration_s, double height_ratio = 1);
// J_max = F_max · T [N·s]; for duration 0 the impulsive limit m ω0 d / height_ratio.
double capture_impulse_limit_Ns(const Pendulum& p, double d_m, double duration_s, double height_ratio = 1);

// The standing robot's geometry at its nominal posture, measured on the simulated robot.
struct StandingGeometry {
  double mass_kg = 0, gravity_mps2 = 0;
  Eigen::Vector3d com_m = Eigen::Vector3d::Zero();         // whole-body CoM, world
  Eigen::Vector3d push_point_m = Eigen::Vector3d::Zero();  // the torso body's CoM, where pushes act, world
  double support_height_m = 0;                             // mean height of the sole contact points
  std::vector<Eigen::Vector3d> contact_points_m;           // the sole contact points, world
  std::vector<Eigen::Vector2d> support_polygon;            // their convex hull in x–y, counter-clockwise

  Pendulum pendulum() const;                                // z_c = CoM height above the soles
  double push_height_ratio() const;                         // z_f / z_c, both above the soles
  // Distance from the CoM's ground projection to the polygon's edge along the unit direction u [m].
  double edge_distance_m(const Eigen::Vector2d& u) const;
};
// Loads the robot description (empty: the shipped humanoid) and measures it standing at its nominal
// state. Throws what the model and simulator throw for a bad description.
StandingGeometry measure_standing_geometry(const std::string& robot_path = "");

}  // namespace frugal::experiment

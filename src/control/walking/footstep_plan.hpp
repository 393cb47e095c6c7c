#pragma once
// A footstep plan for walking straight ahead: where each foot lands, when it lifts off and lands,
// and the ZMP reference the CoM preview (zmp_preview.hpp) tracks. Pure geometry and timing (Eigen
// only); the scenario (experiment/walk) turns it into tasks and contact switches.
//
// Timeline (t = 0 at the start of the walk, both feet on the ground):
//   initial double support [0, T_i): the ZMP moves linearly from the start point (the CoM's ground
//                                    projection) to the centre of the first stance foot;
//   step i = 0 … n−1, each of duration T_step = T_ss + T_ds:
//     single support [lift_off_i, touch_down_i)   (T_ss = T_step − T_ds): the swing foot flies from
//                                                  its footprint to the next, the ZMP stays at the
//                                                  centre of the stance foot;
//     double support [touch_down_i, end_i)         (T_ds): the ZMP moves linearly to the centre of the
//                                                  foot that just landed;
//   the last step's double support lasts T_f (final_double_support_s) and takes the ZMP to the final
//   point: the middle of the two feet plus the offset the CoM had from the middle of the start feet.
//
// Footprints (sole-frame poses): the first swing foot is `first_swing`, then the feet alternate.
// Step i (1-based) lands i·L ahead of the start feet's middle for i < n, and the last one lands
// beside the other foot, at (n − 1)·L, so that the robot stops on both feet. "Ahead" is the start
// feet's mean heading; the feet are foot_spacing apart across it (0: as they start). Planned
// footprints are flat (roll = pitch = 0), at the heading's yaw and the start soles' mean height.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "control/config_problem.hpp"
#include "model/model.hpp"

namespace frugal::control::walking {

enum class Foot { left = 0, right = 1 };  // the controller's contact and foot-task order
inline Foot other(Foot f) { return f == Foot::left ? Foot::right : Foot::left; }
inline int index(Foot f) { return static_cast<int>(f); }
const char* to_string(Foot f);  // "left", "right"

struct FootstepPlanConfig {
  int steps = 8;                          // n ≥ 1
  double step_length_m = 0.2;             // L: forward distance between successive footprints
  double foot_spacing_m = 0;              // lateral distance between the feet; 0: the start stance's
  double step_duration_s = 0.8;           // T_step: single + double support
  double double_support_s = 0.2;          // T_ds
  double initial_double_support_s = 1.0;  // T_i
  double final_double_support_s = 1.0;    // T_f
  Foot first_swing = Foot::right;
};

// Ranges: steps in [1, 100]; step_length_m in [−0.5, 0.5] m; foot_spacing_m 0 or in [0.05, 1] m;
// step_duration_s in [0.2, 10] s; double_support_s in [0.01, step_duration_s − 0.1] s (a single
// support of at least 0.1 s); initial and final double support in [0.1, 10] s.
void check(const FootstepPlanConfig& config, ConfigChecker checker);

struct Step {
  Foot swing;
  model::Pose from, to;             // the swing foot's footprint before and after (sole frame, world)
  double lift_off_s = 0;            // start of single support
  double touch_down_s = 0;          // end of single support, start of double support
  double end_s = 0;                 // end of the double support that follows
};

// Which feet carry the robot at an instant, and the step in swing (−1 in double support).
struct Support {
  bool left = true, right = true;
  int swing_step = -1;
  bool on(Foot f) const { return f == Foot::left ? left : right; }
};

class FootstepPlan {
 public:
  // From the feet's start poses (sole frames, world) and the CoM's start position (its ground
  // projection is where the ZMP starts and, offset to the final feet, where it ends). Throws
  // std::invalid_argument listing the configuration's problems.
  FootstepPlan(const FootstepPlanConfig& config, const model::Pose& left_start, const model::Pose& right_start,
               const Eigen::Vector3d& com_start);

  const FootstepPlanConfig& config() const { return config_; }
  const std::vector<Step>& steps() const { return steps_; }
  double duration_s() const { return steps_.back().end_s; }  // end of the final double support
  const model::Pose& start(Foot f) const { return start_[index(f)]; }
  const model::Pose& final_footprint(Foot f) const { return final_[index(f)]; }
  double ground_height_m() const { return ground_; }
  const Eigen::Vector2d& zmp_start() const { return zmp_start_; }
  const Eigen::Vector2d& zmp_final() const { return zmp_final_; }

  Support support(double t) const;
  // The footprint a foot stands on (or last stood on) at t: its start pose before its first step.
  const model::Pose& footprint(Foot f, double t) const;
  // The ZMP reference in the ground plane (world x, y; piecewise linear in t, constant outside the plan).
  Eigen::Vector2d zmp_reference(double t) const;

 private:
  FootstepPlanConfig config_;
  model::Pose start_[2], final_[2];
  double ground_ = 0;
  Eigen::Vector2d zmp_start_, zmp_final_;
  std::vector<Step> steps_;
};

}  // namespace frugal::control::walking

#pragma once
// The walking scenario (`frugal simulate --scenario walk`): the robot walks a footstep plan
// (control/walking/footstep_plan.hpp) with its CoM on the ZMP preview controller's reference
// (control/walking/zmp_preview.hpp) and its swing feet on minimum-jerk SE(3) trajectories
// (control/walking/swing_trajectory.hpp), switching contacts in the controller at lift-off and
// touch-down, then stands. Its accuracy measures and thresholds are below; docs/walking.md gives
// their reasons. This header holds the configuration, the thresholds and a trajectory row; the
// scenario itself is in walk.cpp (experiment/scenario.hpp).
#include <Eigen/Core>
#include <string>
#include <vector>

#include "control/config_problem.hpp"
#include "control/controller_config.hpp"
#include "control/walking/footstep_plan.hpp"
#include "control/walking/zmp_preview.hpp"
#include "qp/solver.hpp"

namespace frugal::experiment {

struct WalkConfig {
  control::walking::FootstepPlanConfig plan;  // the "walk" object's own keys (steps, step_length_m, …)
  double swing_height_m = 0.05;               // apex of the swing foot above the line between its footprints
  double settle_s = 1.0;                      // standing after the plan's end, to see that it stops
  control::walking::PreviewConfig preview;    // "walk.preview"
  // Force a refresh of G, C and the factorization at every contact switch; false: the switch
  // changes vectors only and frozen matrices survive it (docs/walking.md, "Contact switches").
  bool refresh_at_switch = false;
};

// Every range problem, fields under "walk." (plan, swing_height_m in [0, 0.3] m, settle_s in
// [0, 60] s, preview).
void check(const WalkConfig& config, control::ConfigChecker checker);
// The simulated time of a walk: the plan's duration plus settle_s (no robot needed).
double walk_duration_s(const WalkConfig& config);

// The controller the walk runs by default: the Table II–III controller with the hand task off and
// the left arm back on the posture task (the hands hold their posture), the legs' posture weight
// low enough for the CoM and the feet to move them, the CoM task stiffer and heavier than Table
// II–III's, one frame task per foot (frame tasks 1 and 2: left_foot, right_foot) that tracks the
// swing trajectory while its contact is inactive, and an orientation task on the torso (frame task
// 3: the description's frames.torso, held where it starts).
control::ControllerConfig walk_controller_config();
// The walk needs a frame task on each foot; the indices of those on "left_foot" and "right_foot"
// among the controller's frame tasks (0 is the hand), -1 when missing.
int foot_task_index(const control::ControllerConfig& config, control::walking::Foot foot);

// Walking thresholds (max over the run below them; the ZMP margin's min above it), docs/walking.md.
inline constexpr double kWalkComThreshold_m = 1e-2;             // CoM vs the preview reference
inline constexpr double kWalkSwingPositionThreshold_m = 1e-2;   // swing foot vs its trajectory
inline constexpr double kWalkSwingOrientationThreshold_rad = 2e-2;
inline constexpr double kWalkLandingThreshold_m = 1e-2;         // each landing vs its footprint
inline constexpr double kWalkSlipThreshold_m = 5e-3;            // stance foot's horizontal drift
inline constexpr double kWalkZmpMarginThreshold_m = 1e-2;       // measured ZMP inside the support polygon
inline constexpr double kWalkStopSpeed_mps = 2e-2;              // "stopped": the CoM slower than this at the end

// One row of a walk's trajectory.csv: the state at the start of a control period (world frame; NaN
// where a quantity does not apply, e.g. the swing foot in double support).
struct WalkSample {
  double t_s = 0;
  int swing_step = -1;                      // the step in single support, -1 in double support
  Eigen::Vector3d com_reference_m = Eigen::Vector3d::Zero(), com_m = Eigen::Vector3d::Zero();
  Eigen::Vector2d zmp_reference_m = Eigen::Vector2d::Zero(), zmp_model_m = Eigen::Vector2d::Zero(),
                  zmp_m = Eigen::Vector2d::Zero();  // the plan's, the cart-table model's, the measured
  double zmp_margin_m = 0;                  // signed distance inside the support polygon
  Eigen::Vector3d left_foot_m = Eigen::Vector3d::Zero(), right_foot_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d swing_reference_m = Eigen::Vector3d::Zero();
  double left_force_z_N = 0, right_force_z_N = 0;  // measured normal forces
  bool left_active = true, right_active = true;    // the controller's contacts
  double e_com_m = 0, e_swing_position_m = 0, e_swing_orientation_rad = 0, slip_m = 0;
  int active_inequalities = 0;
  qp::Status qp_status = qp::Status::Optimal;
  bool qp_failed = false;
  int qp_iterations = 0;
  double qp_solve_us = 0, controller_us = 0;
  bool refactorized = false;
};
std::string walk_trajectory_csv(const std::vector<WalkSample>& samples);

}  // namespace frugal::experiment

#pragma once
// frugal::experiment — the scenario (left hand tracking a vertical square) in closed loop with the
// simulation, its accuracy measures (paper Table I) and effort measures.
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "control/controller.hpp"
#include "experiment/paper.hpp"   // Table I thresholds
#include "sim/simulator.hpp"

namespace frugal::experiment {

struct SquareConfig {
  double side_m = 0.15;        // in the world y–z plane, starting at the hand's initial pose
  double lap_s = 4.0;          // one lap; each side a smooth rest-to-rest profile
  bool sharp = false;          // sharp-cornered variant: constant speed along each side
};

struct RunConfig {
  std::string robot;           // robot description file; empty: the default humanoid
  control::ControllerConfig controller;
  sim::Settings sim;
  SquareConfig square;
  double duration_s = 8.0;
  std::optional<sim::Push> push;
  std::string record_qp_dir;   // when set, each period's QP is written there as NNNNNN.qp
};
RunConfig run_config_from_json(const nlohmann::json& j);   // throws std::runtime_error naming the bad key
nlohmann::json to_json(const RunConfig& c);

struct Stat { double mean = 0, max = 0; };
struct RunSummary {
  bool fell = false;
  double fall_time_s = -1;
  double duration_s = 0;
  double control_frequency_hz = 0, hand_gain = 0, noise = 0;
  int update_ratio = 1;
  std::uint64_t seed = 0;
  Stat hand_position_m, hand_orientation_rad, com_m, posture_m;
  bool meets_accuracy = false;  // not fallen, no QP failure, and every max below its Table I threshold
  double qp_solve_ms_per_s = 0, controller_ms_per_s = 0, qp_iterations_mean = 0;
  int qp_failures = 0;
  int control_periods = 0;
  // Added: wall time of the loop itself (controller, physics, measures; not setup, not file writing) [s].
  double wall_time_s = 0;
  // The state the run ends in (after its last period): CoM error against the CoM target [m] and CoM
  // speed [m/s]; whether a pushed robot came back to rest (study_push.hpp). NaN when not finite.
  double final_com_error_m = std::numeric_limits<double>::quiet_NaN();
  double final_com_speed_mps = std::numeric_limits<double>::quiet_NaN();
  // Where the constraints bind: periods whose solved QP (not failed) has an inequality in its active set
  // (a bound or a row at its lower or upper side, not an equality), and the most active inequalities in
  // one QP, the largest active-set changes (adds + drops) of one solve. -1: not recorded (a summary
  // written before these fields existed).
  int qp_active_inequality_periods = -1;
  int active_inequalities_max = -1;
  int qp_iterations_max = -1;
};
nlohmann::json to_json(const RunSummary& s);     // the summary.json layout of the README
RunSummary summary_from_json(const nlohmann::json& j);

// Runs the closed loop. When out_dir is non-empty writes out_dir/trajectory.csv and
// out_dir/summary.json (atomically). Throws for bad configuration; a fall is a result, not an error.
RunSummary run_simulation(const RunConfig& config, const std::string& out_dir = "");

// ---- additions to the interface above -----------------------------------------------------------

// Throws std::invalid_argument listing every problem of a configuration run_simulation cannot run,
// each as "field: message" with the field's JSON path: the controller's own (control::config_problems,
// under "controller."), then the run's: duration, square side or lap, physics timestep ≤ 0, a
// control frequency above the physics rate or a duration shorter than one period, a push that is
// not finite or starts or lasts less than 0 s.
void validate(const RunConfig& config);

// Physics steps per control period, N = max(1, round(1 / (f · dt_nominal))), and the physics
// timestep actually used, 1 / (f · N): control periods then hold a whole number of physics steps
// exactly (at 200 Hz over 1 kHz nominal: N = 5, dt = 1 ms; at 150 Hz: N = 7, dt ≈ 0.952 ms).
int physics_steps_per_period(double control_frequency_hz, double nominal_timestep_s);

// One row of DIR/trajectory.csv: the state at the start of a control period, before its step.
struct TrajectorySample {
  double t_s = 0;
  Eigen::Vector3d hand_reference_m = Eigen::Vector3d::Zero(), hand_m = Eigen::Vector3d::Zero(),
                  com_m = Eigen::Vector3d::Zero();
  double e_hand_position_m = 0, e_hand_orientation_rad = 0, e_com_m = 0, e_posture_m = 0;
  qp::Status qp_status = qp::Status::Optimal;
  bool qp_failed = false, refactorized = false;
  int qp_iterations = 0;
  double qp_solve_us = 0, controller_us = 0;
};
// As above, and also hands back the time series (when trajectory is non-null).
RunSummary run_simulation(const RunConfig& config, const std::string& out_dir,
                          std::vector<TrajectorySample>* trajectory);
// The CSV text of a time series (header + one line per sample, shortest round-trip decimals).
std::string trajectory_csv(const std::vector<TrajectorySample>& samples);

}  // namespace frugal::experiment

#pragma once
// frugal::experiment — a scenario in closed loop with the simulation, its accuracy measures and
// effort measures. Scenarios: the paper's (left hand tracking a vertical square; Table I) and
// walking (walk.hpp; its own measures and thresholds).
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "control/controller.hpp"
#include "experiment/paper.hpp"   // Table I thresholds
#include "experiment/walk.hpp"
#include "sim/simulator.hpp"

namespace frugal::experiment {

struct SquareConfig {
  double side_m = 0.15;        // in the world y–z plane, starting at the hand's initial pose
  double lap_s = 4.0;          // one lap; each side a smooth rest-to-rest profile
  bool sharp = false;          // sharp-cornered variant: constant speed along each side
};

enum class Scenario { square, walk };
const char* to_string(Scenario s);  // "square", "walk"

struct RunConfig {
  std::string robot;           // robot description file; empty: the default humanoid
  Scenario scenario = Scenario::square;
  control::ControllerConfig controller;
  sim::Settings sim;
  SquareConfig square;         // used by the square
  WalkConfig walk;             // used by the walk
  double duration_s = 8.0;     // the walk: 0 runs its plan and settle time (walk_duration_s)
  std::optional<sim::Push> push;
  std::string record_qp_dir;   // when set, each period's QP is written there as NNNNNN.qp
};
// A scenario's defaults: the square's are RunConfig{}; the walk's have its controller
// (walk_controller_config()) and duration 0.
RunConfig default_run_config(Scenario scenario);
// A configuration problem is control::ConfigProblem: the key's JSON path ("controller.qp.max_iterations";
// "" for the whole document) and what is wrong, with the valid range and the value found.
using ConfigProblem = control::ConfigProblem;
// "SOURCE: FIELD: MESSAGE" (SOURCE: a file name; "invalid configuration" when empty), one line per
// problem after a count when there are several.
std::string describe_problems(const std::vector<ConfigProblem>& problems, const std::string& source = "");

// The defaults of the JSON's "scenario" (absent: the square), then its keys.
// Throws std::runtime_error listing every key of the wrong type or unknown (see describe_problems);
// ranges are validate()'s. The overload appends the problems instead and returns what it could read.
RunConfig run_config_from_json(const nlohmann::json& j);
RunConfig run_config_from_json(const nlohmann::json& j, std::vector<ConfigProblem>& problems);
// Reads a --config file: JSON (a number beyond ±1.8e308 is an error naming its line), every key known,
// every value of its type and within its range (config_problems). Throws std::runtime_error that
// starts with the file name and lists every problem of the file at once. A scenario given replaces
// the file's "scenario" (its defaults come first, the file's other keys override them).
RunConfig read_run_config(const std::string& path, std::optional<Scenario> scenario = std::nullopt);
nlohmann::json to_json(const RunConfig& c);
// The simulated time a configuration asks for: duration_s, or for a walk with duration 0 its own.
double run_duration_s(const RunConfig& c);

// Limits of a run (docs/configuration.md): simulated duration, physics steps in one run
// (duration × steps per second, which bounds its cost whatever the time step), and the push.
inline constexpr double kMaxDuration_s = 3600;
inline constexpr long kMaxPhysicsSteps = 10'000'000;
inline constexpr double kMaxPushForce_N = 1e9;

struct Stat { double mean = 0, max = 0, min = 0; };
// One accuracy measure of a run, judged against its threshold: max < threshold, or for a margin
// (lower_bound) min > threshold. A NaN statistic never meets it.
struct Measure {
  std::string key;             // JSON key, with its unit: "hand_position_m", "zmp_margin_m"
  Stat stat;
  double threshold = 0;
  bool lower_bound = false;
  bool met() const { return lower_bound ? stat.min > threshold : stat.max < threshold; }
};
// Where the constraints bind: the solver's active sets over a run's solved QPs (a failed QP counts
// in changes_max only): inequalities (rows or bounds at one side, beyond the equalities and fixed
// variables) and the active-set changes they cost. summary.json's "active_set".
struct ActiveSetStats {
  // Periods whose solved QP has an inequality in its active set; -1: not recorded (a summary written
  // before it existed).
  int periods_with_inequality = -1;
  double inequality_share = 0;       // share of the solved QPs with at least one active inequality
  double inequalities_mean = 0;      // active inequalities per QP
  int inequalities_max = 0;          // the most in one QP
  // Changes beyond the equalities per QP: the solver's iterations minus the equalities of its final
  // active set, exact for cold starts (each equality is added once); NaN for warm-started runs.
  double inequality_changes_mean = std::numeric_limits<double>::quiet_NaN();
  int inequality_changes_max = 0;
  // The most active-set changes (adds + drops, Info::iterations) of one solve, the equalities included
  // when it starts cold; -1: not recorded.
  int changes_max = -1;
};
// What a walk adds to its summary.
struct WalkOutcome {
  int steps_planned = 0, steps_completed = 0;  // completed: landed and carrying load by its step's end
  bool stopped_on_both_feet = false;           // at the end: not fallen, both feet loaded, CoM at rest
  double final_com_speed_mps = 0;
  int scuff_periods = 0;                       // periods in which a swing foot touched the floor
};
struct RunSummary {
  Scenario scenario = Scenario::square;
  bool fell = false;           // fell, or the simulation diverged (see diverged)
  double fall_time_s = -1;     // controller clock [s] at the physics step where it happened; -1 when standing
  // The simulation became invalid (MuJoCo's warnings after a step: a NaN/Inf/huge state that MuJoCo
  // resets silently, or a full contact buffer); counted as a fall, with MuJoCo's reason.
  bool diverged = false;
  std::string divergence;
  double duration_s = 0;
  double control_frequency_hz = 0, hand_gain = 0, noise = 0;
  int update_ratio = 1;
  std::uint64_t seed = 0;
  Stat hand_position_m, hand_orientation_rad, com_m, posture_m;  // the square's (Table I)
  // The scenario's accuracy measures with their thresholds (the square: the four above; the walk:
  // walk.hpp's). Empty in summaries made by hand: the square's fields are then the measures.
  std::vector<Measure> measures;
  // Not fallen, no QP failure, every measure met (the walk: and every step completed, stopped).
  bool meets_accuracy = false;
  ActiveSetStats active_set;
  std::optional<WalkOutcome> walk;
  double qp_solve_ms_per_s = 0, controller_ms_per_s = 0, qp_iterations_mean = 0;
  int qp_failures = 0;
  int control_periods = 0;
  // Added: wall time of the loop itself (controller, physics, measures; not setup, not file writing) [s].
  double wall_time_s = 0;
  // The state the run ends in (after its last period): CoM error against the CoM target [m] and CoM
  // speed [m/s]; whether a pushed robot came back to rest (study_push.hpp). NaN when not finite.
  double final_com_error_m = std::numeric_limits<double>::quiet_NaN();
  double final_com_speed_mps = std::numeric_limits<double>::quiet_NaN();
};
nlohmann::json to_json(const RunSummary& s);     // the summary.json layout of the README
RunSummary summary_from_json(const nlohmann::json& j);

// Runs the closed loop. When out_dir is non-empty writes out_dir/trajectory.csv and
// out_dir/summary.json (atomically). Throws for bad configuration; a fall is a result, not an error.
RunSummary run_simulation(const RunConfig& config, const std::string& out_dir = "");

// ---- additions to the interface above -----------------------------------------------------------

// Every value of the configuration outside its documented range (docs/configuration.md), each with
// the field's JSON path, the range and the value: the controller's own (control::config_problems,
// under "controller."), then the run's: physics step, friction, square side and lap, duration (at
// least one control period, at most kMaxDuration_s and kMaxPhysicsSteps), a control frequency above
// the physics rate, the push. Empty when run_simulation can run it.
std::vector<ConfigProblem> config_problems(const RunConfig& config);
// Throws std::invalid_argument listing config_problems() when there are any.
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
  int active_inequalities = 0;
};
// As above, and also hands back the square's time series (when trajectory is non-null; empty for
// another scenario).
RunSummary run_simulation(const RunConfig& config, const std::string& out_dir,
                          std::vector<TrajectorySample>* trajectory);
// The time series of a run, one row per control period, in the scenario's own rows.
struct RunTrace {
  std::vector<TrajectorySample> square;
  std::vector<WalkSample> walk;
  Eigen::VectorXd final_q;   // the simulated configuration after the last period (frugal convention)
};
RunSummary run_simulation(const RunConfig& config, const std::string& out_dir, RunTrace* trace);
// The CSV text of a time series (header + one line per sample, shortest round-trip decimals).
std::string trajectory_csv(const std::vector<TrajectorySample>& samples);

}  // namespace frugal::experiment

#pragma once
// The push study, beyond the paper: the largest impulse on the torso the robot survives, per horizontal
// direction of the world (+x forward, −x backward, +y left, −y right), for the reference and for the
// cheapest configuration, next to the capture-point bound of its support polygon (capture_point.hpp).
// Per configuration and direction, a force search (push_search.hpp: bracket by doubling, bisection,
// monotonicity checks) over runs of the configuration's scenario with a constant force F during T
// from a given start, each run lasting start + T + the recovery window; survived = no fall in it (QP
// failures are counted and reported apart, never folded into the outcome; a robot not back at rest at the
// end is not counted as survived, see push_survived). The searches run side by
// side, a round of runs at a time, through the study's run store (an interrupted study resumes); the
// runs at each limit and just above it are run again for their trajectories (the CoM figure).
// Writes DIR/push/{trials.csv, limits.csv, limits.dat, limits.gp, limits.png, com_*.dat, com.gp,
// com.png, <role>/<direction>_{limit,above}/ (simulate outputs), summary.json}. Method: docs/pushes.md.
// Scenarios (PushStudyOptions::scenario): the standing square, and the walk pushed mid-step: the push
// starts inside a single support (walk_push_start_s), each run is the whole walk (its plan and settle
// time), the bound comes from the stance sole's polygon and the CoM at the push's start, measured on the
// unpushed walk (measure_walking_geometry), and a run is survived when the robot completes every step and
// stops on both feet without falling (walk_survived). The force search, the store and the report are the
// square's.
#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "experiment/capture_point.hpp"
#include "experiment/push_search.hpp"
#include "experiment/study_common.hpp"
#include "experiment/study_headline.hpp"

namespace frugal::experiment {

struct PushDirection {
  std::string name;        // "+x", "-x", "+y", "-y"
  std::string label;       // "forward", "backward", "left", "right" (the robot faces +x)
  Eigen::Vector2d u;       // unit direction, world x–y
};
const std::vector<PushDirection>& push_directions();
// Throws std::invalid_argument listing the valid names.
const PushDirection& push_direction(const std::string& name);
// A push run's simulated duration: start + T + recovery [s].
double run_duration_s(const PushStudyOptions& p);
// The scenarios a push study runs: {"square", "walk"}.
const std::vector<std::string>& push_scenarios();
// Throws std::invalid_argument naming the bad field (scenario, times, resolution, directions, check fractions).
void validate(const PushStudyOptions& p);

// A push run is survived when the robot did not fall in it and is back at rest at its end: the capture
// point's distance from the CoM target, at most e_CoM + |ċ| / ω0 (RunSummary's final_*), within
// kRecoveredOffset_m. A robot still toppling slowly when the run ends (its capture point beyond the
// support polygon, its fall not yet detected) is therefore not counted as survived. Twice Table I's
// CoM threshold, because the unpushed scenario itself keeps the CoM only within that threshold.
inline constexpr double kRecoveredOffset_m = 2 * kComThreshold_m;
bool back_at_rest(const RunSummary& s, double omega0_per_s);
// The walk's rule: not fallen, every planned step completed, stopped on both feet.
bool walk_survived(const RunSummary& s);
// The square's rule, or for a walk's summary walk_survived.
bool push_survived(const RunSummary& s, double omega0_per_s);
// The middle of the single support of the walk's middle step (⌈steps / 2⌉), less half the push: a push
// that lies in single support when it fits in it [s].
double walk_push_start_s(const WalkConfig& walk, double push_duration_s);
// The walking robot at t (the unpushed walk run up to t): its CoM, the torso's CoM and the sole corners of
// the feet whose contacts are active then (at a push start in single support: the stance foot's).
StandingGeometry measure_walking_geometry(const RunConfig& walk, double t_s);
// Share of a run's control periods whose QP had an inequality in its active set; NaN when not recorded.
double active_inequality_share(const RunSummary& s);

// The capture-point bound of one direction (capture_point.hpp), for the study's push duration.
struct PushBound {
  double edge_distance_m = 0;           // the CoM's ground projection to the support polygon's edge
  double impulsive_Ns = 0;              // m ω0 d: an instantaneous push through the CoM
  double impulse_Ns = 0;                // F_max T for the push duration, through the CoM
  double impulse_at_push_height_Ns = 0; // the same at the torso's height (constant angular momentum)
};
PushBound push_bound(const StandingGeometry& g, const PushDirection& d, double duration_s);

// One configuration's search in one direction.
struct PushLimit {
  PushDirection direction;
  ForceSearch search;
  std::vector<RunRecord> runs;          // the search's runs, runs[i] for search.trials()[i]
  std::optional<RunRecord> at_limit;    // re-run with its trajectory: the largest force survived
  std::optional<RunRecord> above_limit; // and the smallest tried above it (fell)
  double limit_impulse_Ns() const;      // search.limit_N() × the push duration of the runs
};

struct PushCase {
  std::string role;                     // "reference", "cheapest"
  RunConfig config;                     // as given; the runs add the push and their own duration
  RunRecord unpushed;                   // the run without a push: not searched unless push_survived in it
  std::vector<PushLimit> limits;        // per direction, in the options' order; empty when not searched
  bool searched() const { return !limits.empty(); }
};

// When the cheapest configuration keeps less than most of the reference's limit impulse in some direction:
// the least change toward the reference that keeps it, along a path from the cheapest — the reference's
// solver settings (iteration limit, tolerances), then its update ratio down to 1 at its own frequency, then
// its control frequency up to the reference's at r = 1 (gains ∝ f² as the tuner's frequency lever scales
// them), every other field the cheapest's. A point passes when its unpushed
// run meets the accuracy budget and it survives one push per direction at kMostOfTheMargin × the reference's
// limit force (a necessary condition for keeping most of the margin). Bisection along the path (its last
// point first), assuming that a point further along resists at least as much; the chosen configuration is then
// searched in full as the case "robust" (its limits say whether it really keeps the margin), and its effort
// is re-measured sequentially against the reference, as the headline is.
struct RobustScreen {
  RunConfig config;
  bool meets_budget = false;            // the unpushed run of the study's duration
  std::string failure;                  // why not, when it does not
  std::vector<bool> survived;           // per direction
  std::vector<int> qp_failures;         // per direction, in that run
  bool all() const;
};
struct RobustChoice {
  std::vector<RunConfig> path;          // from the cheapest (excluded) toward the reference
  std::vector<RobustScreen> screened;   // in the order screened
  int chosen = -1;                      // index into screened; -1: none passed
  std::optional<HeadlineResult> effort; // the reference and the chosen configuration, sequential
};

struct PushResult {
  PushStudyOptions options;
  bool quick = false;
  StandingGeometry geometry;
  std::vector<PushDirection> directions;
  std::vector<PushBound> bounds;        // per direction
  std::vector<PushCase> cases;          // the reference first, then the cheapest when there is one
  std::string cheapest_source;          // where the cheapest configuration came from
  std::optional<RobustChoice> robust;   // tried when the cheapest keeps less than most of the margin
  int runs_total = 0, runs_executed = 0;   // runs of this invocation (stored ones are not executed again)
  double wall_time_s = 0;

  const PushCase* find(const std::string& role) const;
  // Per direction, the cheapest's (or the named case's) limit impulse over the reference's; NaN where
  // either is missing.
  std::vector<double> margin_ratios(const std::string& role = "cheapest") const;
  double smallest_margin_ratio(const std::string& role = "cheapest") const;    // NaN without that case
  // Every direction keeps at least kMostOfTheMargin of the reference's limit impulse.
  bool cheapest_keeps_most_of_the_margin() const;
  static constexpr double kMostOfTheMargin = 0.5;
};
nlohmann::json to_json(const PushResult& r);   // DIR/push/summary.json

// A push run of a case: its configuration with the push and the run duration start + T + recovery.
RunConfig push_run_config(const RunConfig& base, const PushStudyOptions& p, const PushDirection& d, double force_N);

// The searches for the given cases (role, configuration), with o.push's settings and o.robot's geometry.
PushResult measure_push(const StudyOptions& o, const std::vector<std::pair<std::string, RunConfig>>& cases);
void write_push(const StudyOptions& o, const PushResult& r);
// The reference and the given cheapest configuration; without one, find_cheapest_config's. A cheapest that
// keeps less than most of the margin is followed by the robust choice (RobustChoice).
PushResult run_push_study(const StudyOptions& o, std::optional<RunConfig> cheapest = std::nullopt);

}  // namespace frugal::experiment

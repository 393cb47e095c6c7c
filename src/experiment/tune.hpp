#pragma once
// `frugal tune`: the cheapest configuration of the controller that meets an accuracy budget
// (tune_budget.hpp), over a list of levers given as data (docs/tuning.md).
//
// Cost minimized: the whole controller's effort per second of motion (controller_ms_per_s: model
// terms, tasks, constraints, QP assembly and solve), because that is what the robot's computer pays;
// the QP's effort (qp_solve_ms_per_s) is reported beside it.
//
// A lever is one configuration field with a grid of values ordered from the reference's (grid[0])
// toward its cheap end, along which the cost falls and the accuracy degrades (both assumed
// monotone; the search checks the accuracy side and reports where it is not). The search:
//   1. the reference (every lever at grid[0]) must meet the budget, else nothing does (infeasible);
//   2. coordinate descent: lever after lever in the list's order, bisect from the current point toward
//      the cheap end for the farthest grid value that still meets the budget (k-section: -j probes per
//      round, run in parallel); the move is kept when its screened cost is lower than the current one by
//      min_gain at least (or at once for a lever whose cost falls by construction); passes repeat
//      until one changes nothing (max_passes);
//   3. local search over combinations (neighbor_rounds): from the best point, back each cost lever
//      off by a coarse step, or set a cost-neutral lever (a gain) to another value, then descend the
//      other levers again; a combination that ends cheaper is taken;
//   4. finalists (the search's best, the same without or with each lever of uncertain gain, then the
//      cheapest points where a bisection stopped) are re-measured sequentially, interleaved with the
//      reference, timing_repetitions times each (study_headline.hpp); a finalist that falls, has a
//      failed QP or misses the budget in any repetition is rejected and reported; the cheapest by median
//      whole-controller effort is the result.
// Screening runs are kept in DIR/runs (a re-run resumes); their timing comes from parallel runs and
// only ranks candidates.
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "experiment/study_common.hpp"
#include "experiment/study_headline.hpp"
#include "experiment/tune_budget.hpp"

namespace frugal::experiment {

struct Lever {
  std::string name;            // "update_ratio"
  std::string field;           // the run configuration's JSON path it sets: "controller.update_ratio"
  std::vector<double> grid;    // grid[0]: the reference's value; toward the end: cheaper, less accurate
  // A lever that does not lower the cost itself and matters by letting the others go further (a
  // gain; the state-triggered refresh, which spends refreshes where the state moves so that the
  // longest interval r can grow): not bisected, tried in the local search at each of its grid values,
  // each followed by a descent of the other levers.
  bool cost_neutral = false;
  // The cost falls along the grid by construction (fewer control periods, fewer factorizations): a
  // move that meets the budget is taken without timing it. Otherwise (warm start, a tolerance, an
  // iteration cap: they may pay or not) the move is taken when its screened effort is lower by
  // min_gain, and either way the configuration with and without it are both re-measured as finalists,
  // since parallel timing on a loaded machine cannot tell a few per cent.
  bool sure_gain = false;
  // Sets the lever's value on a configuration that holds the reference's values of the levers after
  // it (the levers are applied in the list's order on a copy of the reference).
  std::function<void(RunConfig& config, double value, const RunConfig& reference)> apply;
  // A point with this lever off grid[0] meets the budget only if it also survives the guard push
  // (TuneOptions::guard_push): a lever whose unpushed runs can meet the budget by luck, because the
  // constraints it may leave unsatisfied (the iteration cap's) happen not to bind without a push.
  bool guarded = false;
};

// The levers that exist today, for a reference configuration: control frequency with its gains
// (hand and extra frame-task gains ∝ f², the discrete PD's k·dt² kept), update ratio r, warm start,
// the solver's feasibility tolerance and max_iterations, the stale mass matrix, the iteration cap
// with the last iterate (guarded), the state-triggered refresh (cost-neutral: an alternative to a
// fixed r, with r then the longest interval) and the gain factor (cost-neutral). --quick makes the
// grids coarse.
std::vector<Lever> default_levers(const RunConfig& reference, bool quick, int max_update_ratio);
// A lever on any numeric or boolean field of the configuration, set through its JSON (the field's
// dotted path, e.g. "controller.qp.max_iterations"): one entry adds a lever.
Lever field_lever(std::string name, std::string field, std::vector<double> grid);

struct TuneOptions {
  StudyOptions study;          // out_dir, jobs, quick, duration_s, robot, base (its scenario), repetitions, run
  std::string dir;             // where the tuner writes (empty: study.out_dir)
  Budget budget;
  std::vector<Lever> levers;   // empty: default_levers
  double min_gain = 0.03;      // a move is kept when the screened cost falls by this fraction at least
  double min_margin = 0;       // each threshold met by this relative margin at least (0: just met)
  int max_passes = 3;          // coordinate-descent passes
  int neighbor_rounds = 2;     // local-search rounds (0: none)
  int finalists = 4;           // re-measured sequentially
  bool write_figure = true;    // the Pareto figure (gnuplot)
  // The push a point moving a guarded lever must survive (not fall, no failed QP; the walk: every step
  // and stopped on both feet), checked on the reference first; none: guarded levers are not searched.
  std::optional<sim::Push> guard_push;
};
// The scenario's guard push: about half of the reference's measured limit in that direction
// (docs/pushes.md), where the QPs' inequalities bind: the square 100 N × 0.2 s to the left from t = 1 s,
// the walk 40 N × 0.2 s to the right mid-step (walk_push_start_s).
sim::Push default_guard_push(const StudyOptions& study);
// The options `frugal tune` and `study all` use: --quick shortens the search (one pass, no local
// search, two finalists); the same code path.
TuneOptions tune_options(const StudyOptions& study, Budget budget);

// One evaluated configuration of the search.
struct TunePoint {
  std::vector<int> at;         // grid index per lever
  RunConfig config;
  RunSummary run;
  Judgement judgement;
  std::string phase;           // "reference", "pass 1: update_ratio", …
  std::optional<RunSummary> guard;   // the guard push's run (a point moving a guarded lever)
  bool meets(double min_margin) const { return judgement.meets && judgement.worst_margin >= min_margin; }
  double cost() const { return run.controller_ms_per_s; }
};

// An accepted move of the search: each lever's contribution along the path from the reference.
struct TuneStep {
  std::string lever, phase;
  double from = 0, to = 0;     // lever values
  int point = -1;              // the point reached
};

struct TuneResult {
  Budget budget;
  std::vector<Lever> levers;
  std::vector<TunePoint> points;          // in evaluation order; points[0] is the reference
  std::vector<TuneStep> path;
  std::vector<std::string> notes;         // non-monotone levers, moves without measurable gain
  int best = -1;                          // the search's cheapest point meeting the budget; -1: infeasible
  std::vector<int> finalists;             // points re-measured
  HeadlineResult headline;                // the sequential re-measurement (reference + finalists)
  bool quick = false;
  double wall_s = 0;
  double load_before = 0, load_after = 0; // 1-minute load average of the machine

  bool feasible() const { return best >= 0; }
  const TimedConfig* cheapest() const { return headline.cheapest(); }
};
nlohmann::json to_json(const TuneResult& r);   // DIR/summary.json

// What the search measured of one lever (the report's lever table): over the screened points that
// moved it off its reference value, the farthest grid value that met the budget (and the point, the
// cheapest there), the nearest value beyond it that missed (and why), and its move on the search path.
struct LeverSummary {
  std::size_t lever = 0;
  int screened = 0;             // points with the lever off grid[0]
  int farthest_met = -1;        // grid index; -1: no point off grid[0] met the budget
  int farthest_met_point = -1;  // the cheapest point meeting the budget at that index
  int first_miss_point = -1;    // a point at the least index beyond farthest_met that missed the budget
  int path_step = -1;           // index into TuneResult::path; -1: the lever did not move on it
  double cheapest_value = 0;    // the value in the headline's cheapest configuration's point (grid[0] if none)
};
std::vector<LeverSummary> lever_summaries(const TuneResult& r);

// The search and the re-measurement; throws std::invalid_argument for bad options. Writes nothing.
TuneResult tune(const TuneOptions& options);
// DIR/{tuned.json, summary.json, candidates.csv, pareto.{dat,gp,png}} and DIR's headline files.
void write_tune(const TuneOptions& options, const TuneResult& r);
TuneResult run_tune(const TuneOptions& options);

}  // namespace frugal::experiment

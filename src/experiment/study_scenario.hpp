#pragma once
// What a study asks of a scenario (the standing square or the walk), so that noise, ratio, frequency,
// the cheapest search and the headline run on either with the same machinery:
//   - its accuracy measures with their thresholds (the square: Table I; the walk: walk.hpp's), read
//     from a run's summary;
//   - its tracked task: the frame task whose gain k the frequency study searches per frequency and whose
//     position and orientation maxima the 5 % rule of the ratio study compares (the square: the left
//     hand, frame task 0; the walk: the swing feet, the frame tasks on left_foot and right_foot);
//   - the gain to start from at each control frequency.
#include <cstddef>
#include <string>
#include <vector>

#include "control/controller_config.hpp"
#include "experiment/run.hpp"
#include "experiment/study_options.hpp"

namespace frugal::experiment {

// One accuracy measure of a scenario, so that a study loops over them instead of naming each.
struct AccuracyMeasure {
  const char* name;         // RunSummary::measures key, JSON / CSV stem with its unit: "hand_position_m"
  const char* label;        // axis label with its unit
  const char* short_name;   // in figure keys
  double threshold;         // the scenario's (Table I; walk.hpp)
  bool lower_bound = false; // a margin: met when its minimum is above the threshold
  // The CSV stem without the unit ("hand_position") and the unit ("m"), from name.
  std::string stem() const;
  std::string unit() const;
  // The statistic that decides it: "max", or "min" for a margin.
  const char* worst_name() const { return lower_bound ? "min" : "max"; }
};

struct StudyScenario {
  Scenario scenario = Scenario::square;
  const char* name = "square";             // "square", "walk": --scenario, directory and JSON key
  const char* title = "";                  // "the standing square", "the walk"
  const char* thresholds_name = "";        // "Table I", "the walking thresholds"
  std::vector<AccuracyMeasure> measures;
  std::size_t tracked_position = 0, tracked_orientation = 1;  // indices into measures
  const char* tracked_task = "";           // "left hand", "swing foot"
  double standard_gain = 0;                // the tracked task's gain at 200 Hz [1/s²]
  // The gain the frequency study centres its search on at f: the square, Table III's row (k ∝ f²
  // between rows); the walk, its standard gain capped by the square's k at f (the stiffest gain Table III
  // found well-behaved for that control period).
  double gain_center(double f_hz) const;
};
// Throws std::invalid_argument for an unknown name, listing "square, walk".
Scenario parse_scenario(const std::string& name);
const StudyScenario& study_scenario(Scenario s);

// The tracked task's gain in a controller configuration, and setting it (the walk: both feet).
double tracked_gain(Scenario s, const control::ControllerConfig& c);
void set_tracked_gain(Scenario s, control::ControllerConfig& c, double k);

// The options of a study of scenario s built from o: o.base when it is already of s, else s's defaults
// (default_run_config) with o.base's robot and physics; for the walk, unless keep_duration, its runs last
// its plan and settle time (walk_duration_s), with --quick a 2-step plan (kQuickWalkSteps) with short
// double supports and settle; its pushes (o.push) start mid-step, at walk_push_start_s (study_push.hpp).
StudyOptions scenario_options(const StudyOptions& o, Scenario s, bool keep_duration = false);
inline constexpr int kQuickWalkSteps = 2;

// A measure's statistic in a run's summary: from summary.measures by key, else (a square summary made
// by hand) the square's own fields; NaN when absent.
Stat stat_of(const RunSummary& s, const AccuracyMeasure& m);
// The deciding value (max, or min for a margin) and whether it meets the threshold (NaN never does).
double worst_of(const RunSummary& s, const AccuracyMeasure& m);
bool meets(double worst, const AccuracyMeasure& m);

}  // namespace frugal::experiment

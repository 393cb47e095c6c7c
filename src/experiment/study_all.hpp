#pragma once
// `frugal study all`: every study of the square in turn — noise, ratio, frequency, the cheapest search,
// the sequential headline of its candidates, the square and the pushes of the headline's cheapest case —,
// then the walk's noise, ratio and frequency studies (DIR/walk/), then DIR/summary.json and DIR/report.md
// (a section per scenario).
#include <ctime>
#include <nlohmann/json.hpp>
#include <optional>

#include "experiment/balance_margin.hpp"
#include "experiment/machine.hpp"
#include "experiment/study_cheapest.hpp"
#include "experiment/study_frequency.hpp"
#include "experiment/study_gait.hpp"
#include "experiment/study_headline.hpp"
#include "experiment/study_noise.hpp"
#include "experiment/study_push.hpp"
#include "experiment/study_ratio.hpp"
#include "experiment/study_scenario.hpp"
#include "experiment/study_square.hpp"

namespace frugal::experiment {

// The studies of a scenario other than the square, in DIR/<scenario>/: noise, ratio, frequency, the
// tuner's cheapest configuration for the scenario's thresholds with its sequential headline
// (DIR/<scenario>/{cheapest, headline}/), and for the walk the gait figures and the mid-step pushes of
// the reference and of that cheapest configuration.
struct ScenarioStudies {
  StudyOptions options;       // scenario_options(…): its base configuration and run duration
  NoiseResult noise;
  RatioResult ratio;
  FrequencyResult frequency;
  CheapestResult cheapest;    // the tuner (scenario_cheapest_options); its headline is the re-measurement
  std::optional<GaitResult> gait;   // the walk's figures (the real loop only: they need its trajectories)
  std::optional<PushResult> push;   // the walk: mid-step pushes of its reference and cheapest configuration
  double wall_time_s = 0;

  const HeadlineResult& headline() const { return cheapest.headline; }
  // The headline's cheapest case meets the scenario's thresholds, and so does the reference.
  bool meets_accuracy() const;
};
inline constexpr int kScenarioSeeds = 3;
// The options of scenario s's studies within `study all`: scenario_options with at most
// kScenarioSeeds seeds per noise level (a walk run is longer than a square's).
StudyOptions scenario_study_options(const StudyOptions& o, Scenario s);
ScenarioStudies run_scenario_studies(const StudyOptions& o, Scenario s);
nlohmann::json to_json(const ScenarioStudies& r);

struct AllResult {
  StudyOptions options;
  NoiseResult noise;
  RatioResult ratio;
  FrequencyResult frequency;
  CheapestResult cheapest;
  HeadlineResult headline;
  BalanceMargin balance;   // the reference's margin on this robot, and the margin configuration's
  SquareResult square;
  PushResult push;
  std::optional<ScenarioStudies> walk;   // when options.all_walk
  double wall_time_s = 0;
  std::time_t finished = 0;
  MachineInfo machine;

  // The headline's cheapest case meets Table I, and so does the reference.
  bool meets_accuracy() const;
};
nlohmann::json to_json(const AllResult& r);   // DIR/summary.json

AllResult run_all_studies(const StudyOptions& o);   // also writes DIR/report.md

}  // namespace frugal::experiment

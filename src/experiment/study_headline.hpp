#pragma once
// The headline: the effort of the reference (the standard controller on the solver's cold path) and
// of candidate configurations, re-measured sequentially (one job) with interleaved repetitions so that
// every configuration sees the same machine state on average; never taken from a store. Each
// configuration is judged against an accuracy budget in every repetition (tune_budget.hpp); the
// cheapest is the candidate with the least median whole-controller effort that meets it in all.
// Writes DIR/headline/{headline.csv, summary.json}.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "experiment/study_common.hpp"
#include "experiment/tune_budget.hpp"

namespace frugal::experiment {

// Median and range of a noisy figure over repetitions (NaN when empty).
struct Spread {
  double median = 0, min = 0, max = 0;
};
Spread spread_of(const std::vector<double>& values);
nlohmann::json to_json(const Spread& s);

// One configuration's repetitions.
struct TimedConfig {
  std::string role;                   // "reference", "candidate 1", …
  RunConfig config;
  std::vector<RunSummary> repetitions;
  // Against the budget: the repetition with the least worst margin (so failure if any repetition failed)
  // and the least margin to each threshold over the repetitions.
  Judgement judgement;
  std::vector<double> margins;

  bool meets_accuracy() const;        // the budget, in every repetition
  std::vector<double> qp_ms_per_s() const, controller_ms_per_s() const;   // per repetition
  double qp_median() const, controller_median() const;
  Spread qp() const, controller() const;
};
// As RunRecord's (of the first repetition), with the medians and ranges, the repetitions, the role
// and the margins to the budget's thresholds.
nlohmann::json to_json(const TimedConfig& t, const Budget& budget);

struct HeadlineResult {
  int repetitions = 0;
  Budget budget;
  TimedConfig reference;
  std::vector<TimedConfig> candidates;
  int best = -1;                      // the candidate with the least median controller effort meeting the budget; -1: none

  const TimedConfig* cheapest() const { return best < 0 ? nullptr : &candidates[static_cast<std::size_t>(best)]; }
  double effort_reduction() const;             // reference / cheapest median QP effort; NaN without a cheapest
  double controller_effort_reduction() const;  // the same for the whole controller
  // Reference / cheapest per repetition (the two runs of one repetition are adjacent in time):
  // median and range of the ratio.
  Spread qp_ratio() const, controller_ratio() const;
  std::string method() const;
};
nlohmann::json to_json(const HeadlineResult& r);   // DIR/headline/summary.json

// The scenario's own thresholds (o.base.scenario) unless a budget is given.
HeadlineResult measure_headline(const StudyOptions& o, const std::vector<RunConfig>& candidates);
HeadlineResult measure_headline(const StudyOptions& o, const std::vector<RunConfig>& candidates, const Budget& budget);
void write_headline(const StudyOptions& o, const HeadlineResult& r);
HeadlineResult run_headline(const StudyOptions& o, const std::vector<RunConfig>& candidates);
// The tuner's (study_cheapest.hpp: run, or composed from its store; the headline is its re-measurement).
HeadlineResult run_headline(const StudyOptions& o);

}  // namespace frugal::experiment

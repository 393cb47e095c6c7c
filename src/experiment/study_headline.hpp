#pragma once
// The headline: the QP effort of the reference (the standard controller on the solver's cold path)
// and of candidate configurations, re-measured sequentially (one job) with interleaved repetitions
// so that every configuration sees the same machine state on average; never taken from a store.
// Writes DIR/headline/{headline.csv, summary.json}.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "experiment/study_common.hpp"

namespace frugal::experiment {

// One configuration's repetitions.
struct TimedConfig {
  std::string role;                   // "reference", "candidate 1", …
  RunConfig config;
  std::vector<RunSummary> repetitions;

  bool meets_accuracy() const;        // in every repetition
  std::vector<double> qp_ms_per_s() const, controller_ms_per_s() const;   // per repetition
  double qp_median() const, controller_median() const;
};
// As RunRecord's (of the first repetition), with the medians, the repetitions and the role.
nlohmann::json to_json(const TimedConfig& t);

struct HeadlineResult {
  int repetitions = 0;
  TimedConfig reference;
  std::vector<TimedConfig> candidates;
  int best = -1;                      // the candidate with the least median QP effort meeting Table I; -1: none

  const TimedConfig* cheapest() const { return best < 0 ? nullptr : &candidates[static_cast<std::size_t>(best)]; }
  double effort_reduction() const;    // reference / cheapest median QP effort; NaN without a cheapest
  std::string method() const;
};
nlohmann::json to_json(const HeadlineResult& r);   // DIR/headline/summary.json

HeadlineResult measure_headline(const StudyOptions& o, const std::vector<RunConfig>& candidates);
void write_headline(const StudyOptions& o, const HeadlineResult& r);
HeadlineResult run_headline(const StudyOptions& o, const std::vector<RunConfig>& candidates);
// With the candidates of the cheapest search (run first, or composed from its store).
HeadlineResult run_headline(const StudyOptions& o);

}  // namespace frugal::experiment

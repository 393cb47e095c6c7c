#pragma once
// The update-ratio study (paper Fig. 4): the tracked task's errors (the square: the hand; the walk: the
// swing foot) and the QP effort against the ratio r of periods between two refreshes of G and C, at
// 200 Hz and the scenario's standard gain, and the highest r by the 5 % rule.
// Writes DIR/ratio/{ratio.csv, ratio.dat, ratio.gp, ratio.png, summary.json}.
#include <nlohmann/json.hpp>
#include <optional>
#include <vector>

#include "experiment/study_common.hpp"
#include "experiment/study_rules.hpp"

namespace frugal::experiment {

struct RatioResult {
  Scenario scenario = Scenario::square;
  RunConfig reference;                // r = 1 of the sweep
  double duration_s = 0;
  std::vector<RunRecord> runs;        // r ascending
  RatioChoice choice;                 // the 5 % rule
  std::optional<RunRecord> at_r1, at_choice;

  std::vector<int> ratios() const;
  std::vector<int> fallen_ratios() const;
  // QP effort at r = 1 over that at the rule's r (parallel runs: indicative); NaN when either is missing.
  double effort_reduction() const;
};
nlohmann::json to_json(const RatioResult& r);   // DIR/ratio/summary.json

// The study's runs: r = 1 … max_update_ratio (1, 2, 4 when quick; the walk: 1–6, then 8, 10, 12, 16, …).
std::vector<RunConfig> ratio_configs(const StudyOptions& o);
// The result from the finished runs of ratio_configs, in that order.
RatioResult compose_ratio(const StudyOptions& o, const std::vector<RunRecord>& runs);
RatioResult measure_ratio(const StudyOptions& o);
void write_ratio(const StudyOptions& o, const RatioResult& r);
RatioResult run_ratio_study(const StudyOptions& o);

}  // namespace frugal::experiment

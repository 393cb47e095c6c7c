#pragma once
// An accuracy budget: one threshold per accuracy measure of a scenario, and the judgement of a run
// against it. The defaults are the scenario's own thresholds (the square: Table I; the walk: walk.hpp,
// docs/walking.md); a JSON file overrides some of them (docs/tuning.md):
//   {"hand_position_m": 2e-3, "com_m": 5e-3}                  thresholds per measure, others kept
//   {"scenario": "square", "thresholds": {"posture_m": null}} the same, nested; null drops a measure
// A run meets the budget when it did not fall, had no failed QP, (the walk) completed every step and
// stopped on both feet, and every budget measure is within its threshold.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "experiment/run.hpp"

namespace frugal::experiment {

struct BudgetThreshold {
  std::string measure;        // RunSummary::measures key, with its unit: "hand_position_m"
  double threshold = 0;
  bool lower_bound = false;   // a margin (the walk's zmp_margin_m): its minimum must stay above
};

struct Budget {
  Scenario scenario = Scenario::square;
  std::vector<BudgetThreshold> thresholds;
  std::string source = "default";   // "default" (the scenario's own) or the file it was read from
};

// The scenario's own thresholds, in the order of its summary's measures.
Budget default_budget(Scenario scenario);
// Reads a budget file over the scenario's defaults. Throws std::runtime_error starting with the file
// name for bad JSON, an unknown key or measure (listing the valid measures), a threshold that is not a
// finite number (or a negative one for a maximum), a "scenario" other than the given one, or a budget
// left with no measure.
Budget read_budget(const std::string& path, Scenario scenario);
Budget budget_from_json(const nlohmann::json& j, Scenario scenario, const std::string& source);
nlohmann::json to_json(const Budget& b);

// A run against a budget. margin: the relative distance to each threshold, positive inside it,
// (threshold − max) / threshold for a maximum, (min − threshold) / |threshold| for a margin; NaN (a
// missing or NaN statistic) counts as −∞. The binding threshold is the one with the least margin.
struct Judgement {
  bool meets = false;
  std::string failure;              // why not, e.g. "fell at 3.2 s", "2 failed QPs", "com_m 0.012 >= 0.01"
  std::vector<double> margins;      // per budget threshold, in the budget's order
  double worst_margin = 0;          // min of margins (−inf when a statistic is missing)
  int binding = -1;                 // index of the least margin
};
Judgement judge(const Budget& budget, const RunSummary& run);

}  // namespace frugal::experiment

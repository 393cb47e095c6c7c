#pragma once
// The search of the tracked task's gain at r = 1 (the square: the hand; the walk: the swing feet;
// study_scenario.hpp), shared by the frequency study and the cheapest search, done as the paper did
// by hand: a coarse grid of factors of 2 around a center (extended while the best sits on an edge),
// then refinements by √2 and ⁴√2. Objective: tracking_cost (the larger tracked maximum relative to its
// threshold). Each refinement is a round of independent runs.
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "experiment/study_common.hpp"

namespace frugal::experiment {

struct GainSearch {
  double f_hz = 0, k_center = 0;
  std::map<double, RunRecord> tried;   // k -> its run at r = 1
  double k_best = 0, cost_best = std::numeric_limits<double>::infinity();

  // Whether the best gain's run meets all the scenario's thresholds.
  bool best_meets_accuracy() const;
};

// One search per frequency, all advancing together.
std::vector<GainSearch> search_gains(const StudyOptions& o, const RunStore& store, const std::vector<double>& freqs,
                                     const std::vector<double>& centers, const std::string& label);

}  // namespace frugal::experiment

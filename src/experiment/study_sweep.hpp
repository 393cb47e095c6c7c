#pragma once
// Update-ratio sweeps at fixed (f, k, warm start), shared by the frequency study and the cheapest
// search: r = 1, 2, … in chunks, every sweep of a call advancing together (so the pool stays busy),
// each stopping a few points after its rule first fails. The points run depend on the runs before
// them, so a sweep is a sequence of rounds of independent runs.
#include <optional>
#include <string>
#include <vector>

#include "experiment/study_common.hpp"
#include "experiment/study_rules.hpp"

namespace frugal::experiment {

enum class SweepRule {
  FivePercent,  // stop past the first r whose hand maxima exceed those at r = 1 by 5 % (Table III's rule)
  TableI,       // stop past the first r that misses a Table I threshold
};
struct SweepSpec {
  RunConfig base;    // update_ratio is overwritten
  int r_max = 40;
};
struct SweepResult {
  RunConfig base;
  std::vector<RunRecord> runs;        // r ascending from 1
  RatioChoice choice;                 // by the 5 % rule
  int highest_meeting_r = 0;          // highest r with every r' ≤ r meeting Table I (0: none)

  int swept_r_max() const { return runs.empty() ? 0 : runs.back().config.controller.update_ratio; }
  // The run at the 5 % rule's r, if any.
  std::optional<RunRecord> at_choice() const;
};

std::vector<SweepResult> sweep_ratios(const StudyOptions& o, const RunStore& store, const std::vector<SweepSpec>& specs,
                                      SweepRule rule, const std::string& label);

}  // namespace frugal::experiment

#pragma once
// The studies' decision rules, pure functions of run summaries (unit-tested on known inputs).
#include <vector>

#include "experiment/run.hpp"

namespace frugal::experiment {

// One point of an update-ratio sweep at fixed f and k: the maxima of the scenario's tracked task
// (study_scenario.hpp: the square's left hand, the walk's swing foot).
struct RatioPoint {
  int r = 1;
  double position_max_m = 0, orientation_max_rad = 0;
  bool valid = true;            // false when the robot fell or a QP failed: such a run never qualifies
};
RatioPoint ratio_point(const RunSummary& s);

struct RatioChoice {
  // The answer: the highest r such that every swept r' ≤ r stays within the tolerance (the paper's
  // "up to r = 22 … no visible effects"); an isolated good r after a violation does not count, since
  // it is luck of the square's phase, not a safe operating point. 0 when r = 1 itself is invalid/missing.
  int r = 0;
  int highest_r = 0;            // the highest r within the tolerance anywhere in the sweep (reported)
  int first_violation = 0;      // the smallest swept r outside the tolerance; 0 when none
  double limit_position_m = 0, limit_orientation_rad = 0;  // (1 + tolerance) × the r = 1 maxima
};
// Points may come in any order; r = 1 must be among them (else r = 0). Duplicated r: throws.
RatioChoice choose_update_ratio(std::vector<RatioPoint> points, double tolerance = 0.05);
// Whether a point is within the limits of a choice (false when the choice has no valid r = 1).
bool within(const RatioPoint& p, const RatioChoice& choice);

// Levels ascending; pass[i] says whether level i met the criterion in every seed. Returns the largest
// level such that it and every smaller level pass; NaN when the smallest level fails.
double largest_passing_level(const std::vector<double>& levels, const std::vector<bool>& pass);

// Gain-search objective: the larger of the tracked task's position and orientation maxima, each relative
// to its threshold (the square: Table I's hand thresholds); +inf when the robot fell or a QP failed.
double tracking_cost(const RunSummary& s);

// Rounds to 3 significant digits (clean, reproducible gains in keys and tables).
double round_sig3(double x);

}  // namespace frugal::experiment

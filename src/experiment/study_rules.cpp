#include "experiment/study_rules.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "experiment/study_scenario.hpp"

namespace frugal::experiment {

RatioPoint ratio_point(const RunSummary& s) {
  const StudyScenario& sc = study_scenario(s.scenario);
  return RatioPoint{s.update_ratio, worst_of(s, sc.measures[sc.tracked_position]),
                    worst_of(s, sc.measures[sc.tracked_orientation]), !s.fell && s.qp_failures == 0};
}

bool within(const RatioPoint& p, const RatioChoice& c) {
  return c.limit_position_m > 0 && p.valid && p.position_max_m <= c.limit_position_m &&
         p.orientation_max_rad <= c.limit_orientation_rad;
}

RatioChoice choose_update_ratio(std::vector<RatioPoint> points, double tolerance) {
  if (!(tolerance >= 0)) throw std::invalid_argument("choose_update_ratio: tolerance must be >= 0");
  std::sort(points.begin(), points.end(), [](const RatioPoint& a, const RatioPoint& b) { return a.r < b.r; });
  for (std::size_t i = 1; i < points.size(); ++i)
    if (points[i].r == points[i - 1].r)
      throw std::invalid_argument(fmt::format("choose_update_ratio: r = {} appears twice", points[i].r));
  RatioChoice c;
  if (points.empty() || points.front().r != 1 || !points.front().valid) return c;
  c.limit_position_m = (1 + tolerance) * points.front().position_max_m;
  c.limit_orientation_rad = (1 + tolerance) * points.front().orientation_max_rad;
  bool violated = false;
  for (const auto& p : points) {
    const bool ok = p.valid && p.position_max_m <= c.limit_position_m &&
                    p.orientation_max_rad <= c.limit_orientation_rad;
    if (ok) {
      c.highest_r = p.r;
      if (!violated) c.r = p.r;
    } else if (!violated) {
      violated = true;
      c.first_violation = p.r;
    }
  }
  return c;
}

double largest_passing_level(const std::vector<double>& levels, const std::vector<bool>& pass) {
  if (levels.size() != pass.size()) throw std::invalid_argument("largest_passing_level: sizes differ");
  for (std::size_t i = 1; i < levels.size(); ++i)
    if (!(levels[i] > levels[i - 1])) throw std::invalid_argument("largest_passing_level: levels must be ascending");
  double best = std::numeric_limits<double>::quiet_NaN();
  for (std::size_t i = 0; i < levels.size(); ++i) {
    if (!pass[i]) break;
    best = levels[i];
  }
  return best;
}

double tracking_cost(const RunSummary& s) {
  if (s.fell || s.qp_failures > 0) return std::numeric_limits<double>::infinity();
  const StudyScenario& sc = study_scenario(s.scenario);
  const AccuracyMeasure &p = sc.measures[sc.tracked_position], &o = sc.measures[sc.tracked_orientation];
  const double c = std::max(worst_of(s, p) / p.threshold, worst_of(s, o) / o.threshold);
  return std::isfinite(c) ? c : std::numeric_limits<double>::infinity();
}

double round_sig3(double x) {
  if (!(x > 0) || !std::isfinite(x)) return x;
  const double scale = std::pow(10.0, std::floor(std::log10(x)) - 2);
  return std::round(x / scale) * scale;
}

}  // namespace frugal::experiment

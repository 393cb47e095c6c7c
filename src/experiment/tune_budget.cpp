#include "experiment/tune_budget.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "experiment/io.hpp"
#include "experiment/study_common.hpp"
#include "experiment/study_scenario.hpp"

namespace frugal::experiment {

using nlohmann::json;

namespace {

// The measures of a summary: its own, or for one made by hand (tests' fakes) the square's four fields.
std::vector<Measure> summary_measures(const RunSummary& s) {
  if (!s.measures.empty()) return s.measures;
  std::vector<Measure> out;
  for (const auto& m : accuracy_measures()) out.push_back({m.name, stat_of(s, m), m.threshold, m.lower_bound});
  return out;
}

std::string valid_names(const Budget& b) {
  std::string s;
  for (const auto& t : b.thresholds) s += (s.empty() ? "" : ", ") + t.measure;
  return s;
}

}  // namespace

Budget default_budget(Scenario scenario) {
  Budget b;
  b.scenario = scenario;
  if (scenario == Scenario::square) {
    for (const auto& m : accuracy_measures()) b.thresholds.push_back({m.name, m.threshold, false});
  } else {
    b.thresholds = {{"com_m", kWalkComThreshold_m, false},
                    {"swing_position_m", kWalkSwingPositionThreshold_m, false},
                    {"swing_orientation_rad", kWalkSwingOrientationThreshold_rad, false},
                    {"landing_m", kWalkLandingThreshold_m, false},
                    {"slip_m", kWalkSlipThreshold_m, false},
                    {"zmp_margin_m", kWalkZmpMarginThreshold_m, true}};
  }
  return b;
}

Budget budget_from_json(const json& j, Scenario scenario, const std::string& source) {
  Budget b = default_budget(scenario);
  b.source = source;
  const std::string valid = valid_names(b);
  const auto fail = [&](const std::string& what) { throw std::runtime_error(source + ": " + what); };
  if (!j.is_object()) fail("expected a JSON object of thresholds per measure (" + valid + ")");
  const json* thresholds = &j;
  if (j.contains("thresholds")) {
    for (auto it = j.begin(); it != j.end(); ++it)
      if (it.key() != "thresholds" && it.key() != "scenario")
        fail(fmt::format("unknown key '{}' beside \"thresholds\" (valid: scenario, thresholds)", it.key()));
    if (j.contains("scenario")) {
      if (!j.at("scenario").is_string() || j.at("scenario").get<std::string>() != to_string(scenario))
        fail(fmt::format("scenario: {} does not match the tuned scenario '{}'", j.at("scenario").dump(),
                         to_string(scenario)));
    }
    thresholds = &j.at("thresholds");
    if (!thresholds->is_object()) fail("thresholds: expected an object of thresholds per measure (" + valid + ")");
  }
  std::vector<std::string> problems;
  std::vector<std::string> dropped;
  for (auto it = thresholds->begin(); it != thresholds->end(); ++it) {
    const auto t = std::find_if(b.thresholds.begin(), b.thresholds.end(),
                                [&](const BudgetThreshold& x) { return x.measure == it.key(); });
    if (t == b.thresholds.end()) {
      problems.push_back(fmt::format("unknown measure '{}' for the {} (valid: {})", it.key(), to_string(scenario), valid));
      continue;
    }
    if (it->is_null()) {
      dropped.push_back(it.key());
      continue;
    }
    const double x = it->is_number() ? it->get<double>() : std::nan("");
    if (!it->is_number() || !std::isfinite(x))
      problems.push_back(fmt::format("{}: expected a finite number (or null to drop it), got {}", it.key(), it->dump()));
    else if (!t->lower_bound && !(x > 0))
      problems.push_back(fmt::format("{}: a maximum's threshold must be > 0, got {}", it.key(), x));
    else
      t->threshold = x;
  }
  if (!problems.empty()) {
    std::string msg = problems.size() == 1 ? problems[0] : fmt::format("{} problems:", problems.size());
    if (problems.size() > 1)
      for (const auto& p : problems) msg += "\n  " + p;
    fail(msg);
  }
  b.thresholds.erase(std::remove_if(b.thresholds.begin(), b.thresholds.end(),
                                    [&](const BudgetThreshold& t) {
                                      return std::find(dropped.begin(), dropped.end(), t.measure) != dropped.end();
                                    }),
                     b.thresholds.end());
  if (b.thresholds.empty()) fail("every measure was dropped: a budget needs at least one threshold");
  return b;
}

Budget read_budget(const std::string& path, Scenario scenario) {
  json j;
  try {
    j = json::parse(read_file(path));
  } catch (const json::exception& e) {
    throw std::runtime_error(path + ": not valid JSON: " + e.what());
  }
  return budget_from_json(j, scenario, path);
}

json to_json(const Budget& b) {
  json t = json::object();
  for (const auto& x : b.thresholds) t[x.measure] = x.threshold;
  json lower = json::array();
  for (const auto& x : b.thresholds)
    if (x.lower_bound) lower.push_back(x.measure);
  return {{"scenario", to_string(b.scenario)}, {"source", b.source}, {"thresholds", t}, {"lower_bounds", lower}};
}

Judgement judge(const Budget& budget, const RunSummary& run) {
  Judgement j;
  const std::vector<Measure> measures = summary_measures(run);
  j.worst_margin = std::numeric_limits<double>::infinity();
  std::string over;
  for (std::size_t i = 0; i < budget.thresholds.size(); ++i) {
    const BudgetThreshold& t = budget.thresholds[i];
    const auto m = std::find_if(measures.begin(), measures.end(), [&](const Measure& x) { return x.key == t.measure; });
    double margin = -std::numeric_limits<double>::infinity();
    if (m != measures.end()) {
      const double v = t.lower_bound ? m->stat.min : m->stat.max;
      const double rel = t.lower_bound ? (v - t.threshold) / std::abs(t.threshold == 0 ? 1.0 : t.threshold)
                                       : (t.threshold - v) / t.threshold;
      if (std::isfinite(rel)) margin = rel;
      if (!(margin > 0) && over.empty())
        over = fmt::format("{} {:.3g} {} {:.3g}", t.measure, v, t.lower_bound ? "<=" : ">=", t.threshold);
    } else if (over.empty()) {
      over = t.measure + " not reported";
    }
    j.margins.push_back(margin);
    if (j.binding < 0 || margin < j.worst_margin) {
      j.worst_margin = margin;
      j.binding = static_cast<int>(i);
    }
  }
  if (run.fell) j.failure = run.diverged ? "diverged: " + run.divergence : fmt::format("fell at {:.2f} s", run.fall_time_s);
  else if (run.qp_failures > 0) j.failure = fmt::format("{} failed QP{}", run.qp_failures, run.qp_failures == 1 ? "" : "s");
  else if (run.walk && run.walk->steps_completed < run.walk->steps_planned)
    j.failure = fmt::format("{} of {} steps completed", run.walk->steps_completed, run.walk->steps_planned);
  else if (run.walk && !run.walk->stopped_on_both_feet) j.failure = "did not stop on both feet";
  else if (!over.empty()) j.failure = over;
  j.meets = j.failure.empty();
  return j;
}

}  // namespace frugal::experiment

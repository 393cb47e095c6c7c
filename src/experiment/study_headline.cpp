#include "experiment/study_headline.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <filesystem>
#include <limits>

#include "experiment/study_cheapest.hpp"
#include "qp/replay.hpp"

namespace frugal::experiment {

namespace fs = std::filesystem;
using namespace detail;
using nlohmann::json;

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

template <class F>
std::vector<double> per_repetition(const std::vector<RunSummary>& reps, F&& f) {
  std::vector<double> v;
  for (const auto& s : reps) v.push_back(f(s));
  return v;
}

// The candidate's judgement: the worst repetition's, and per threshold the least margin over them.
void judge_repetitions(const Budget& budget, TimedConfig& t) {
  t.margins.assign(budget.thresholds.size(), std::numeric_limits<double>::infinity());
  bool first = true;
  for (const auto& s : t.repetitions) {
    const Judgement j = judge(budget, s);
    for (std::size_t i = 0; i < j.margins.size(); ++i) t.margins[i] = std::min(t.margins[i], j.margins[i]);
    if (first || (t.judgement.meets && !j.meets) || (t.judgement.meets == j.meets && j.worst_margin < t.judgement.worst_margin))
      t.judgement = j;
    first = false;
  }
}

Spread ratio_spread(const TimedConfig& ref, const TimedConfig* c, std::vector<double> (TimedConfig::*f)() const) {
  if (!c) return {kNaN, kNaN, kNaN};
  const std::vector<double> a = (ref.*f)(), b = (c->*f)();
  std::vector<double> r;
  for (std::size_t i = 0; i < a.size() && i < b.size(); ++i) r.push_back(a[i] / b[i]);
  return spread_of(r);
}
}  // namespace

Spread spread_of(const std::vector<double>& v) {
  if (v.empty()) return {kNaN, kNaN, kNaN};
  return {qp::median(v), *std::min_element(v.begin(), v.end()), *std::max_element(v.begin(), v.end())};
}

json to_json(const Spread& s) {
  return {{"median", nan_to_null(s.median)}, {"min", nan_to_null(s.min)}, {"max", nan_to_null(s.max)}};
}

bool TimedConfig::meets_accuracy() const { return !repetitions.empty() && judgement.meets; }
std::vector<double> TimedConfig::qp_ms_per_s() const {
  return per_repetition(repetitions, [](const RunSummary& s) { return s.qp_solve_ms_per_s; });
}
std::vector<double> TimedConfig::controller_ms_per_s() const {
  return per_repetition(repetitions, [](const RunSummary& s) { return s.controller_ms_per_s; });
}
double TimedConfig::qp_median() const { return qp::median(qp_ms_per_s()); }
double TimedConfig::controller_median() const { return qp::median(controller_ms_per_s()); }
Spread TimedConfig::qp() const { return spread_of(qp_ms_per_s()); }
Spread TimedConfig::controller() const { return spread_of(controller_ms_per_s()); }

double HeadlineResult::effort_reduction() const {
  const TimedConfig* c = cheapest();
  return c ? reference.qp_median() / c->qp_median() : kNaN;
}
double HeadlineResult::controller_effort_reduction() const {
  const TimedConfig* c = cheapest();
  return c ? reference.controller_median() / c->controller_median() : kNaN;
}
Spread HeadlineResult::qp_ratio() const { return ratio_spread(reference, cheapest(), &TimedConfig::qp_ms_per_s); }
Spread HeadlineResult::controller_ratio() const {
  return ratio_spread(reference, cheapest(), &TimedConfig::controller_ms_per_s);
}

std::string HeadlineResult::method() const {
  return fmt::format("sequential (one job), {} interleaved repetitions per configuration, medians with min–max; "
                     "the cheapest is the candidate with the least median whole-controller time per second of motion "
                     "that meets the budget in every repetition; QP time (factorization when refreshed + solve) and "
                     "whole-controller time (model terms, tasks, constraints, assembly, solve) per second of motion",
                     repetitions);
}

HeadlineResult measure_headline(const StudyOptions& o, const std::vector<RunConfig>& candidates) {
  return measure_headline(o, candidates, default_budget(o.base.scenario));
}

HeadlineResult measure_headline(const StudyOptions& o, const std::vector<RunConfig>& candidates, const Budget& budget) {
  validate(o);
  const RunStore store((fs::path(study_dir(o, "headline")) / "runs").string());
  std::vector<RunConfig> configs{reference_config(o)};
  configs.insert(configs.end(), candidates.begin(), candidates.end());
  std::vector<RunJob> jobs;
  for (int rep = 1; rep <= o.timing_repetitions; ++rep)
    for (const auto& c : configs) jobs.push_back(RunJob{c, fmt::format("{}_rep{}", run_key(c), rep), "", false});
  StudyOptions sequential = o;
  sequential.jobs = 1;
  const auto runs = batch(sequential, store, jobs, "headline");

  HeadlineResult r;
  r.repetitions = o.timing_repetitions;
  r.budget = budget;
  for (std::size_t ci = 0; ci < configs.size(); ++ci) {
    TimedConfig t{ci == 0 ? "reference" : fmt::format("candidate {}", ci), configs[ci], {}, {}, {}};
    for (std::size_t i = ci; i < runs.size(); i += configs.size()) t.repetitions.push_back(runs[i]);
    judge_repetitions(budget, t);
    if (ci == 0) {
      r.reference = t;
      continue;
    }
    r.candidates.push_back(t);
    const TimedConfig* best = r.cheapest();
    if (t.meets_accuracy() && (!best || t.controller_median() < best->controller_median()))
      r.best = static_cast<int>(ci) - 1;
  }
  return r;
}

void write_headline(const StudyOptions& o, const HeadlineResult& r) {
  const std::string dir = study_dir(o, "headline");
  // The runs' own scenario's columns (a walk has other accuracy measures than the square).
  Table t(with_run_columns({"repetition", "role"}, r.reference.config.scenario));
  for (int rep = 0; rep < r.repetitions; ++rep) {
    const auto add = [&](const TimedConfig& c) {
      t.row().add(rep + 1).add(c.role);
      add_run_cells(t, {c.config, c.repetitions[static_cast<std::size_t>(rep)]});
    };
    add(r.reference);
    for (const auto& c : r.candidates) add(c);
  }
  write_text(dir + "/headline.csv", t.csv());
  write_summary(dir, "headline", to_json(r));
}

HeadlineResult run_headline(const StudyOptions& o, const std::vector<RunConfig>& candidates) {
  HeadlineResult r = measure_headline(o, candidates);
  write_headline(o, r);
  return r;
}

HeadlineResult run_headline(const StudyOptions& o) { return run_cheapest_search(o).headline; }

json to_json(const TimedConfig& t, const Budget& budget) {
  json j = to_json(RunRecord{t.config, t.repetitions.front()});
  j["qp_solve_ms_per_s"] = t.qp_median();
  j["qp_solve_ms_per_s_spread"] = to_json(t.qp());
  j["qp_solve_ms_per_s_repetitions"] = t.qp_ms_per_s();
  j["controller_ms_per_s"] = t.controller_median();
  j["controller_ms_per_s_spread"] = to_json(t.controller());
  j["controller_ms_per_s_repetitions"] = t.controller_ms_per_s();
  j["meets_accuracy"] = t.meets_accuracy();
  j["failure"] = t.judgement.failure;
  json margins = json::object();
  for (std::size_t i = 0; i < budget.thresholds.size() && i < t.margins.size(); ++i)
    margins[budget.thresholds[i].measure] = nan_to_null(t.margins[i]);
  j["margins"] = margins;
  const int b = t.judgement.binding;
  j["binding"] = b >= 0 ? json(budget.thresholds[static_cast<std::size_t>(b)].measure) : json(nullptr);
  j["role"] = t.role;
  return j;
}

json to_json(const HeadlineResult& r) {
  json candidates = json::array();
  for (const auto& c : r.candidates) candidates.push_back(to_json(c, r.budget));
  const TimedConfig* c = r.cheapest();
  return {{"study", "headline"},
          {"method", r.method()},
          {"budget", to_json(r.budget)},
          {"repetitions", r.repetitions},
          {"reference", to_json(r.reference, r.budget)},
          {"candidates", candidates},
          {"cheapest", c ? to_json(*c, r.budget) : json(nullptr)},
          {"cheapest_config", c ? to_json(c->config) : json(nullptr)},
          {"effort_reduction", nan_to_null(r.effort_reduction())},
          {"controller_effort_reduction", nan_to_null(r.controller_effort_reduction())},
          {"qp_ratio", to_json(r.qp_ratio())},
          {"controller_ratio", to_json(r.controller_ratio())},
          {"meets_accuracy", c != nullptr && c->meets_accuracy()}};
}

}  // namespace frugal::experiment

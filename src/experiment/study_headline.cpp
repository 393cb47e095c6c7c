#include "experiment/study_headline.hpp"

#include <fmt/format.h>

#include <filesystem>
#include <limits>

#include "experiment/study_cheapest.hpp"
#include "qp/replay.hpp"

namespace frugal::experiment {

namespace fs = std::filesystem;
using namespace detail;
using nlohmann::json;

bool TimedConfig::meets_accuracy() const {
  for (const auto& s : repetitions)
    if (!s.meets_accuracy) return false;
  return !repetitions.empty();
}
std::vector<double> TimedConfig::qp_ms_per_s() const {
  std::vector<double> v;
  for (const auto& s : repetitions) v.push_back(s.qp_solve_ms_per_s);
  return v;
}
std::vector<double> TimedConfig::controller_ms_per_s() const {
  std::vector<double> v;
  for (const auto& s : repetitions) v.push_back(s.controller_ms_per_s);
  return v;
}
double TimedConfig::qp_median() const { return qp::median(qp_ms_per_s()); }
double TimedConfig::controller_median() const { return qp::median(controller_ms_per_s()); }

double HeadlineResult::effort_reduction() const {
  const TimedConfig* c = cheapest();
  return c ? reference.qp_median() / c->qp_median() : std::numeric_limits<double>::quiet_NaN();
}

std::string HeadlineResult::method() const {
  return fmt::format("sequential (one job), {} interleaved repetitions per configuration, medians; "
                     "QP solve time (factorization when refreshed + solve) per second of motion",
                     repetitions);
}

HeadlineResult measure_headline(const StudyOptions& o, const std::vector<RunConfig>& candidates) {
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
  for (std::size_t ci = 0; ci < configs.size(); ++ci) {
    TimedConfig t{ci == 0 ? "reference" : fmt::format("candidate {}", ci), configs[ci], {}};
    for (std::size_t i = ci; i < runs.size(); i += configs.size()) t.repetitions.push_back(runs[i]);
    if (ci == 0) {
      r.reference = t;
      continue;
    }
    r.candidates.push_back(t);
    const TimedConfig* best = r.cheapest();
    if (t.meets_accuracy() && (!best || t.qp_median() < best->qp_median())) r.best = static_cast<int>(ci) - 1;
  }
  return r;
}

void write_headline(const StudyOptions& o, const HeadlineResult& r) {
  const std::string dir = study_dir(o, "headline");
  Table t(with_run_columns({"repetition", "role"}));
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

HeadlineResult run_headline(const StudyOptions& o) {
  std::vector<RunConfig> candidates;
  for (const auto& c : run_cheapest_search(o).candidates) candidates.push_back(c.config);
  return run_headline(o, candidates);
}

json to_json(const TimedConfig& t) {
  json j = to_json(RunRecord{t.config, t.repetitions.front()});
  j["qp_solve_ms_per_s"] = t.qp_median();
  j["qp_solve_ms_per_s_repetitions"] = t.qp_ms_per_s();
  j["controller_ms_per_s"] = t.controller_median();
  j["controller_ms_per_s_repetitions"] = t.controller_ms_per_s();
  j["meets_accuracy"] = t.meets_accuracy();
  j["role"] = t.role;
  return j;
}

json to_json(const HeadlineResult& r) {
  json candidates = json::array();
  for (const auto& c : r.candidates) candidates.push_back(to_json(c));
  const TimedConfig* c = r.cheapest();
  return {{"study", "headline"},
          {"method", r.method()},
          {"reference", to_json(r.reference)},
          {"candidates", candidates},
          {"cheapest", c ? to_json(*c) : json(nullptr)},
          {"cheapest_config", c ? to_json(c->config) : json(nullptr)},
          {"effort_reduction", nan_to_null(r.effort_reduction())},
          {"meets_accuracy", c != nullptr && c->meets_accuracy()}};
}

}  // namespace frugal::experiment

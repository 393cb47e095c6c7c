#include "experiment/study_all.hpp"

#include "experiment/report.hpp"

#include <fmt/format.h>

#include <algorithm>
#include "qp/stopwatch.hpp"

namespace frugal::experiment {

using namespace detail;
using nlohmann::json;

bool AllResult::meets_accuracy() const {
  const TimedConfig* c = headline.cheapest();
  return c && c->meets_accuracy() && headline.reference.meets_accuracy();
}

bool ScenarioStudies::meets_accuracy() const {
  const TimedConfig* c = headline().cheapest();
  return c && c->meets_accuracy() && headline().reference.meets_accuracy();
}

StudyOptions scenario_study_options(const StudyOptions& o, Scenario scenario) {
  StudyOptions s = scenario_options(o, scenario);
  // A walk run is longer than a square's (9.2 s and more contacts): fewer seeds keep `make run` short.
  s.seeds = std::min(o.seeds, kScenarioSeeds);
  return s;
}

ScenarioStudies run_scenario_studies(const StudyOptions& o, Scenario scenario) {
  const qp::Stopwatch wall;
  ScenarioStudies r;
  r.options = scenario_study_options(o, scenario);
  log_line(o, fmt::format("frugal: the studies of {}", study_scenario(scenario).title));
  r.noise = run_noise_study(r.options);
  r.ratio = run_ratio_study(r.options);
  r.frequency = run_frequency_study(r.options);
  r.cheapest = run_cheapest_search(r.options);  // the tuner; its sequential re-measurement is the headline
  const TimedConfig* cheapest = r.headline().cheapest();
  if (!cheapest)
    log_line(o, fmt::format("frugal: no configuration met {}; the headline of {} has no cheapest case",
                            study_scenario(scenario).thresholds_name, study_scenario(scenario).title));
  if (scenario == Scenario::walk && !o.run) r.gait = run_gait_study(r.options);
  if (scenario == Scenario::walk)
    r.push = run_push_study(r.options, cheapest ? std::optional<RunConfig>(cheapest->config) : std::nullopt);
  r.wall_time_s = wall.elapsed_s();
  return r;
}

namespace {

// The headline's figures as summary.json carries them (the square's at its top level, a scenario's
// under its "headline").
json headline_fields(const json& headline, const HeadlineResult& h) {
  return {{"effort_reduction", headline.at("effort_reduction")},
          {"controller_effort_reduction", headline.at("controller_effort_reduction")},
          {"qp_ratio", headline.at("qp_ratio")},
          {"controller_ratio", headline.at("controller_ratio")},
          {"reference", headline.at("reference")},
          {"cheapest", headline.at("cheapest")},
          {"cheapest_config", headline.at("cheapest_config")},
          {"method", h.method()}};
}

// The push study's robust choice in brief (null when the cheapest kept most of the margin).
json robust_summary(const PushResult& p) {
  if (!p.robust) return nullptr;
  const PushCase* robust = p.find("robust");
  const HeadlineResult* h = p.robust->effort ? &*p.robust->effort : nullptr;
  return {{"configuration", robust ? json(describe(robust->config)) : json(nullptr)},
          {"smallest_margin_ratio", nan_to_null(p.smallest_margin_ratio("robust"))},
          {"qp_effort_reduction", h ? nan_to_null(h->effort_reduction()) : json(nullptr)},
          {"controller_effort_reduction", h ? nan_to_null(h->controller_effort_reduction()) : json(nullptr)}};
}

}  // namespace

json to_json(const ScenarioStudies& r) {
  const json noise = to_json(r.noise), ratio = to_json(r.ratio), headline = to_json(r.headline());
  const std::string s = to_string(r.options.base.scenario);
  return {{"scenario", to_string(r.options.base.scenario)},
          {"duration_s", r.options.duration_s},
          {"noise", noise.at("largest_noise_meeting")},
          {"ratio", {{"r", r.ratio.choice.r}, {"update_frequency_hz", ratio.at("update_frequency_hz")}}},
          {"frequency", to_json(r.frequency).at("table3_markdown")},
          {"gait", r.gait ? to_json(*r.gait) : json(nullptr)},
          {"push", r.push ? json{{"summary", s + "/push/summary.json"},
                                 {"smallest_margin_ratio", nan_to_null(r.push->smallest_margin_ratio())},
                                 {"cheapest_keeps_most_of_the_margin", r.push->cheapest_keeps_most_of_the_margin()},
                                 {"robust", robust_summary(*r.push)}}
                          : json(nullptr)},
          {"headline", headline_fields(headline, r.headline())},
          {"meets_accuracy", r.meets_accuracy()},
          {"reference_meets_accuracy", r.ratio.at_r1 && r.ratio.at_r1->run.meets_accuracy},
          {"wall_time_s", r.wall_time_s},
          {"tune_wall_time_s", r.cheapest.wall_s},
          {"summaries",
           {{"noise", s + "/noise/summary.json"},
            {"ratio", s + "/ratio/summary.json"},
            {"frequency", s + "/frequency/summary.json"},
            {"cheapest", s + "/cheapest/summary.json"},
            {"headline", s + "/headline/summary.json"}}}};
}

AllResult run_all_studies(const StudyOptions& o) {
  validate(o);
  const qp::Stopwatch wall;
  AllResult r;
  r.options = o;
  r.noise = run_noise_study(o);
  r.ratio = run_ratio_study(o);
  r.frequency = run_frequency_study(o);
  r.cheapest = run_cheapest_search(o);  // the tuner; its sequential re-measurement is the headline
  r.headline = r.cheapest.headline;
  if (!r.headline.cheapest())
    log_line(o, "frugal: no configuration met all four Table I thresholds; the headline has no cheapest case");
  r.balance = check_balance_margin(o, r.headline.reference, r.headline.budget);
  const TimedConfig* cheapest = r.headline.cheapest();
  r.square = run_square_study(o, cheapest ? std::optional<RunConfig>(cheapest->config) : std::nullopt);
  r.push = run_push_study(o, cheapest ? std::optional<RunConfig>(cheapest->config) : std::nullopt);
  if (o.all_walk) r.walk = run_scenario_studies(o, Scenario::walk);
  r.wall_time_s = wall.elapsed_s();
  r.finished = std::time(nullptr);
  r.machine = machine_info();
  write_summary(o.out_dir, "all", to_json(r));
  write_text(o.out_dir + "/report.md", report_markdown(r));
  return r;
}


json to_json(const AllResult& r) {
  const json headline = to_json(r.headline);
  const StudyOptions& o = r.options;
  const MachineInfo& m = r.machine;
  json largest = to_json(r.noise).at("largest_noise_meeting");
  json j = headline_fields(headline, r.headline);
  j.update(json{{"budget", headline.at("budget")},
          {"meets_accuracy", r.meets_accuracy()},
          {"reference_meets_accuracy", r.headline.reference.meets_accuracy()},
          {"paper",
           {{"reference_qp_ms_per_s", paper::kReferenceQp_ms_per_s},
            {"cheapest_qp_ms_per_s", paper::kCheapestQp_ms_per_s},
            {"effort_reduction", paper::kReferenceQp_ms_per_s / paper::kCheapestQp_ms_per_s},
            {"cheapest",
             {{"control_frequency_hz", paper::kCheapestFrequency_hz},
              {"hand_gain", paper::kCheapestHandGain},
              {"update_ratio", paper::kCheapestUpdateRatio}}},
            {"cpu", paper::kCpu}}},
          {"machine",
           {{"cpu", m.cpu_model}, {"logical_cpus", m.logical_cpus}, {"build", m.build}, {"compiler", m.compiler},
            {"jobs", o.jobs}}},
          {"options",
           {{"quick", o.quick}, {"seeds", o.seeds}, {"duration_s", o.duration_s},
            {"timing_repetitions", o.timing_repetitions}, {"max_update_ratio", o.max_update_ratio}}},
          {"wall_time_s", r.wall_time_s},
          {"studies",
           {{"noise", largest},
            {"ratio", {{"r", r.ratio.choice.r}, {"update_frequency_hz", to_json(r.ratio).at("update_frequency_hz")}}},
            {"square", "square/square.png"},
            {"push",
             {{"smallest_margin_ratio", nan_to_null(r.push.smallest_margin_ratio())},
              {"cheapest_keeps_most_of_the_margin", r.push.cheapest_keeps_most_of_the_margin()},
              {"robust", robust_summary(r.push)},
              {"summary", "push/summary.json"}}}}}});
  j["balance"] = to_json(r.balance);
  if (r.walk) j["scenarios"]["walk"] = to_json(*r.walk);
  return j;
}

}  // namespace frugal::experiment

#include "experiment/study_common.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <stdexcept>

#include "experiment/io.hpp"

namespace frugal::experiment {

namespace fs = std::filesystem;
using nlohmann::json;

void validate(const StudyOptions& o) {
  if (o.out_dir.empty()) throw std::invalid_argument("study: --out DIR is required");
  if (o.jobs < 1 || o.jobs > 1024)
    throw std::invalid_argument(fmt::format("study: --jobs {}: must be an integer in [1, 1024]", o.jobs));
  if (o.seeds < 1 || o.seeds > 1000)
    throw std::invalid_argument(fmt::format("study: --seeds {}: must be an integer in [1, 1000]", o.seeds));
  if (!(o.duration_s > 0 && o.duration_s <= kMaxDuration_s))
    throw std::invalid_argument(
        fmt::format("study: --duration {}: simulated duration must be in (0, {}] s", o.duration_s, kMaxDuration_s));
  if (o.timing_repetitions < 1 || o.timing_repetitions > 1000)
    throw std::invalid_argument(
        fmt::format("study: --repetitions {}: must be an integer in [1, 1000]", o.timing_repetitions));
  if (o.shard.active() && (o.shard.index < 1 || o.shard.index > o.shard.count || o.shard.count > kMaxShards))
    throw std::invalid_argument(fmt::format("study: --shard {}: I must be in [1, N], N in [1, {}]", o.shard.str(), kMaxShards));
  if (!(o.shard_wait_poll_s >= 0))
    throw std::invalid_argument(fmt::format("study: shard wait poll {} s: must be >= 0", o.shard_wait_poll_s));
  if (o.max_update_ratio < 1)
    throw std::invalid_argument(fmt::format("study: the largest update ratio must be >= 1, got {}", o.max_update_ratio));
}

json to_json(const RunRecord& r) {
  const RunConfig& c = r.config;
  const RunSummary& s = r.run;
  json j;
  j["control_frequency_hz"] = c.controller.control_frequency_hz;
  if (c.scenario == Scenario::square) j["hand_gain"] = c.controller.hand.gain;
  j["scenario"] = to_string(c.scenario);
  j["tracked_gain"] = tracked_gain(c.scenario, c.controller);
  j["update_ratio"] = c.controller.update_ratio;
  j["update_frequency_hz"] = c.controller.control_frequency_hz / c.controller.update_ratio;
  j["warm_start"] = c.controller.warm_start;
  j["noise"] = c.controller.noise;
  j["seed"] = c.controller.seed;
  j["duration_s"] = c.duration_s;
  j["fell"] = s.fell;
  j["qp_failures"] = s.qp_failures;
  j["meets_accuracy"] = s.meets_accuracy;
  json& e = j["errors"];
  for (const auto& m : accuracy_measures(c.scenario)) {
    const Stat st = stat_of(s, m);
    e[m.name] = {{"mean", st.mean}, {m.worst_name(), worst_of(s, m)}};
  }
  j["qp_solve_ms_per_s"] = s.qp_solve_ms_per_s;
  j["controller_ms_per_s"] = s.controller_ms_per_s;
  j["qp_iterations_mean"] = s.qp_iterations_mean;
  return j;
}

std::string describe(const RunConfig& c, const char* warm) {
  return fmt::format("{:g} Hz, k = {:g}, r = {}{}", c.controller.control_frequency_hz,
                     tracked_gain(c.scenario, c.controller), c.controller.update_ratio, c.controller.warm_start ? warm : "");
}

std::string describe_standard() {
  return fmt::format("{:g} Hz, k = {:g}, r = 1", paper::kStandardFrequency_hz, paper::kStandardHandGain);
}

const std::vector<AccuracyMeasure>& accuracy_measures(Scenario s) { return study_scenario(s).measures; }

namespace detail {

namespace {
// The studies whose stores are read by each other (the headline and the square keep their own).
const std::vector<std::string>& sharing_studies() {
  static const std::vector<std::string> names = {"noise", "ratio", "frequency", "cheapest", "square"};
  return names;
}
}  // namespace

std::string study_dir(const StudyOptions& o, const std::string& name) {
  fs::path dir(o.out_dir);
  if (o.base.scenario != Scenario::square) dir /= to_string(o.base.scenario);
  return (dir / name).string();
}

RunStore store_for(const StudyOptions& o, const std::string& name) {
  std::vector<std::string> others;
  for (const auto& n : sharing_studies())
    if (n != name) others.push_back((fs::path(study_dir(o, n)) / "runs").string());
  return RunStore((fs::path(study_dir(o, name)) / "runs").string(), others);
}

RunFunction runner(const StudyOptions& o) {
  if (o.run) return o.run;
  return [](const RunConfig& c, const std::string& out_dir) { return run_simulation(c, out_dir); };
}

RunConfig make_config(const StudyOptions& o, double f_hz, double k, int r, bool warm, double noise, std::uint64_t seed) {
  RunConfig c = o.base;
  c.robot = o.robot;
  c.duration_s = o.duration_s;
  c.push.reset();
  c.record_qp_dir.clear();
  c.controller.control_frequency_hz = f_hz;
  set_tracked_gain(c.scenario, c.controller, k);
  c.controller.update_ratio = r;
  c.controller.warm_start = warm;
  c.controller.noise = noise;
  c.controller.seed = seed;
  return c;
}

RunConfig reference_config(const StudyOptions& o) {
  return make_config(o, paper::kStandardFrequency_hz, study_scenario(o.base.scenario).standard_gain, 1, false, 0, 0);
}

BatchOptions batch_options(const StudyOptions& o, const std::string& label) {
  BatchOptions b;
  b.jobs = o.jobs;
  b.label = label;
  b.progress = o.progress;
  b.shard = o.shard;
  b.wait_poll_s = o.shard_wait_poll_s;
  return b;
}

std::vector<RunSummary> batch(const StudyOptions& o, const RunStore& store, const std::vector<RunJob>& jobs,
                              const std::string& label) {
  return run_batch(jobs, store, runner(o), batch_options(o, label));
}

std::vector<RunRecord> run_configs(const StudyOptions& o, const RunStore& store, const std::vector<RunConfig>& configs,
                                   const std::string& label) {
  std::vector<RunJob> jobs;
  jobs.reserve(configs.size());
  for (const auto& c : configs) jobs.push_back(RunJob{c, "", "", true});
  const std::vector<RunSummary> runs = batch(o, store, jobs, label);
  std::vector<RunRecord> out;
  out.reserve(runs.size());
  for (std::size_t i = 0; i < runs.size(); ++i) out.push_back({configs[i], runs[i]});
  return out;
}

namespace {
std::vector<std::string> make_run_columns(Scenario scenario) {
  std::vector<std::string> cols = {"control_frequency_hz", "hand_gain", "update_ratio", "warm_start", "noise", "seed",
                                   "duration_s", "fell", "fall_time_s", "qp_failures", "meets_accuracy"};
  if (scenario != Scenario::square) cols[1] = "tracked_gain";
  for (const auto& m : accuracy_measures(scenario)) {
    cols.push_back(m.stem() + "_mean_" + m.unit());
    cols.push_back(m.stem() + "_" + m.worst_name() + "_" + m.unit());
  }
  for (const char* c : {"qp_solve_ms_per_s", "controller_ms_per_s", "qp_iterations_mean"}) cols.push_back(c);
  return cols;
}
}  // namespace

const std::vector<std::string>& run_columns(Scenario s) {
  static const std::vector<std::string> square = make_run_columns(Scenario::square),
                                        walk = make_run_columns(Scenario::walk);
  return s == Scenario::walk ? walk : square;
}

void add_run_cells(Table& t, const RunRecord& r) {
  const auto& k = r.config.controller;
  const RunSummary& s = r.run;
  t.add(k.control_frequency_hz).add(tracked_gain(r.config.scenario, k)).add(k.update_ratio).add(k.warm_start).add(k.noise)
      .add(static_cast<int>(k.seed)).add(r.config.duration_s).add(s.fell);
  if (s.fell) t.add(s.fall_time_s);
  else t.add_empty();
  t.add(s.qp_failures).add(s.meets_accuracy);
  for (const auto& m : accuracy_measures(r.config.scenario)) t.add(stat_of(s, m).mean).add(worst_of(s, m));
  t.add(s.qp_solve_ms_per_s).add(s.controller_ms_per_s).add(s.qp_iterations_mean);
}

std::vector<std::string> with_run_columns(std::vector<std::string> first, Scenario s) {
  first.insert(first.end(), run_columns(s).begin(), run_columns(s).end());
  return first;
}

int col(const Table& t, const std::string& name) {
  const auto& c = t.columns();
  const auto it = std::find(c.begin(), c.end(), name);
  if (it == c.end()) throw std::logic_error("figure refers to unknown column '" + name + "'");
  return static_cast<int>(it - c.begin()) + 1;
}

Figure panel_row(const std::string& title, std::vector<Panel> panels) {
  Figure fig;
  fig.cols = static_cast<int>(panels.size());
  fig.width_px = 600 * fig.cols;
  fig.height_px = 560;
  fig.title = title;
  fig.panels = std::move(panels);
  return fig;
}

void write_text(const std::string& path, const std::string& text) { write_file_atomic(path, text); }

void write_summary(const std::string& dir, const std::string& study, json j) {
  j["schema"] = study_schema(study);
  write_json(dir + "/summary.json", j);
}

void write_json(const std::string& path, const json& j) { write_file_atomic(path, j.dump(2) + "\n"); }

json nan_to_null(double x) { return std::isfinite(x) ? json(x) : json(nullptr); }

void log_line(const StudyOptions& o, const std::string& text) {
  if (o.progress) fmt::print(stderr, "{}\n", text);
}

}  // namespace detail
}  // namespace frugal::experiment

#include "experiment/study.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <set>
#include <stdexcept>

#include "experiment/io.hpp"
#include "experiment/plot.hpp"
#include "experiment/report.hpp"
#include "experiment/study_internal.hpp"

namespace frugal::experiment {

namespace fs = std::filesystem;
using nlohmann::json;

// ---- names and options ---------------------------------------------------------------------------

StudyKind parse_study_kind(const std::string& name) {
  if (name == "noise") return StudyKind::Noise;
  if (name == "ratio") return StudyKind::Ratio;
  if (name == "frequency") return StudyKind::Frequency;
  if (name == "square") return StudyKind::Square;
  if (name == "all") return StudyKind::All;
  throw std::invalid_argument("unknown study '" + name + "' (expected one of: noise, ratio, frequency, square, all)");
}

std::string to_string(StudyKind kind) {
  switch (kind) {
    case StudyKind::Noise: return "noise";
    case StudyKind::Ratio: return "ratio";
    case StudyKind::Frequency: return "frequency";
    case StudyKind::Square: return "square";
    case StudyKind::All: return "all";
  }
  return "?";
}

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
  if (o.max_update_ratio < 1)
    throw std::invalid_argument(fmt::format("study: the largest update ratio must be >= 1, got {}", o.max_update_ratio));
}

// ---- pure rules ----------------------------------------------------------------------------------

RatioPoint ratio_point(const RunSummary& s) {
  return RatioPoint{s.update_ratio, s.hand_position_m.max, s.hand_orientation_rad.max, !s.fell && s.qp_failures == 0};
}

RatioChoice choose_update_ratio(std::vector<RatioPoint> points, double tolerance) {
  if (!(tolerance >= 0)) throw std::invalid_argument("choose_update_ratio: tolerance must be >= 0");
  std::sort(points.begin(), points.end(), [](const RatioPoint& a, const RatioPoint& b) { return a.r < b.r; });
  for (std::size_t i = 1; i < points.size(); ++i)
    if (points[i].r == points[i - 1].r)
      throw std::invalid_argument(fmt::format("choose_update_ratio: r = {} appears twice", points[i].r));
  RatioChoice c;
  if (points.empty() || points.front().r != 1 || !points.front().valid) return c;
  c.limit_position_m = (1 + tolerance) * points.front().hand_position_max_m;
  c.limit_orientation_rad = (1 + tolerance) * points.front().hand_orientation_max_rad;
  bool violated = false;
  for (const auto& p : points) {
    const bool ok = p.valid && p.hand_position_max_m <= c.limit_position_m &&
                    p.hand_orientation_max_rad <= c.limit_orientation_rad;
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
  const double c = std::max(s.hand_position_m.max / kHandPositionThreshold_m,
                            s.hand_orientation_rad.max / kHandOrientationThreshold_rad);
  return std::isfinite(c) ? c : std::numeric_limits<double>::infinity();
}

const std::vector<PaperRow>& paper_table3() {
  static const std::vector<PaperRow> rows = {
      {200, 18000, 22, 9.1}, {150, 10000, 16, 9.4}, {100, 4000, 12, 8.3}, {50, 1150, 5, 10}, {25, 280, 3, 8.3}};
  return rows;
}

double round_sig3(double x) {
  if (!(x > 0) || !std::isfinite(x)) return x;
  const double scale = std::pow(10.0, std::floor(std::log10(x)) - 2);
  return std::round(x / scale) * scale;
}

// ---- shared helpers ------------------------------------------------------------------------------

namespace detail {

int col(const Table& t, const std::string& name) {
  const auto& c = t.columns();
  const auto it = std::find(c.begin(), c.end(), name);
  if (it == c.end()) throw std::logic_error("figure refers to unknown column '" + name + "'");
  return static_cast<int>(it - c.begin()) + 1;
}

const std::vector<std::string>& study_names() {
  static const std::vector<std::string> names = {"noise", "ratio", "frequency", "cheapest", "square"};
  return names;
}

std::string study_dir(const StudyOptions& o, const std::string& name) { return (fs::path(o.out_dir) / name).string(); }

RunStore store_for(const StudyOptions& o, const std::string& name) {
  std::vector<std::string> others;
  for (const auto& n : study_names())
    if (n != name) others.push_back((fs::path(study_dir(o, n)) / "runs").string());
  return RunStore((fs::path(study_dir(o, name)) / "runs").string(), others);
}

RunFunction runner(const StudyOptions& o) {
  if (o.run) return o.run;
  return [](const RunConfig& c, const std::string& out_dir) { return run_simulation(c, out_dir); };
}

RunConfig make_config(const StudyOptions& o, double f_hz, double k, int r, bool warm, double noise, std::uint64_t seed) {
  RunConfig c;
  c.robot = o.robot;
  c.duration_s = o.duration_s;
  c.controller.control_frequency_hz = f_hz;
  c.controller.hand_gain = k;
  c.controller.update_ratio = r;
  c.controller.warm_start = warm;
  c.controller.noise = noise;
  c.controller.seed = seed;
  return c;
}

RunConfig reference_config(const StudyOptions& o) { return make_config(o, 200, 18000, 1, false, 0, 0); }

std::vector<RunSummary> batch(const StudyOptions& o, const RunStore& store, const std::vector<RunJob>& jobs,
                              const std::string& label) {
  BatchOptions b;
  b.jobs = o.jobs;
  b.label = label;
  b.progress = o.progress;
  return run_batch(jobs, store, runner(o), b);
}

std::vector<RunSummary> batch(const StudyOptions& o, const RunStore& store, const std::vector<RunConfig>& configs,
                              const std::string& label) {
  std::vector<RunJob> jobs;
  jobs.reserve(configs.size());
  for (const auto& c : configs) jobs.push_back(RunJob{c, "", "", true});
  return batch(o, store, jobs, label);
}

const std::vector<std::string>& run_columns() {
  static const std::vector<std::string> cols = {
      "control_frequency_hz", "hand_gain", "update_ratio", "warm_start", "noise", "seed", "duration_s", "fell",
      "fall_time_s", "qp_failures", "meets_accuracy", "hand_position_mean_m", "hand_position_max_m",
      "hand_orientation_mean_rad", "hand_orientation_max_rad", "com_mean_m", "com_max_m", "posture_mean_m",
      "posture_max_m", "qp_solve_ms_per_s", "controller_ms_per_s", "qp_iterations_mean"};
  return cols;
}

void add_run_cells(Table& t, const RunConfig& c, const RunSummary& s) {
  t.add(c.controller.control_frequency_hz).add(c.controller.hand_gain).add(c.controller.update_ratio)
      .add(c.controller.warm_start).add(c.controller.noise).add(static_cast<int>(c.controller.seed)).add(c.duration_s)
      .add(s.fell);
  if (s.fell) t.add(s.fall_time_s);
  else t.add_empty();
  t.add(s.qp_failures).add(s.meets_accuracy).add(s.hand_position_m.mean).add(s.hand_position_m.max)
      .add(s.hand_orientation_rad.mean).add(s.hand_orientation_rad.max).add(s.com_m.mean).add(s.com_m.max)
      .add(s.posture_m.mean).add(s.posture_m.max).add(s.qp_solve_ms_per_s).add(s.controller_ms_per_s)
      .add(s.qp_iterations_mean);
}

std::vector<std::string> with_run_columns(std::vector<std::string> first) {
  first.insert(first.end(), run_columns().begin(), run_columns().end());
  return first;
}

json run_json(const RunConfig& c, const RunSummary& s) {
  json j;
  j["control_frequency_hz"] = c.controller.control_frequency_hz;
  j["hand_gain"] = c.controller.hand_gain;
  j["update_ratio"] = c.controller.update_ratio;
  j["update_frequency_hz"] = c.controller.control_frequency_hz / c.controller.update_ratio;
  j["warm_start"] = c.controller.warm_start;
  j["noise"] = c.controller.noise;
  j["seed"] = c.controller.seed;
  j["duration_s"] = c.duration_s;
  j["fell"] = s.fell;
  j["qp_failures"] = s.qp_failures;
  j["meets_accuracy"] = s.meets_accuracy;
  j["errors"] = {{"hand_position_m", {{"mean", s.hand_position_m.mean}, {"max", s.hand_position_m.max}}},
                 {"hand_orientation_rad", {{"mean", s.hand_orientation_rad.mean}, {"max", s.hand_orientation_rad.max}}},
                 {"com_m", {{"mean", s.com_m.mean}, {"max", s.com_m.max}}},
                 {"posture_m", {{"mean", s.posture_m.mean}, {"max", s.posture_m.max}}}};
  j["qp_solve_ms_per_s"] = s.qp_solve_ms_per_s;
  j["controller_ms_per_s"] = s.controller_ms_per_s;
  j["qp_iterations_mean"] = s.qp_iterations_mean;
  return j;
}

void write_text(const std::string& path, const std::string& text) { write_file_atomic(path, text); }

void write_json(const std::string& path, const json& j) { write_file_atomic(path, j.dump(2) + "\n"); }

// Renders a figure; a missing gnuplot or a failing script is an error (the figures are the product).
std::string figure(const Figure& fig, const std::string& dir, const std::string& name) {
  return render_figure(fig, dir, name);
}

double median(std::vector<double> v) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

json nan_to_null(double x) { return std::isfinite(x) ? json(x) : json(nullptr); }

void log_line(const StudyOptions& o, const std::string& text) {
  if (o.progress) fmt::print(stderr, "{}\n", text);
}


std::vector<SweepResult> sweep_ratios(const StudyOptions& o, const RunStore& store, const std::vector<SweepSpec>& specs,
                                      SweepRule rule, const std::string& label) {
  // Points run past the first failure, so the figures show the degradation, not just its onset.
  const int extra = o.quick ? 0 : 2;
  const int chunk = std::max(4, o.jobs);
  std::vector<SweepResult> out(specs.size());
  std::vector<bool> done(specs.size(), false);
  for (std::size_t i = 0; i < specs.size(); ++i) out[i].base = specs[i].base;
  auto first_failure = [&](const SweepResult& s) {
    if (rule == SweepRule::FivePercent) return s.choice.first_violation;
    for (std::size_t j = 0; j < s.runs.size(); ++j)
      if (!s.runs[j].meets_accuracy) return s.configs[j].controller.update_ratio;
    return 0;
  };
  for (;;) {
    std::vector<RunConfig> configs;
    std::vector<std::size_t> owner;
    for (std::size_t i = 0; i < specs.size(); ++i) {
      if (done[i]) continue;
      const int next = out[i].configs.empty() ? 1 : out[i].configs.back().controller.update_ratio + 1;
      for (int r = next; r < next + chunk && r <= specs[i].r_max; ++r) {
        RunConfig c = specs[i].base;
        c.controller.update_ratio = r;
        configs.push_back(c);
        owner.push_back(i);
      }
    }
    if (configs.empty()) break;
    const auto runs = batch(o, store, configs, label);
    for (std::size_t j = 0; j < configs.size(); ++j) {
      out[owner[j]].configs.push_back(configs[j]);
      out[owner[j]].runs.push_back(runs[j]);
    }
    for (std::size_t i = 0; i < specs.size(); ++i) {
      if (done[i]) continue;
      auto& s = out[i];
      std::vector<RatioPoint> points;
      for (const auto& r : s.runs) points.push_back(ratio_point(r));
      s.choice = choose_update_ratio(points);
      s.highest_meeting_r = 0;
      for (std::size_t j = 0; j < s.runs.size() && s.runs[j].meets_accuracy; ++j)
        s.highest_meeting_r = s.configs[j].controller.update_ratio;
      const int last = s.configs.back().controller.update_ratio;
      const int fail = first_failure(s);
      if (last >= specs[i].r_max || (fail > 0 && last >= fail + extra) || s.runs.front().fell) done[i] = true;
    }
  }
  return out;
}

}  // namespace detail

}  // namespace frugal::experiment

#include "experiment/study_cheapest.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>

#include "experiment/io.hpp"
#include "experiment/study_rules.hpp"

namespace frugal::experiment {

namespace fs = std::filesystem;
using namespace detail;
using nlohmann::json;

namespace {

// Control frequencies the search tries beyond Table III's (whose lowest are 50 and 25 Hz).
constexpr double kLowFrequencies_hz[] = {40, 30, 20, 15};
// r is swept at every feasible control frequency up to this one.
constexpr double kSweptFrequencyMax_hz = 50;

void sort_by_frequency(std::vector<FrequencyGain>& v) {
  std::sort(v.begin(), v.end(), [](const FrequencyGain& a, const FrequencyGain& b) { return a.f_hz < b.f_hz; });
}

// Control frequencies between and below Table III's lowest ones, each gain-searched at r = 1 around
// k ∝ f² from the nearest feasible higher frequency (the discrete PD's stability limit k·dt² scales
// so). A frequency is tried only above one that the study found infeasible.
void search_low_frequencies(const StudyOptions& o, const RunStore& store, const FrequencyResult& freq, CheapestResult& r) {
  if (o.quick || r.feasible.empty()) return;
  std::vector<double> fs, centers;
  for (double f : kLowFrequencies_hz) {
    const bool in_study = std::any_of(freq.points.begin(), freq.points.end(), [&](const auto& p) { return p.f_hz == f; });
    const bool below_failure = std::any_of(freq.points.begin(), freq.points.end(), [&](const auto& p) {
      return !p.gains.best_meets_accuracy() && p.f_hz >= f && p.f_hz < r.feasible.back().f_hz;
    });
    if (in_study || below_failure) continue;  // a higher frequency already failed: lower ones will not meet Table I
    const FrequencyGain* above = nullptr;
    for (const auto& c : r.feasible)
      if (c.f_hz > f && (!above || c.f_hz < above->f_hz)) above = &c;
    if (!above) continue;
    fs.push_back(f);
    centers.push_back(round_sig3(above->hand_gain * (f / above->f_hz) * (f / above->f_hz)));
  }
  if (fs.empty()) return;
  r.extra = search_gains(o, store, fs, centers, "low f gains");
  for (const auto& g : r.extra)
    if (g.best_meets_accuracy()) r.feasible.push_back({g.f_hz, g.k_best});
  sort_by_frequency(r.feasible);
}

// Effort ≈ f × (cost of a warm, frozen solve) + (f / r) × (cost of a factorization), so the cheapest
// configuration lies among the low feasible frequencies at the largest r that keeps Table I: sweep r
// (cold) at every feasible f ≤ 50 Hz, at least the lowest two, up to max_update_ratio, as long as
// Table I holds. The gain that tracks best at r = 1 is not the one that tolerates the stalest
// matrices: where a sweep stopped short, sweep again with the gain √2 lower (more phase margin in
// the discrete PD, so more room for stale G and C).
void sweep_low_frequencies(const StudyOptions& o, const RunStore& store, CheapestResult& r) {
  std::size_t n_freqs = 1;
  if (!o.quick) {
    n_freqs = std::min<std::size_t>(2, r.feasible.size());
    while (n_freqs < r.feasible.size() && r.feasible[n_freqs].f_hz <= kSweptFrequencyMax_hz) ++n_freqs;
  }
  const int r_max = o.quick ? std::min(3, o.max_update_ratio) : o.max_update_ratio;
  std::vector<SweepSpec> specs;
  for (std::size_t i = 0; i < r.feasible.size() && i < n_freqs; ++i)
    specs.push_back({make_config(o, r.feasible[i].f_hz, r.feasible[i].hand_gain, 1, false, 0, 0), r_max});
  r.sweeps = sweep_ratios(o, store, specs, SweepRule::TableI, "cheapest");
  if (o.quick) return;
  std::vector<SweepSpec> softer;
  for (const auto& sw : r.sweeps)
    if (sw.highest_meeting_r > 0 && sw.highest_meeting_r < o.max_update_ratio) {
      RunConfig c = sw.base;
      c.controller.hand.gain = round_sig3(c.controller.hand.gain / std::sqrt(2.0));
      softer.push_back({c, o.max_update_ratio});
    }
  const auto more = sweep_ratios(o, store, softer, SweepRule::TableI, "cheapest, k/√2");
  r.sweeps.insert(r.sweeps.end(), more.begin(), more.end());
}

// Warm start changes the solver's path, not its optimum: tried at the largest r that met Table I and just below.
void try_warm_start(const StudyOptions& o, const RunStore& store, CheapestResult& r) {
  std::vector<RunConfig> configs;
  for (const auto& s : r.sweeps)
    for (int ratio = s.highest_meeting_r; ratio >= 1 && ratio > s.highest_meeting_r - (o.quick ? 2 : 3); --ratio) {
      RunConfig c = s.base;
      c.controller.update_ratio = ratio;
      c.controller.warm_start = true;
      configs.push_back(c);
    }
  r.warm = run_configs(o, store, configs, "warm start");
}

// The best few by parallel-run effort go to the sequential headline; at most two per control
// frequency, so that the timing noise of parallel runs cannot crowd out a frequency whose cost is close.
void pick_candidates(const StudyOptions& o, CheapestResult& r) {
  for (const auto& s : r.sweeps)
    for (const auto& run : s.runs)
      if (run.run.meets_accuracy) r.meeting.push_back(run);
  for (const auto& run : r.warm)
    if (run.run.meets_accuracy) r.meeting.push_back(run);
  std::sort(r.meeting.begin(), r.meeting.end(), [](const RunRecord& a, const RunRecord& b) {
    return a.run.qp_solve_ms_per_s < b.run.qp_solve_ms_per_s;
  });
  const std::size_t n_top = o.quick ? 2 : 5, per_frequency = o.quick ? n_top : 2;
  std::map<double, std::size_t> taken;
  for (const auto& run : r.meeting) {
    if (r.candidates.size() == n_top) break;
    std::size_t& n = taken[run.config.controller.control_frequency_hz];
    if (n == per_frequency) continue;
    ++n;
    r.candidates.push_back(run);
  }
}

}  // namespace

CheapestResult measure_cheapest(const StudyOptions& o, const FrequencyResult& freq) {
  validate(o);
  const RunStore store = store_for(o, "cheapest");
  CheapestResult r;
  r.quick = o.quick;
  r.duration_s = o.duration_s;
  for (const auto& p : freq.points)
    if (p.gains.best_meets_accuracy()) r.feasible.push_back({p.f_hz, p.gains.k_best});
  sort_by_frequency(r.feasible);
  search_low_frequencies(o, store, freq, r);
  sweep_low_frequencies(o, store, r);
  try_warm_start(o, store, r);
  pick_candidates(o, r);
  return r;
}

void write_cheapest(const StudyOptions& o, const CheapestResult& r) {
  const std::string dir = study_dir(o, "cheapest");
  Table t(with_run_columns({"r"}));
  const auto add = [&](const RunRecord& run) {
    t.row().add(run.config.controller.update_ratio);
    add_run_cells(t, run);
  };
  for (const auto& s : r.sweeps)
    for (const auto& run : s.runs) add(run);
  for (const auto& run : r.warm) add(run);
  write_text(dir + "/candidates.csv", t.csv());
  write_summary(dir, "cheapest", to_json(r));
}

CheapestResult run_cheapest_search(const StudyOptions& o, const FrequencyResult& frequency) {
  CheapestResult r = measure_cheapest(o, frequency);
  write_cheapest(o, r);
  return r;
}

CheapestResult run_cheapest_search(const StudyOptions& o) { return run_cheapest_search(o, run_frequency_study(o)); }

std::optional<RunConfig> find_cheapest_config(const StudyOptions& o, std::string& source) {
  // A file that is missing, unreadable, without the configuration or from a run with another --quick
  // falls through to the next source.
  const auto config_in = [&](const std::string& path, const char* pointer, const char* quick) -> std::optional<RunConfig> {
    if (!fs::is_regular_file(path)) return std::nullopt;
    try {
      const json j = json::parse(read_file(path));
      const json::json_pointer at(pointer), quick_at(quick);
      if (!j.contains(at) || j.at(at).is_null()) return std::nullopt;
      if (j.contains(quick_at) && j.at(quick_at).get<bool>() != o.quick) return std::nullopt;
      RunConfig c = run_config_from_json(j.at(at));
      source = path;
      return c;
    } catch (const std::exception&) {
      return std::nullopt;
    }
  };
  if (auto c = config_in(o.out_dir + "/summary.json", "/cheapest_config", "/options/quick")) return c;
  if (auto c = config_in(study_dir(o, "cheapest") + "/summary.json", "/best/config", "/quick")) return c;
  const CheapestResult c = run_cheapest_search(o);
  source = c.best() ? "cheapest search (effort from parallel runs)" : "none";
  return c.best() ? std::optional<RunConfig>(c.best()->config) : std::nullopt;
}

json to_json(const CheapestResult& r) {
  json feasible = json::array(), extra = json::array(), sweeps = json::array(), top = json::array();
  for (const auto& f : r.feasible) feasible.push_back({{"f_hz", f.f_hz}, {"hand_gain", f.hand_gain}});
  for (const auto& g : r.extra)
    extra.push_back({{"f_hz", g.f_hz}, {"k_center", g.k_center}, {"k_best", g.k_best},
                     {"meets_accuracy", g.best_meets_accuracy()}, {"best_cost", nan_to_null(g.cost_best)}});
  for (const auto& sw : r.sweeps)
    sweeps.push_back({{"f_hz", sw.base.controller.control_frequency_hz}, {"hand_gain", sw.base.controller.hand.gain},
                      {"highest_r_meeting_table1", sw.highest_meeting_r}, {"swept_r_max", sw.swept_r_max()}});
  for (const auto& c : r.candidates) top.push_back({{"config", to_json(c.config)}, {"run", to_json(c)}});
  return {{"study", "cheapest"},
          {"criterion", "least QP solve time per second of motion among runs meeting all four Table I "
                        "thresholds (effort here from parallel runs; re-measured sequentially in the headline)"},
          {"quick", r.quick},
          {"duration_s", r.duration_s},
          {"feasible_frequencies", feasible},
          {"extra_frequencies", extra},
          {"ratio_sweeps", sweeps},
          {"runs_meeting_accuracy", r.meeting.size()},
          {"candidates", top},
          {"best", top.empty() ? json(nullptr) : top[0]}};
}

}  // namespace frugal::experiment

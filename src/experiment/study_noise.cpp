#include "experiment/study_noise.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "experiment/study_rules.hpp"
#include "qp/replay.hpp"

namespace frugal::experiment {

using namespace detail;
using nlohmann::json;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

NoiseStats stats_of(const std::vector<const RunRecord*>& runs, const AccuracyMeasure& m) {
  NoiseStats st{kNaN, kNaN, kNaN, kNaN, !runs.empty()};
  std::vector<double> worst;
  double mean_sum = 0;
  for (const RunRecord* r : runs) {
    const double w = worst_of(r->run, m);
    st.meets = st.meets && !r->run.fell && r->run.qp_failures == 0 && meets(w, m);
    if (r->run.fell) continue;
    worst.push_back(w);
    mean_sum += stat_of(r->run, m).mean;
  }
  if (worst.empty()) return st;
  st.mean_of_means = mean_sum / static_cast<double>(worst.size());
  st.max_min = *std::min_element(worst.begin(), worst.end());
  st.max_median = qp::median(worst);
  st.max_max = *std::max_element(worst.begin(), worst.end());
  return st;
}

NoiseLevel level_of(Scenario scenario, double noise, const std::vector<RunRecord>& runs) {
  NoiseLevel l;
  l.noise = noise;
  std::vector<const RunRecord*> at;
  for (const auto& r : runs)
    if (r.config.controller.noise == noise) at.push_back(&r);
  l.runs = static_cast<int>(at.size());
  for (const RunRecord* r : at) {
    l.fallen += r->run.fell ? 1 : 0;
    l.qp_failures += r->run.qp_failures;
  }
  l.all_meet = true;
  for (const auto& m : accuracy_measures(scenario)) {
    l.measures.push_back(stats_of(at, m));
    l.all_meet = l.all_meet && l.measures.back().meets;
  }
  return l;
}

// Where I_σ = 0 sits on the figure's log axis: a decade below the smallest positive level.
double x_zero(const NoiseResult& r) { return (r.levels.size() > 1 ? r.levels[1] : 1e-8) / 10; }

void add_or_empty(Table& t, double x) {
  if (std::isnan(x)) t.add_empty();
  else t.add(x);
}

Table level_table(const NoiseResult& r) {
  std::vector<std::string> cols = {"noise", "x_plot", "runs", "fallen", "qp_failures"};
  for (const auto& m : accuracy_measures(r.scenario))
    for (const char* suffix : {"_mean_mean", "_max_min", "_max_median", "_max_max", "_meets"})
      cols.push_back(std::string(m.name) + suffix);
  cols.push_back("all_meet");
  Table t(cols);
  for (const auto& l : r.per_level) {
    t.row().add(l.noise).add(l.noise == 0 ? x_zero(r) : l.noise).add(l.runs).add(l.fallen).add(l.qp_failures);
    for (const auto& s : l.measures) {
      for (double x : {s.mean_of_means, s.max_min, s.max_median, s.max_max}) add_or_empty(t, x);
      t.add(s.meets);
    }
    t.add(l.all_meet);
  }
  return t;
}

// A panel of Fig. 3 for the measures ms (indices into the scenario's measures); the spread over seeds as
// error bars (min…max of the deciding statistic: the maxima, or a margin's minima), fallen runs as red
// labels. A margin (it may be negative) has a linear axis.
Panel noise_panel(const NoiseResult& r, const Table& t, const std::string& title, const std::vector<std::size_t>& ms) {
  const StudyScenario& sc = study_scenario(r.scenario);
  const auto& measures = sc.measures;
  Panel p;
  p.title = title;
  p.xlabel = "noise amplitude I_{/Symbol s} [-] (uniform, added to the QP solution)";
  p.ylabel = ms.size() == 1 ? measures[ms[0]].label : fmt::format("{} error [m], [rad]", sc.tracked_task);
  if (r.scenario != Scenario::square && ms.size() > 2) p.ylabel = "error [m]";
  p.logx = true;
  p.logy = !measures[ms[0]].lower_bound;
  p.commands.push_back(fmt::format("set xtics add ('0' {})", x_zero(r)));
  p.commands.push_back(fmt::format("set xrange [{}:{}]", x_zero(r) / 3, r.levels.back() * 3));
  for (const auto mi : ms) {
    const AccuracyMeasure& m = measures[mi];
    const std::string n = m.name, short_name = m.short_name;
    p.series.push_back({fmt::format("{} {} (median, min–max over seeds)", short_name, m.worst_name()), "noise.dat",
                        fmt::format("{}:{}:{}:{}", col(t, "x_plot"), col(t, n + "_max_median"), col(t, n + "_max_min"),
                                    col(t, n + "_max_max")),
                        "yerrorlines", "lw 2 pt 7"});
    p.series.push_back({short_name + " mean", "noise.dat", fmt::format("{}:{}", col(t, "x_plot"), col(t, n + "_mean_mean")),
                        "linespoints", "dt 2 pt 6"});
  }
  std::vector<double> drawn;
  for (const auto mi : ms) {
    const AccuracyMeasure& m = measures[mi];
    if (std::find(drawn.begin(), drawn.end(), m.threshold) != drawn.end()) continue;
    drawn.push_back(m.threshold);
    p.thresholds.push_back({m.threshold, fmt::format("{}: {:g} {}", r.scenario == Scenario::square ? "Table I" : "threshold",
                                                     m.threshold, m.unit())});
  }
  for (const auto& l : r.per_level)
    if (l.fallen > 0)
      p.commands.push_back(fmt::format("set label 'fell {}/{}' at {}, graph 0.06 center font ',9' tc rgb '#cc0000'",
                                       l.fallen, l.runs, l.noise == 0 ? x_zero(r) : l.noise));
  return p;
}

// The figure's panels per scenario: a title and the measures it shows.
std::vector<std::pair<std::string, std::vector<std::size_t>>> noise_panels(Scenario s) {
  if (s == Scenario::walk)
    return {{"(a) swing foot", {1, 2}}, {"(b) CoM, landing, slip", {0, 3, 4}}, {"(c) ZMP margin", {5}}};
  return {{"(a) left hand", {0, 1}}, {"(b) CoM", {2}}, {"(c) posture (joints outside the left arm)", {3}}};
}

}  // namespace

std::vector<double> noise_levels(const StudyOptions& o) {
  std::vector<double> levels{0};
  // The walk's runs cost more and its measures are coarser (centimetres): its decades start at 1e-6.
  const int first = o.base.scenario == Scenario::walk ? -6 : -8;
  if (o.quick) levels.insert(levels.end(), {1e-4, 1e0});
  else
    for (int e = first; e <= 1; ++e) levels.push_back(std::pow(10.0, e));
  return levels;
}

std::vector<RunConfig> noise_configs(const StudyOptions& o) {
  std::vector<RunConfig> configs;
  for (double level : noise_levels(o))
    for (int s = 1; s <= (level == 0 ? 1 : o.seeds); ++s)
      configs.push_back(make_config(o, paper::kStandardFrequency_hz, study_scenario(o.base.scenario).standard_gain, 1, false, level,
                                    static_cast<std::uint64_t>(s)));
  return configs;
}

NoiseResult compose_noise(const StudyOptions& o, const std::vector<RunRecord>& runs) {
  NoiseResult r;
  r.scenario = o.base.scenario;
  r.reference = reference_config(o);
  r.levels = noise_levels(o);
  r.seeds = o.seeds;
  r.duration_s = o.duration_s;
  r.runs = runs;
  std::vector<std::vector<bool>> pass(accuracy_measures(r.scenario).size());
  std::vector<bool> pass_all;
  for (double level : r.levels) {
    r.per_level.push_back(level_of(r.scenario, level, runs));
    for (std::size_t mi = 0; mi < pass.size(); ++mi) pass[mi].push_back(r.per_level.back().measures[mi].meets);
    pass_all.push_back(r.per_level.back().all_meet);
  }
  for (const auto& p : pass) r.largest.push_back(largest_passing_level(r.levels, p));
  r.largest_all = largest_passing_level(r.levels, pass_all);
  return r;
}

NoiseResult measure_noise(const StudyOptions& o) {
  validate(o);
  return compose_noise(o, run_configs(o, store_for(o, "noise"), noise_configs(o), "noise"));
}

void write_noise(const StudyOptions& o, const NoiseResult& r) {
  const std::string dir = study_dir(o, "noise");
  Table per_run(run_columns(r.scenario));
  for (const auto& run : r.runs) add_run_cells(per_run.row(), run);
  write_text(dir + "/noise_runs.csv", per_run.csv());
  const Table per_level = level_table(r);
  write_text(dir + "/noise.csv", per_level.csv());
  write_text(dir + "/noise.dat", per_level.dat());
  std::vector<Panel> panels;
  for (const auto& [title, ms] : noise_panels(r.scenario)) panels.push_back(noise_panel(r, per_level, title, ms));
  const Figure fig = panel_row(
      fmt::format("{}: errors against the noise I_{{/Symbol s}} added to the QP solution "
                  "({}; {} s runs, {} seeds per level)",
                  study_scenario(r.scenario).title, describe(r.reference), r.duration_s, r.seeds),
      std::move(panels));
  render_figure(fig, dir, "noise");
  write_summary(dir, "noise", to_json(r));
}

NoiseResult run_noise_study(const StudyOptions& o) { return measure_and_write(o, measure_noise, write_noise); }

json to_json(const NoiseResult& r) {
  const auto& measures = accuracy_measures(r.scenario);
  json largest, levels = json::array(), fallen = json::array();
  for (std::size_t mi = 0; mi < measures.size(); ++mi) largest[measures[mi].name] = nan_to_null(r.largest[mi]);
  largest["all"] = nan_to_null(r.largest_all);
  for (const auto& l : r.per_level) {
    json lj = {{"noise", l.noise}, {"runs", l.runs}, {"fallen", l.fallen}, {"qp_failures", l.qp_failures},
               {"all_meet", l.all_meet}};
    for (std::size_t mi = 0; mi < measures.size(); ++mi) {
      const NoiseStats& s = l.measures[mi];
      lj[measures[mi].name] = {{"mean_of_means", nan_to_null(s.mean_of_means)}, {"max_min", nan_to_null(s.max_min)},
                               {"max_median", nan_to_null(s.max_median)}, {"max_max", nan_to_null(s.max_max)},
                               {"meets", s.meets}};
    }
    levels.push_back(lj);
  }
  for (const auto& run : r.runs)
    if (run.run.fell)
      fallen.push_back({{"noise", run.config.controller.noise}, {"seed", run.config.controller.seed},
                        {"fall_time_s", run.run.fall_time_s}});
  return {{"study", "noise"},
          {"scenario", to_string(r.scenario)},
          {"figure", "noise/noise.png"},
          {"levels", r.levels},
          {"seeds", r.seeds},
          {"duration_s", r.duration_s},
          {"configuration",
           {{"control_frequency_hz", paper::kStandardFrequency_hz},
            {r.scenario == Scenario::square ? "hand_gain" : "tracked_gain", tracked_gain(r.scenario, r.reference.controller)},
            {"update_ratio", 1}}},
          {"largest_noise_meeting", largest},
          {"per_level", levels},
          {"fallen_runs", fallen},
          {"paper",
           {{"meets_all_up_to", paper::kNoiseMeetsAllUpTo},
            {"com_meets_up_to", paper::kNoiseComMeetsUpTo},
            {"no_visible_effect_up_to", paper::kNoiseNoVisibleEffectUpTo}}}};
}

}  // namespace frugal::experiment

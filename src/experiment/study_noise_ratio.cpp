// The noise study (paper Fig. 3) and the update-ratio study (Fig. 4).
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>

#include "experiment/study_internal.hpp"

namespace frugal::experiment {

namespace fs = std::filesystem;
using nlohmann::json;
using namespace detail;

namespace {

struct Measure {
  const char* name;     // JSON / CSV stem
  const char* label;    // axis label with unit
  double threshold;
  Stat RunSummary::*stat;
};
const std::vector<Measure>& measures() {
  static const std::vector<Measure> m = {
      {"hand_position_m", "hand position error [m]", kHandPositionThreshold_m, &RunSummary::hand_position_m},
      {"hand_orientation_rad", "hand orientation error [rad]", kHandOrientationThreshold_rad,
       &RunSummary::hand_orientation_rad},
      {"com_m", "CoM error [m]", kComThreshold_m, &RunSummary::com_m},
      {"posture_m", "posture error [m]", kPostureThreshold_m, &RunSummary::posture_m}};
  return m;
}

}  // namespace

json run_noise_study(const StudyOptions& o) {
  validate(o);
  const std::string dir = study_dir(o, "noise");
  const RunStore store = store_for(o, "noise");
  std::vector<double> levels{0};
  if (o.quick) {
    levels.insert(levels.end(), {1e-4, 1e0});
  } else {
    for (int e = -8; e <= 1; ++e) levels.push_back(std::pow(10.0, e));
  }
  // I_σ = 0 is deterministic whatever the seed: one run stands for all seeds.
  std::vector<RunConfig> configs;
  std::vector<std::size_t> level_of;
  for (std::size_t li = 0; li < levels.size(); ++li) {
    const int n = levels[li] == 0 ? 1 : o.seeds;
    for (int s = 1; s <= n; ++s) {
      configs.push_back(make_config(o, 200, 18000, 1, false, levels[li], static_cast<std::uint64_t>(s)));
      level_of.push_back(li);
    }
  }
  const auto runs = batch(o, store, configs, "noise");

  Table per_run(run_columns());
  for (std::size_t i = 0; i < runs.size(); ++i) add_run_cells(per_run.row(), configs[i], runs[i]);
  write_text(dir + "/noise_runs.csv", per_run.csv());

  std::vector<std::string> cols = {"noise", "x_plot", "runs", "fallen", "qp_failures"};
  for (const auto& m : measures())
    for (const char* suffix : {"_mean_mean", "_max_min", "_max_median", "_max_max", "_meets"})
      cols.push_back(std::string(m.name) + suffix);
  cols.push_back("all_meet");
  Table per_level(cols);
  const double smallest_positive = levels.size() > 1 ? levels[1] : 1e-8;
  const double x_zero = smallest_positive / 10;  // where I_σ = 0 sits on the log axis
  std::vector<std::vector<bool>> pass(measures().size() + 1, std::vector<bool>(levels.size(), true));
  json level_json = json::array();
  json fallen_runs = json::array();
  for (std::size_t li = 0; li < levels.size(); ++li) {
    std::vector<const RunSummary*> all, standing;
    int fallen = 0, failures = 0;
    for (std::size_t i = 0; i < runs.size(); ++i) {
      if (level_of[i] != li) continue;
      all.push_back(&runs[i]);
      failures += runs[i].qp_failures;
      if (runs[i].fell) {
        ++fallen;
        fallen_runs.push_back({{"noise", levels[li]}, {"seed", configs[i].controller.seed},
                               {"fall_time_s", runs[i].fall_time_s}});
      } else {
        standing.push_back(&runs[i]);
      }
    }
    per_level.row().add(levels[li]).add(levels[li] == 0 ? x_zero : levels[li]).add(static_cast<int>(all.size()))
        .add(fallen).add(failures);
    json lj = {{"noise", levels[li]}, {"runs", all.size()}, {"fallen", fallen}, {"qp_failures", failures}};
    for (std::size_t mi = 0; mi < measures().size(); ++mi) {
      const auto& m = measures()[mi];
      std::vector<double> maxima;
      double mean_sum = 0;
      for (const auto* s : standing) {
        maxima.push_back((s->*m.stat).max);
        mean_sum += (s->*m.stat).mean;
      }
      bool meets = !all.empty();
      for (const auto* s : all) meets = meets && !s->fell && s->qp_failures == 0 && (s->*m.stat).max < m.threshold;
      pass[mi][li] = meets;
      pass.back()[li] = pass.back()[li] && meets;
      if (standing.empty()) {
        per_level.add_empty().add_empty().add_empty().add_empty();
      } else {
        per_level.add(mean_sum / standing.size()).add(*std::min_element(maxima.begin(), maxima.end()))
            .add(median(maxima)).add(*std::max_element(maxima.begin(), maxima.end()));
      }
      per_level.add(meets);
      lj[m.name] = {{"mean_of_means", standing.empty() ? json(nullptr) : json(mean_sum / standing.size())},
                    {"max_min", standing.empty() ? json(nullptr) : json(*std::min_element(maxima.begin(), maxima.end()))},
                    {"max_median", standing.empty() ? json(nullptr) : json(median(maxima))},
                    {"max_max", standing.empty() ? json(nullptr) : json(*std::max_element(maxima.begin(), maxima.end()))},
                    {"meets", meets}};
    }
    per_level.add(static_cast<bool>(pass.back()[li]));
    lj["all_meet"] = static_cast<bool>(pass.back()[li]);
    level_json.push_back(lj);
  }
  write_text(dir + "/noise.csv", per_level.csv());
  write_text(dir + "/noise.dat", per_level.dat());

  json largest;
  for (std::size_t mi = 0; mi < measures().size(); ++mi)
    largest[measures()[mi].name] = nan_to_null(largest_passing_level(levels, pass[mi]));
  largest["all"] = nan_to_null(largest_passing_level(levels, pass.back()));

  // Figure 3: one panel per objective group, spread over seeds as error bars (min…max of the maxima).
  auto panel = [&](const std::string& title, const std::vector<std::size_t>& ms) {
    Panel p;
    p.title = title;
    p.xlabel = "noise amplitude I_{/Symbol s} [-] (uniform, added to the QP solution)";
    p.ylabel = ms.size() == 1 ? measures()[ms[0]].label : "hand error [m], [rad]";
    p.logx = p.logy = true;
    p.commands.push_back(fmt::format("set xtics add ('0' {})", x_zero));
    p.commands.push_back(fmt::format("set xrange [{}:{}]", x_zero / 3, levels.back() * 3));
    for (const auto mi : ms) {
      const auto& m = measures()[mi];
      const std::string n = m.name;
      const std::string short_name = mi == 0 ? "position" : mi == 1 ? "orientation" : mi == 2 ? "CoM" : "posture";
      p.series.push_back({short_name + " max (median, min–max over seeds)", "noise.dat",
                          fmt::format("{}:{}:{}:{}", col(per_level, "x_plot"), col(per_level, n + "_max_median"),
                                      col(per_level, n + "_max_min"), col(per_level, n + "_max_max")),
                          "yerrorlines", "lw 2 pt 7"});
      p.series.push_back({short_name + " mean", "noise.dat",
                          fmt::format("{}:{}", col(per_level, "x_plot"), col(per_level, n + "_mean_mean")),
                          "linespoints", "dt 2 pt 6"});
    }
    p.thresholds.push_back({measures()[ms[0]].threshold,
                            ms.size() == 2 ? "Table I: 10^{-3} m, 10^{-3} rad"
                                           : fmt::format("Table I: 10^{{{}}} m", std::lround(std::log10(measures()[ms[0]].threshold)))});
    for (std::size_t li = 0; li < levels.size(); ++li) {
      const int fallen = static_cast<int>(std::count_if(runs.begin(), runs.end(), [&](const RunSummary& r) {
        return r.fell && r.noise == levels[li];
      }));
      int n = 0;
      for (std::size_t i = 0; i < runs.size(); ++i) n += level_of[i] == li;
      if (fallen > 0)
        p.commands.push_back(fmt::format("set label 'fell {}/{}' at {}, graph 0.06 center font ',9' tc rgb '#cc0000'",
                                         fallen, n, levels[li] == 0 ? x_zero : levels[li]));
    }
    return p;
  };
  Figure fig;
  fig.rows = 1;
  fig.cols = 3;
  fig.width_px = 1800;
  fig.height_px = 560;
  fig.title = fmt::format("Tracking errors against the noise I_{{/Symbol s}} added to the QP solution "
                          "(200 Hz, k = 18000, r = 1; {} s runs, {} seeds per level)",
                          o.duration_s, o.seeds);
  fig.panels = {panel("(a) left hand", {0, 1}), panel("(b) CoM", {2}), panel("(c) posture (joints outside the left arm)", {3})};
  const std::string png = figure(fig, dir, "noise");

  json summary = {{"study", "noise"},
                  {"figure", "noise/noise.png"},
                  {"levels", levels},
                  {"seeds", o.seeds},
                  {"duration_s", o.duration_s},
                  {"configuration", {{"control_frequency_hz", 200}, {"hand_gain", 18000}, {"update_ratio", 1}}},
                  {"largest_noise_meeting", largest},
                  {"per_level", level_json},
                  {"fallen_runs", fallen_runs},
                  {"paper", {{"meets_all_up_to", 1e0}, {"com_meets_up_to", 1e-1}, {"no_visible_effect_up_to", 1e-2}}}};
  write_json(dir + "/summary.json", summary);
  return summary;
}

json run_ratio_study(const StudyOptions& o) {
  validate(o);
  const std::string dir = study_dir(o, "ratio");
  const RunStore store = store_for(o, "ratio");
  std::vector<int> rs;
  if (o.quick) {
    for (int r : {1, 2, 4})
      if (r <= o.max_update_ratio) rs.push_back(r);
  } else {
    for (int r = 1; r <= o.max_update_ratio; ++r) rs.push_back(r);
  }
  std::vector<RunConfig> configs;
  for (int r : rs) configs.push_back(make_config(o, 200, 18000, r, false, 0, 0));
  const auto runs = batch(o, store, configs, "ratio");
  std::vector<RatioPoint> points;
  for (const auto& s : runs) points.push_back(ratio_point(s));
  const RatioChoice choice = choose_update_ratio(points);

  Table t(with_run_columns({"r", "update_frequency_hz", "within_5pct"}));
  const RunSummary* at1 = nullptr;
  const RunSummary* at_star = nullptr;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const auto& p = points[i];
    const bool within = choice.limit_position_m > 0 && p.valid && p.hand_position_max_m <= choice.limit_position_m &&
                        p.hand_orientation_max_rad <= choice.limit_orientation_rad;
    t.row().add(rs[i]).add(200.0 / rs[i]).add(within);
    add_run_cells(t, configs[i], runs[i]);
    if (rs[i] == 1) at1 = &runs[i];
    if (rs[i] == choice.r) at_star = &runs[i];
  }
  write_text(dir + "/ratio.csv", t.csv());
  write_text(dir + "/ratio.dat", t.dat());

  auto errors_panel = [&](const std::string& title, const std::string& max_col, const std::string& mean_col,
                          const std::string& ylabel, double limit, double threshold, const std::string& thr_title) {
    Panel p;
    p.title = title;
    p.xlabel = "update ratio r [-] (G, C refreshed every r-th period, f = 200 Hz)";
    p.ylabel = ylabel;
    p.logy = true;
    p.series.push_back({"max over the run", "ratio.dat", fmt::format("{}:{}", col(t, "r"), col(t, max_col)), "linespoints",
                        "lw 2 pt 7"});
    p.series.push_back({"mean over the run", "ratio.dat", fmt::format("{}:{}", col(t, "r"), col(t, mean_col)),
                        "linespoints", "dt 2 pt 6"});
    p.series.push_back({"robot fell", "ratio.dat",
                        fmt::format("{}:(${} > 0.5 ? ${} : 1/0)", col(t, "r"), col(t, "fell"), col(t, max_col)), "points",
                        "pt 2 ps 2 lc rgb '#cc0000'"});
    if (limit > 0) p.thresholds.push_back({limit, "max at r = 1 + 5 %", "#ff9900"});
    p.thresholds.push_back({threshold, thr_title});
    if (choice.r > 0) {
      p.commands.push_back(fmt::format("set arrow from {0}, graph 0 to {0}, graph 1 nohead dt 3 lw 1.5 lc rgb '#555555'",
                                       choice.r));
      p.commands.push_back(fmt::format("set label 'r* = {0}' at {0}, graph 0.95 offset 0.5,0 font ',10'", choice.r));
    }
    p.commands.push_back(fmt::format("set xrange [0:{}]", rs.back() + 1));
    return p;
  };
  Panel effort;
  effort.title = "(c) computational effort";
  effort.xlabel = "update ratio r [-]";
  effort.ylabel = "time per second of motion [ms/s]";
  effort.logy = true;
  effort.key = "top right";
  effort.series.push_back({"QP solve", "ratio.dat", fmt::format("{}:{}", col(t, "r"), col(t, "qp_solve_ms_per_s")),
                           "linespoints", "lw 2 pt 7"});
  effort.series.push_back({"whole controller", "ratio.dat",
                           fmt::format("{}:{}", col(t, "r"), col(t, "controller_ms_per_s")), "linespoints", "dt 2 pt 6"});
  effort.commands.push_back(fmt::format("set xrange [0:{}]", rs.back() + 1));
  if (choice.r > 0)
    effort.commands.push_back(
        fmt::format("set arrow from {0}, graph 0 to {0}, graph 1 nohead dt 3 lw 1.5 lc rgb '#555555'", choice.r));
  Figure fig;
  fig.cols = 3;
  fig.width_px = 1800;
  fig.height_px = 560;
  fig.title = fmt::format("Hand tracking errors and QP effort against the update ratio r (200 Hz, k = 18000, {} s runs; "
                          "effort from parallel runs, indicative)",
                          o.duration_s);
  fig.panels = {errors_panel("(a) hand position", "hand_position_max_m", "hand_position_mean_m", "hand position error [m]",
                             choice.limit_position_m, kHandPositionThreshold_m, "Table I: 10^{-3} m"),
                errors_panel("(b) hand orientation", "hand_orientation_max_rad", "hand_orientation_mean_rad",
                             "hand orientation error [rad]", choice.limit_orientation_rad, kHandOrientationThreshold_rad,
                             "Table I: 10^{-3} rad"),
                effort};
  figure(fig, dir, "ratio");

  json summary = {{"study", "ratio"},
                  {"figure", "ratio/ratio.png"},
                  {"control_frequency_hz", 200},
                  {"hand_gain", 18000},
                  {"duration_s", o.duration_s},
                  {"ratios", rs},
                  {"rule", "highest r such that every r' <= r keeps both hand maxima within 5 % of r = 1 (fallen or "
                           "QP-failing runs never qualify)"},
                  {"r", choice.r},
                  {"highest_r_within", choice.highest_r},
                  {"first_violation", choice.first_violation},
                  {"update_frequency_hz", choice.r > 0 ? json(200.0 / choice.r) : json(nullptr)},
                  {"limit_hand_position_m", choice.limit_position_m},
                  {"limit_hand_orientation_rad", choice.limit_orientation_rad},
                  {"fallen_ratios", json::array()},
                  {"paper", {{"r", 22}, {"update_frequency_hz", 9.1}, {"effort_reduction_more_than", 15}}}};
  for (std::size_t i = 0; i < runs.size(); ++i)
    if (runs[i].fell) summary["fallen_ratios"].push_back(rs[i]);
  if (at1) summary["at_r1"] = run_json(configs[0], *at1);
  if (at_star) {
    const auto idx = static_cast<std::size_t>(at_star - runs.data());
    summary["at_r"] = run_json(configs[idx], *at_star);
    summary["effort_reduction_at_r"] =
        at_star->qp_solve_ms_per_s > 0 && at1 ? json(at1->qp_solve_ms_per_s / at_star->qp_solve_ms_per_s) : json(nullptr);
  }
  write_json(dir + "/summary.json", summary);
  return summary;
}

}  // namespace frugal::experiment

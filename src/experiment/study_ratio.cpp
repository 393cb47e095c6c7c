#include "experiment/study_ratio.hpp"

#include <fmt/format.h>

#include <cmath>
#include <limits>

namespace frugal::experiment {

using namespace detail;
using nlohmann::json;

namespace {

int ratio_of(const RunRecord& r) { return r.config.controller.update_ratio; }

Table ratio_table(const RatioResult& r) {
  Table t(with_run_columns({"r", "update_frequency_hz", "within_5pct"}, r.scenario));
  for (const auto& run : r.runs) {
    t.row().add(ratio_of(run)).add(run.config.controller.control_frequency_hz / ratio_of(run))
        .add(within(ratio_point(run.run), r.choice));
    add_run_cells(t, run);
  }
  return t;
}

void mark_choice(Panel& p, int r) {
  if (r <= 0) return;
  p.commands.push_back(fmt::format("set arrow from {0}, graph 0 to {0}, graph 1 nohead dt 3 lw 1.5 lc rgb '#555555'", r));
}

// Panels (a) and (b): the deciding statistic and the mean of one tracked error against r, with the 5 %
// limit and the scenario's threshold.
Panel errors_panel(const RatioResult& r, const Table& t, const std::string& title, const AccuracyMeasure& m,
                   double limit) {
  const std::string unit = m.unit();
  Panel p;
  p.title = title;
  p.xlabel = "update ratio r [-] (G, C refreshed every r-th period, f = 200 Hz)";
  p.ylabel = title.substr(4) + " error [" + unit + "]";
  p.logy = true;
  const std::string max_col = m.stem() + "_max_" + unit, mean_col = m.stem() + "_mean_" + unit;
  p.series.push_back({"max over the run", "ratio.dat", fmt::format("{}:{}", col(t, "r"), col(t, max_col)), "linespoints",
                      "lw 2 pt 7"});
  p.series.push_back({"mean over the run", "ratio.dat", fmt::format("{}:{}", col(t, "r"), col(t, mean_col)),
                      "linespoints", "dt 2 pt 6"});
  p.series.push_back({"robot fell", "ratio.dat",
                      fmt::format("{}:(${} > 0.5 ? ${} : 1/0)", col(t, "r"), col(t, "fell"), col(t, max_col)), "points",
                      "pt 2 ps 2 lc rgb '#cc0000'"});
  if (limit > 0) p.thresholds.push_back({limit, "max at r = 1 + 5 %", "#ff9900"});
  p.thresholds.push_back({m.threshold, fmt::format("{}: {:g} {}", r.scenario == Scenario::square ? "Table I" : "threshold",
                                                   m.threshold, unit)});
  mark_choice(p, r.choice.r);
  if (r.choice.r > 0)
    p.commands.push_back(fmt::format("set label 'r* = {0}' at {0}, graph 0.95 offset 0.5,0 font ',10'", r.choice.r));
  p.commands.push_back(fmt::format("set xrange [0:{}]", r.ratios().back() + 1));
  return p;
}

Panel effort_panel(const RatioResult& r, const Table& t) {
  Panel p;
  p.title = "(c) computational effort";
  p.xlabel = "update ratio r [-]";
  p.ylabel = "time per second of motion [ms/s]";
  p.logy = true;
  p.key = "top right";
  p.series.push_back({"QP solve", "ratio.dat", fmt::format("{}:{}", col(t, "r"), col(t, "qp_solve_ms_per_s")),
                      "linespoints", "lw 2 pt 7"});
  p.series.push_back({"whole controller", "ratio.dat", fmt::format("{}:{}", col(t, "r"), col(t, "controller_ms_per_s")),
                      "linespoints", "dt 2 pt 6"});
  p.commands.push_back(fmt::format("set xrange [0:{}]", r.ratios().back() + 1));
  mark_choice(p, r.choice.r);
  return p;
}

}  // namespace

std::vector<int> RatioResult::ratios() const {
  std::vector<int> rs;
  for (const auto& run : runs) rs.push_back(ratio_of(run));
  return rs;
}

std::vector<int> RatioResult::fallen_ratios() const {
  std::vector<int> rs;
  for (const auto& run : runs)
    if (run.run.fell) rs.push_back(ratio_of(run));
  return rs;
}

double RatioResult::effort_reduction() const {
  if (!at_r1 || !at_choice || !(at_choice->run.qp_solve_ms_per_s > 0)) return std::numeric_limits<double>::quiet_NaN();
  return at_r1->run.qp_solve_ms_per_s / at_choice->run.qp_solve_ms_per_s;
}

std::vector<RunConfig> ratio_configs(const StudyOptions& o) {
  std::vector<RunConfig> configs;
  const auto add = [&](int r) {
    configs.push_back(make_config(o, paper::kStandardFrequency_hz, study_scenario(o.base.scenario).standard_gain, r, false, 0, 0));
  };
  if (o.quick) {
    for (int r : {1, 2, 4})
      if (r <= o.max_update_ratio) add(r);
  } else if (o.base.scenario == Scenario::walk) {
    // The walk's runs are longer: every r up to 6, then about 25 % apart (the rule takes every swept r').
    for (int r : {1, 2, 3, 4, 5, 6, 8, 10, 12, 16, 20, 24, 32, 40, 48, 64})
      if (r <= o.max_update_ratio) add(r);
  } else {
    for (int r = 1; r <= o.max_update_ratio; ++r) add(r);
  }
  return configs;
}

RatioResult compose_ratio(const StudyOptions& o, const std::vector<RunRecord>& runs) {
  RatioResult r;
  r.scenario = o.base.scenario;
  r.reference = reference_config(o);
  r.duration_s = o.duration_s;
  r.runs = runs;
  std::vector<RatioPoint> points;
  for (const auto& run : runs) points.push_back(ratio_point(run.run));
  r.choice = choose_update_ratio(points);
  for (const auto& run : runs) {
    if (ratio_of(run) == 1) r.at_r1 = run;
    if (ratio_of(run) == r.choice.r) r.at_choice = run;
  }
  return r;
}

RatioResult measure_ratio(const StudyOptions& o) {
  validate(o);
  return compose_ratio(o, run_configs(o, store_for(o, "ratio"), ratio_configs(o), "ratio"));
}

void write_ratio(const StudyOptions& o, const RatioResult& r) {
  const std::string dir = study_dir(o, "ratio");
  const Table t = ratio_table(r);
  write_text(dir + "/ratio.csv", t.csv());
  write_text(dir + "/ratio.dat", t.dat());
  const StudyScenario& sc = study_scenario(r.scenario);
  const Figure fig = panel_row(
      fmt::format("{}: {} errors and QP effort against the update ratio r ({}, {} s runs; "
                  "effort from parallel runs, indicative)",
                  sc.title, sc.tracked_task, describe(r.reference), r.duration_s),
      {errors_panel(r, t, fmt::format("(a) {} position", sc.tracked_task), sc.measures[sc.tracked_position],
                    r.choice.limit_position_m),
       errors_panel(r, t, fmt::format("(b) {} orientation", sc.tracked_task), sc.measures[sc.tracked_orientation],
                    r.choice.limit_orientation_rad),
       effort_panel(r, t)});
  render_figure(fig, dir, "ratio");
  write_summary(dir, "ratio", to_json(r));
}

RatioResult run_ratio_study(const StudyOptions& o) { return measure_and_write(o, measure_ratio, write_ratio); }

json to_json(const RatioResult& r) {
  const RatioChoice& c = r.choice;
  const StudyScenario& sc = study_scenario(r.scenario);
  json j = {{"study", "ratio"},
            {"scenario", sc.name},
            {"tracked_task", sc.tracked_task},
            {"figure", "ratio/ratio.png"},
            {"control_frequency_hz", paper::kStandardFrequency_hz},
            {r.scenario == Scenario::square ? "hand_gain" : "tracked_gain", sc.standard_gain},
            {"duration_s", r.duration_s},
            {"ratios", r.ratios()},
            {"rule", fmt::format("highest r such that every r' <= r keeps both {} maxima (position, orientation) "
                                 "within 5 % of r = 1 (fallen or QP-failing runs never qualify)",
                                 sc.tracked_task)},
            {"r", c.r},
            {"highest_r_within", c.highest_r},
            {"first_violation", c.first_violation},
            {"update_frequency_hz", c.r > 0 ? json(paper::kStandardFrequency_hz / c.r) : json(nullptr)},
            {r.scenario == Scenario::square ? "limit_hand_position_m" : "limit_position_m", c.limit_position_m},
            {r.scenario == Scenario::square ? "limit_hand_orientation_rad" : "limit_orientation_rad",
             c.limit_orientation_rad},
            {"fallen_ratios", r.fallen_ratios()},
            {"paper",
             {{"r", paper::kUpdateRatio},
              {"update_frequency_hz", paper::kUpdateFrequency_hz},
              {"effort_reduction_more_than", paper::kRatioEffortReductionMoreThan}}}};
  if (r.at_r1) j["at_r1"] = to_json(*r.at_r1);
  if (r.at_choice) {
    j["at_r"] = to_json(*r.at_choice);
    j["effort_reduction_at_r"] = nan_to_null(r.effort_reduction());
  }
  return j;
}

}  // namespace frugal::experiment

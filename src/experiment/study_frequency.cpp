#include "experiment/study_frequency.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "experiment/study_rules.hpp"

namespace frugal::experiment {

using namespace detail;
using nlohmann::json;

namespace {

int sweep_r_max(const StudyOptions& o, double f_hz) {
  if (o.quick) return std::min(3, o.max_update_ratio);
  // The paper's optimum stays near f/r ≈ 9 Hz; sweeping to f/r ≈ 3 Hz shows the degradation beyond it.
  return std::min(o.max_update_ratio, std::max(4, static_cast<int>(std::lround(f_hz / 3))));
}

double update_frequency(const SweepResult& s) {
  return s.choice.r > 0 ? s.base.controller.control_frequency_hz / s.choice.r : std::nan("");
}

Table gain_table(const FrequencyResult& r) {
  Table t(with_run_columns({"f_hz", "k", "is_table_gain", "is_best", "tracking_cost"}, r.scenario));
  for (const auto& p : r.points)
    for (const auto& [k, run] : p.gains.tried) {
      t.row().add(p.f_hz).add(k).add(k == p.gains.k_center).add(k == p.gains.k_best).add(tracking_cost(run.run));
      add_run_cells(t, run);
    }
  return t;
}

Table sweep_table(const FrequencyResult& r) {
  Table t(with_run_columns({"f_hz", "gain_source", "r", "within_5pct"}, r.scenario));
  const auto add = [&](double f, const char* source, const SweepResult& s) {
    for (const auto& run : s.runs) {
      const RatioPoint p = ratio_point(run.run);
      t.row().add(f).add(source).add(p.r).add(within(p, s.choice));
      add_run_cells(t, run);
    }
  };
  for (const auto& p : r.points) {
    add(p.f_hz, "table", p.table_gain);
    if (p.tuned_gain) add(p.f_hz, "tuned", *p.tuned_gain);
  }
  return t;
}

// Fig. 5's data: errors and effort at each frequency's (k, r*), for both gains.
Table figure_table(const FrequencyResult& r) {
  Table t({"f_hz", "k_table", "r_table", "pos_max_table_m", "ori_max_table_rad", "qp_ms_per_s_table", "k_tuned",
           "r_tuned", "pos_max_tuned_m", "ori_max_tuned_rad", "qp_ms_per_s_tuned", "meets_table", "meets_tuned"});
  for (const auto& p : r.points) {
    t.row().add(p.f_hz);
    for (const SweepResult* s : {&p.table_gain, &p.tuned()}) {
      t.add(tracked_gain(s->base.scenario, s->base.controller)).add(s->choice.r);
      if (const auto a = s->at_choice()) {
        const RatioPoint pt = ratio_point(a->run);
        t.add(pt.position_max_m).add(pt.orientation_max_rad).add(a->run.qp_solve_ms_per_s);
      }
      else t.add_empty().add_empty().add_empty();
    }
    for (const SweepResult* s : {&p.table_gain, &p.tuned()}) {
      const auto a = s->at_choice();
      t.add(a.has_value() && a->run.meets_accuracy);
    }
  }
  return t;
}

Panel frequency_panel(const Table& fig_t, const Table& std_t, const std::string& title, const std::string& ylabel,
                      const std::string& stem, const std::string& std_col, double threshold, const std::string& thr) {
  Panel p;
  p.title = title;
  p.xlabel = "control frequency f [Hz]";
  p.ylabel = ylabel;
  p.logy = true;
  // Errors fall with f and sit under their threshold line; the effort rises with f, and an opaque
  // key at the top right would hide the standard point.
  p.key = threshold > 0 ? "top right" : "bottom right";
  const auto column = [&](const char* which) { return fmt::format(fmt::runtime(stem), which); };
  p.series.push_back({"gain at the search's centre, r* by the 5 % rule", "frequency.dat",
                      fmt::format("{}:{}", col(fig_t, "f_hz"), col(fig_t, column("table"))), "linespoints", "lw 2 pt 7"});
  p.series.push_back({"searched gain, r*", "frequency.dat",
                      fmt::format("{}:{}", col(fig_t, "f_hz"), col(fig_t, column("tuned"))), "linespoints", "lw 2 dt 2 pt 5"});
  p.series.push_back({"standard (200 Hz, r = 1)", "standard.dat",
                      fmt::format("{}:{}", col(std_t, "control_frequency_hz"), col(std_t, std_col)), "points",
                      "pt 9 ps 2.2 lc rgb '#000000'"});
  if (threshold > 0) p.thresholds.push_back({threshold, thr});
  p.commands.push_back("set xrange [0:225]");
  return p;
}

// The gain search: tracking cost against k per frequency.
Figure gain_figure(const FrequencyResult& r, const Table& gain_t) {
  const StudyScenario& sc = study_scenario(r.scenario);
  const AccuracyMeasure &mp = sc.measures[sc.tracked_position], &mo = sc.measures[sc.tracked_orientation];
  Panel gp;
  gp.title = fmt::format("{}: {} gain search at r = 1 (cost = max(e_x,max / {:g} {}, e_r,max / {:g} {}))", sc.title,
                         sc.tracked_task, mp.threshold, mp.unit(), mo.threshold, mo.unit());
  gp.xlabel = fmt::format("{} gain k [1/s^2]", sc.tracked_task);
  gp.ylabel = fmt::format("tracking cost [-] (1 = at {})", sc.thresholds_name);
  gp.logx = gp.logy = true;
  gp.key = "top left";
  for (const auto& p : r.points)
    gp.series.push_back({fmt::format("f = {:g} Hz", p.f_hz), "gain_search.dat",
                         fmt::format("(${} == {} ? ${} : 1/0):{}", col(gain_t, "f_hz"), p.f_hz, col(gain_t, "k"),
                                     col(gain_t, "tracking_cost")),
                         "linespoints", "lw 2 pt 7"});
  gp.thresholds.push_back({1.0, "thresholds"});
  Figure fig;
  fig.width_px = 1000;
  fig.height_px = 600;
  fig.panels = {gp};
  return fig;
}

json sweep_json(const SweepResult& s) {
  json j = {{s.base.scenario == Scenario::square ? "hand_gain" : "tracked_gain",
             tracked_gain(s.base.scenario, s.base.controller)},
            {"r", s.choice.r},
            {"update_frequency_hz", nan_to_null(update_frequency(s))},
            {"highest_r_within", s.choice.highest_r},
            {"first_violation", s.choice.first_violation},
            {s.base.scenario == Scenario::square ? "highest_r_meeting_table1" : "highest_r_meeting_thresholds",
             s.highest_meeting_r},
            {"swept_r_max", s.swept_r_max()}};
  if (const auto a = s.at_choice()) j["at_r"] = to_json(*a);
  return j;
}

json point_json(const FrequencyPoint& p) {
  const GainSearch& g = p.gains;
  json tried = json::array();
  for (const auto& [k, run] : g.tried)
    tried.push_back({{"k", k}, {"cost", nan_to_null(tracking_cost(run.run))}, {"fell", run.run.fell}});
  json j = {{"f_hz", p.f_hz},
            {"table_gain", sweep_json(p.table_gain)},
            {"tuned_gain", sweep_json(p.tuned())},
            {"gain_search",
             {{"center", g.k_center},
              {"best", g.k_best},
              {"best_cost", nan_to_null(g.cost_best)},
              {"best_meets_accuracy", g.best_meets_accuracy()},
              {"tried", tried}}}};
  if (p.paper) j["paper"] = {{"k", p.paper->k}, {"r", p.paper->r}, {"update_frequency_hz", p.paper->f_u_hz}};
  return j;
}

}  // namespace

Table FrequencyResult::table3() const {
  Table t({"f_hz", "k_table", "r_table_gain", "f_u_table_gain_hz", "k_tuned", "r_tuned_gain", "f_u_tuned_gain_hz",
           "paper_k", "paper_r", "paper_f_u_hz"});
  for (const auto& p : points) {
    t.row().add(p.f_hz);
    for (const SweepResult* s : {&p.table_gain, &p.tuned()})
      t.add(tracked_gain(s->base.scenario, s->base.controller)).add(s->choice.r).add(update_frequency(*s));
    if (p.paper) t.add(p.paper->k).add(p.paper->r).add(p.paper->f_u_hz);
    else t.add_empty().add_empty().add_empty();
  }
  return t;
}

FrequencyResult measure_frequency(const StudyOptions& o) {
  validate(o);
  const RunStore store = store_for(o, "frequency");
  const std::vector<double> freqs = o.quick                                ? std::vector<double>{200, 50}
                                    : o.base.scenario == Scenario::walk ? std::vector<double>{200, 100, 50, 25}
                                                                        : std::vector<double>{200, 150, 100, 50, 25};
  std::vector<double> centers;
  const StudyScenario& sc = study_scenario(o.base.scenario);
  for (double f : freqs) centers.push_back(sc.gain_center(f));
  const auto gains = search_gains(o, store, freqs, centers, "gains");
  // r sweeps by the 5 % rule, with Table III's gain and, where the search moved it, the searched one.
  std::vector<SweepSpec> specs;
  for (const auto& g : gains) {
    specs.push_back({make_config(o, g.f_hz, g.k_center, 1, false, 0, 0), sweep_r_max(o, g.f_hz)});
    if (g.k_best != g.k_center && std::isfinite(g.cost_best))
      specs.push_back({make_config(o, g.f_hz, g.k_best, 1, false, 0, 0), sweep_r_max(o, g.f_hz)});
  }
  const auto sweeps = sweep_ratios(o, store, specs, SweepRule::FivePercent, "r sweeps");
  FrequencyResult r{o.base.scenario, o.quick, o.duration_s, o.robot, o.max_update_ratio, {}, {}};
  std::size_t si = 0;
  for (const auto& g : gains) {
    FrequencyPoint p{g.f_hz, g, sweeps[si++], std::nullopt,
                     sc.scenario == Scenario::square ? paper::table3_row(g.f_hz) : std::nullopt};
    if (si < sweeps.size() && sweeps[si].base.controller.control_frequency_hz == g.f_hz) p.tuned_gain = sweeps[si++];
    r.points.push_back(std::move(p));
  }
  // The standard point (200 Hz, k = 18000, r = 1) for comparison, as in the paper's Fig. 5.
  r.standard = run_configs(o, store, {reference_config(o)}, "standard")[0];
  return r;
}

void write_frequency(const StudyOptions& o, const FrequencyResult& r) {
  const std::string dir = study_dir(o, "frequency");
  const Table gain_t = gain_table(r), fig_t = figure_table(r);
  write_text(dir + "/gain_search.csv", gain_t.csv());
  write_text(dir + "/gain_search.dat", gain_t.dat());
  write_text(dir + "/ratio_sweeps.csv", sweep_table(r).csv());
  write_text(dir + "/table3.csv", r.table3().csv());
  write_text(dir + "/frequency.csv", fig_t.csv());
  write_text(dir + "/frequency.dat", fig_t.dat());
  Table std_t(with_run_columns({}, r.scenario));
  add_run_cells(std_t.row(), r.standard);
  write_text(dir + "/standard.dat", std_t.dat());
  const StudyScenario& sc = study_scenario(r.scenario);
  const AccuracyMeasure &mp = sc.measures[sc.tracked_position], &mo = sc.measures[sc.tracked_orientation];
  const auto thr = [&](const AccuracyMeasure& m) {
    return fmt::format("{}: {:g} {}", r.scenario == Scenario::square ? "Table I" : "threshold", m.threshold, m.unit());
  };
  const Figure fig = panel_row(
      fmt::format("{}: errors and QP effort for varying f, k and r; {} s runs, effort from parallel runs", sc.title,
                  r.duration_s),
      {frequency_panel(fig_t, std_t, fmt::format("(a) {} position", sc.tracked_task),
                       fmt::format("{}, max [{}]", mp.label, mp.unit()), "pos_max_{}_m", mp.stem() + "_max_" + mp.unit(),
                       mp.threshold, thr(mp)),
       frequency_panel(fig_t, std_t, fmt::format("(b) {} orientation", sc.tracked_task),
                       fmt::format("{}, max [{}]", mo.label, mo.unit()), "ori_max_{}_rad", mo.stem() + "_max_" + mo.unit(),
                       mo.threshold, thr(mo)),
       frequency_panel(fig_t, std_t, "(c) QP effort", "QP solve time per second of motion [ms/s]", "qp_ms_per_s_{}",
                       "qp_solve_ms_per_s", 0, "")});
  render_figure(fig, dir, "frequency");
  render_figure(gain_figure(r, gain_t), dir, "gain_search");
  write_summary(dir, "frequency", to_json(r));
}

FrequencyResult run_frequency_study(const StudyOptions& o) { return measure_and_write(o, measure_frequency, write_frequency); }

json to_json(const FrequencyResult& r) {
  json per_f = json::array();
  for (const auto& p : r.points) per_f.push_back(point_json(p));
  return {{"study", "frequency"},
          {"scenario", to_string(r.scenario)},
          {"figure", "frequency/frequency.png"},
          {"gain_figure", "frequency/gain_search.png"},
          {"quick", r.quick},
          {"duration_s", r.duration_s},
          {"robot", r.robot},
          {"max_update_ratio", r.max_update_ratio},
          {"frequencies", per_f},
          {"standard", to_json(r.standard)},
          {"table3_markdown", r.table3().markdown()}};
}

}  // namespace frugal::experiment

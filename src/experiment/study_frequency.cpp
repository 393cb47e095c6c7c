// The frequency study (paper Table III, Fig. 5), the search for the cheapest configuration that meets
// Table I, and the sequential re-measurement of its effort against the reference (the headline).
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <map>

#include "experiment/io.hpp"
#include "experiment/study_internal.hpp"

namespace frugal::experiment {

namespace fs = std::filesystem;
using nlohmann::json;
using namespace detail;

namespace {

// Control frequencies the cheapest search tries beyond Table III's (whose lowest are 50 and 25 Hz).
constexpr double kLowFrequencies_hz[] = {40, 30, 20, 15};
// The cheapest search sweeps r at every feasible control frequency up to this one.
constexpr double kSweptFrequencyMax_hz = 50;

double table_gain(double f_hz) {
  for (const auto& r : paper_table3())
    if (r.f_hz == f_hz) return r.k;
  return std::numeric_limits<double>::quiet_NaN();
}

struct GainSearch {
  double f_hz = 0, k_center = 0;
  std::map<double, RunSummary> tried;   // k -> run at r = 1
  std::map<double, RunConfig> configs;
  double k_best = 0, cost_best = std::numeric_limits<double>::infinity();
};

void pick_best(GainSearch& g) {
  g.cost_best = std::numeric_limits<double>::infinity();
  g.k_best = g.k_center;
  for (const auto& [k, s] : g.tried) {
    const double c = tracking_cost(s);
    if (c < g.cost_best) {
      g.cost_best = c;
      g.k_best = k;
    }
  }
}

// Hand-gain search at r = 1 for each frequency, as the paper did by hand: a coarse grid of factors of 2
// around the center (extended while the best sits on an edge), then refinement by √2 and ⁴√2.
std::vector<GainSearch> search_gains(const StudyOptions& o, const RunStore& store, const std::vector<double>& freqs,
                                     const std::vector<double>& centers, const std::string& label) {
  std::vector<GainSearch> gs(freqs.size());
  for (std::size_t i = 0; i < freqs.size(); ++i) {
    gs[i].f_hz = freqs[i];
    gs[i].k_center = centers[i];
  }
  auto run_gains = [&](const std::vector<std::vector<double>>& ks) {
    std::vector<RunConfig> configs;
    std::vector<std::size_t> owner;
    for (std::size_t i = 0; i < gs.size(); ++i)
      for (double k : ks[i]) {
        k = round_sig3(k);
        if (gs[i].tried.count(k)) continue;
        if (std::any_of(configs.begin(), configs.end(), [&](const RunConfig& c) {
              return c.controller.control_frequency_hz == gs[i].f_hz && c.controller.hand.gain == k;
            }))
          continue;
        configs.push_back(make_config(o, gs[i].f_hz, k, 1, false, 0, 0));
        owner.push_back(i);
      }
    const auto runs = batch(o, store, configs, label);
    for (std::size_t j = 0; j < configs.size(); ++j) {
      gs[owner[j]].tried[configs[j].controller.hand.gain] = runs[j];
      gs[owner[j]].configs[configs[j].controller.hand.gain] = configs[j];
    }
    for (auto& g : gs) pick_best(g);
  };
  std::vector<std::vector<double>> ks(gs.size());
  const std::vector<double> coarse = o.quick ? std::vector<double>{-1, 0, 1} : std::vector<double>{-2, -1, 0, 1, 2};
  for (std::size_t i = 0; i < gs.size(); ++i)
    for (double e : coarse) ks[i].push_back(gs[i].k_center * std::exp2(e));
  run_gains(ks);
  if (o.quick) return gs;
  for (int extension = 0; extension < 2; ++extension) {
    bool any = false;
    for (std::size_t i = 0; i < gs.size(); ++i) {
      ks[i].clear();
      auto& g = gs[i];
      if (!std::isfinite(g.cost_best)) continue;
      if (g.k_best == g.tried.begin()->first) ks[i].push_back(g.k_best / 2);
      else if (g.k_best == g.tried.rbegin()->first) ks[i].push_back(g.k_best * 2);
      any = any || !ks[i].empty();
    }
    if (!any) break;
    run_gains(ks);
  }
  for (double step : {0.5, 0.25}) {
    for (std::size_t i = 0; i < gs.size(); ++i) {
      ks[i].clear();
      if (!std::isfinite(gs[i].cost_best)) continue;
      ks[i] = {gs[i].k_best * std::exp2(-step), gs[i].k_best * std::exp2(step)};
    }
    run_gains(ks);
  }
  return gs;
}

int sweep_r_max(const StudyOptions& o, double f_hz) {
  if (o.quick) return std::min(3, o.max_update_ratio);
  // The paper's optimum stays near f/r ≈ 9 Hz; sweeping to f/r ≈ 3 Hz shows the degradation beyond it.
  return std::min(o.max_update_ratio, std::max(4, static_cast<int>(std::lround(f_hz / 3))));
}

json sweep_json(const SweepResult& s) {
  json j;
  j["hand_gain"] = s.base.controller.hand.gain;
  j["r"] = s.choice.r;
  j["update_frequency_hz"] = s.choice.r > 0 ? json(s.base.controller.control_frequency_hz / s.choice.r) : json(nullptr);
  j["highest_r_within"] = s.choice.highest_r;
  j["first_violation"] = s.choice.first_violation;
  j["highest_r_meeting_table1"] = s.highest_meeting_r;
  j["swept_r_max"] = s.configs.empty() ? 0 : s.configs.back().controller.update_ratio;
  for (std::size_t i = 0; i < s.runs.size(); ++i)
    if (s.configs[i].controller.update_ratio == s.choice.r) j["at_r"] = run_json(s.configs[i], s.runs[i]);
  return j;
}

bool same_options(const json& summary, const StudyOptions& o) {
  return summary.value("quick", !o.quick) == o.quick && summary.value("duration_s", -1.0) == o.duration_s &&
         summary.value("robot", std::string("?")) == o.robot && summary.value("max_update_ratio", -1) == o.max_update_ratio;
}

}  // namespace

json run_frequency_study(const StudyOptions& o) {
  validate(o);
  const std::string dir = study_dir(o, "frequency");
  const RunStore store = store_for(o, "frequency");
  const std::vector<double> freqs = o.quick ? std::vector<double>{200, 50} : std::vector<double>{200, 150, 100, 50, 25};
  std::vector<double> centers;
  for (double f : freqs) centers.push_back(table_gain(f));
  const auto gains = search_gains(o, store, freqs, centers, "gains");

  Table gain_t(with_run_columns({"f_hz", "k", "is_table_gain", "is_best", "tracking_cost"}));
  for (const auto& g : gains)
    for (const auto& [k, s] : g.tried) {
      gain_t.row().add(g.f_hz).add(k).add(k == g.k_center).add(k == g.k_best).add(tracking_cost(s));
      add_run_cells(gain_t, g.configs.at(k), s);
    }
  write_text(dir + "/gain_search.csv", gain_t.csv());
  write_text(dir + "/gain_search.dat", gain_t.dat());

  // r sweeps by the 5 % rule, with Table III's gain and with the searched one.
  std::vector<SweepSpec> specs;
  std::vector<std::pair<std::size_t, std::string>> spec_of;  // (frequency index, "table"/"tuned")
  for (std::size_t i = 0; i < freqs.size(); ++i) {
    specs.push_back({make_config(o, freqs[i], gains[i].k_center, 1, false, 0, 0), sweep_r_max(o, freqs[i])});
    spec_of.emplace_back(i, "table");
    if (gains[i].k_best != gains[i].k_center && std::isfinite(gains[i].cost_best)) {
      specs.push_back({make_config(o, freqs[i], gains[i].k_best, 1, false, 0, 0), sweep_r_max(o, freqs[i])});
      spec_of.emplace_back(i, "tuned");
    }
  }
  const auto sweeps = sweep_ratios(o, store, specs, SweepRule::FivePercent, "r sweeps");
  Table sweep_t(with_run_columns({"f_hz", "gain_source", "r", "within_5pct"}));
  for (std::size_t si = 0; si < sweeps.size(); ++si) {
    const auto& s = sweeps[si];
    for (std::size_t j = 0; j < s.runs.size(); ++j) {
      const auto p = ratio_point(s.runs[j]);
      const bool within = s.choice.limit_position_m > 0 && p.valid && p.hand_position_max_m <= s.choice.limit_position_m &&
                          p.hand_orientation_max_rad <= s.choice.limit_orientation_rad;
      sweep_t.row().add(freqs[spec_of[si].first]).add(spec_of[si].second).add(p.r).add(within);
      add_run_cells(sweep_t, s.configs[j], s.runs[j]);
    }
  }
  write_text(dir + "/ratio_sweeps.csv", sweep_t.csv());

  // The standard point (200 Hz, k = 18000, r = 1) for comparison, as in the paper's Fig. 5.
  const RunConfig standard_config = reference_config(o);
  const RunSummary standard = batch(o, store, std::vector<RunConfig>{standard_config}, "standard")[0];

  Table table3({"f_hz", "k_table", "r_table_gain", "f_u_table_gain_hz", "k_tuned", "r_tuned_gain", "f_u_tuned_gain_hz",
                "paper_k", "paper_r", "paper_f_u_hz"});
  Table fig_t({"f_hz", "k_table", "r_table", "pos_max_table_m", "ori_max_table_rad", "qp_ms_per_s_table", "k_tuned",
               "r_tuned", "pos_max_tuned_m", "ori_max_tuned_rad", "qp_ms_per_s_tuned", "meets_table", "meets_tuned"});
  json per_f = json::array();
  for (std::size_t i = 0; i < freqs.size(); ++i) {
    const SweepResult* table_sweep = nullptr;
    const SweepResult* tuned_sweep = nullptr;
    for (std::size_t si = 0; si < sweeps.size(); ++si) {
      if (spec_of[si].first != i) continue;
      (spec_of[si].second == "table" ? table_sweep : tuned_sweep) = &sweeps[si];
    }
    if (!tuned_sweep) tuned_sweep = table_sweep;  // the search kept Table III's gain
    PaperRow paper{};
    bool has_paper = false;
    for (const auto& row : paper_table3())
      if (row.f_hz == freqs[i]) {
        paper = row;
        has_paper = true;
      }
    auto fu = [&](const SweepResult* s) { return s->choice.r > 0 ? freqs[i] / s->choice.r : std::nan(""); };
    table3.row().add(freqs[i]).add(table_sweep->base.controller.hand.gain).add(table_sweep->choice.r).add(fu(table_sweep))
        .add(tuned_sweep->base.controller.hand.gain).add(tuned_sweep->choice.r).add(fu(tuned_sweep));
    if (has_paper) table3.add(paper.k).add(static_cast<int>(paper.r)).add(paper.f_u_hz);
    else table3.add_empty().add_empty().add_empty();
    auto at_r = [](const SweepResult* s) -> const RunSummary* {
      for (std::size_t j = 0; j < s->runs.size(); ++j)
        if (s->configs[j].controller.update_ratio == s->choice.r) return &s->runs[j];
      return nullptr;
    };
    const RunSummary* a = at_r(table_sweep);
    const RunSummary* b = at_r(tuned_sweep);
    fig_t.row().add(freqs[i]).add(table_sweep->base.controller.hand.gain).add(table_sweep->choice.r);
    if (a) fig_t.add(a->hand_position_m.max).add(a->hand_orientation_rad.max).add(a->qp_solve_ms_per_s);
    else fig_t.add_empty().add_empty().add_empty();
    fig_t.add(tuned_sweep->base.controller.hand.gain).add(tuned_sweep->choice.r);
    if (b) fig_t.add(b->hand_position_m.max).add(b->hand_orientation_rad.max).add(b->qp_solve_ms_per_s);
    else fig_t.add_empty().add_empty().add_empty();
    fig_t.add(a != nullptr && a->meets_accuracy).add(b != nullptr && b->meets_accuracy);

    json fj = {{"f_hz", freqs[i]},
               {"table_gain", sweep_json(*table_sweep)},
               {"tuned_gain", sweep_json(*tuned_sweep)},
               {"gain_search",
                {{"center", gains[i].k_center},
                 {"best", gains[i].k_best},
                 {"best_cost", nan_to_null(gains[i].cost_best)},
                 {"best_meets_accuracy",
                  gains[i].tried.count(gains[i].k_best) ? gains[i].tried.at(gains[i].k_best).meets_accuracy : false},
                 {"tried", json::array()}}}};
    for (const auto& [k, s] : gains[i].tried)
      fj["gain_search"]["tried"].push_back({{"k", k}, {"cost", nan_to_null(tracking_cost(s))}, {"fell", s.fell}});
    if (has_paper) fj["paper"] = {{"k", paper.k}, {"r", paper.r}, {"update_frequency_hz", paper.f_u_hz}};
    per_f.push_back(fj);
  }
  write_text(dir + "/table3.csv", table3.csv());
  write_text(dir + "/frequency.csv", fig_t.csv());
  write_text(dir + "/frequency.dat", fig_t.dat());
  Table std_t(with_run_columns({}));
  add_run_cells(std_t.row(), standard_config, standard);
  write_text(dir + "/standard.dat", std_t.dat());

  // Figure 5: errors and effort at each frequency's (k, r*), both gain choices, and the standard point.
  auto panel = [&](const std::string& title, const std::string& ylabel, const std::string& table_col,
                   const std::string& tuned_col, const std::string& std_col, double threshold, const std::string& thr) {
    Panel p;
    p.title = title;
    p.xlabel = "control frequency f [Hz]";
    p.ylabel = ylabel;
    p.logy = true;
    // Errors fall with f and sit under their threshold line; the effort rises with f, and an opaque
    // key at the top right would hide the standard point.
    p.key = threshold > 0 ? "top right" : "bottom right";
    p.series.push_back({"Table III gain, r* by the 5 % rule", "frequency.dat",
                        fmt::format("{}:{}", col(fig_t, "f_hz"), col(fig_t, table_col)), "linespoints", "lw 2 pt 7"});
    p.series.push_back({"searched gain, r*", "frequency.dat",
                        fmt::format("{}:{}", col(fig_t, "f_hz"), col(fig_t, tuned_col)), "linespoints", "lw 2 dt 2 pt 5"});
    p.series.push_back({"standard (200 Hz, r = 1)", "standard.dat",
                        fmt::format("{}:{}", col(std_t, "control_frequency_hz"), col(std_t, std_col)), "points",
                        "pt 9 ps 2.2 lc rgb '#000000'"});
    if (threshold > 0) p.thresholds.push_back({threshold, thr});
    p.commands.push_back("set xrange [0:225]");
    return p;
  };
  Figure fig;
  fig.cols = 3;
  fig.width_px = 1800;
  fig.height_px = 560;
  fig.title = fmt::format("Errors and QP effort for varying f, k and r (Table III); {} s runs, effort from parallel runs", o.duration_s);
  fig.panels = {panel("(a) hand position", "hand position error, max [m]", "pos_max_table_m", "pos_max_tuned_m",
                      "hand_position_max_m", kHandPositionThreshold_m, "Table I: 10^{-3} m"),
                panel("(b) hand orientation", "hand orientation error, max [rad]", "ori_max_table_rad",
                      "ori_max_tuned_rad", "hand_orientation_max_rad", kHandOrientationThreshold_rad,
                      "Table I: 10^{-3} rad"),
                panel("(c) QP effort", "QP solve time per second of motion [ms/s]", "qp_ms_per_s_table",
                      "qp_ms_per_s_tuned", "qp_solve_ms_per_s", 0, "")};
  figure(fig, dir, "frequency");

  // The gain search: tracking cost against k per frequency.
  Panel gp;
  gp.title = "Hand-gain search at r = 1 (cost = max(e_x,max / 1 mm, e_r,max / 1 mrad))";
  gp.xlabel = "hand gain k [1/s^2]";
  gp.ylabel = "tracking cost [-] (1 = at the Table I thresholds)";
  gp.logx = gp.logy = true;
  gp.key = "top left";
  for (double f : freqs)
    gp.series.push_back({fmt::format("f = {:g} Hz", f), "gain_search.dat",
                         fmt::format("(${} == {} ? ${} : 1/0):{}", col(gain_t, "f_hz"), f, col(gain_t, "k"),
                                     col(gain_t, "tracking_cost")),
                         "linespoints", "lw 2 pt 7"});
  gp.thresholds.push_back({1.0, "Table I thresholds"});
  Figure gfig;
  gfig.width_px = 1000;
  gfig.height_px = 600;
  gfig.panels = {gp};
  figure(gfig, dir, "gain_search");

  json summary = {{"study", "frequency"},
                  {"figure", "frequency/frequency.png"},
                  {"gain_figure", "frequency/gain_search.png"},
                  {"quick", o.quick},
                  {"duration_s", o.duration_s},
                  {"robot", o.robot},
                  {"max_update_ratio", o.max_update_ratio},
                  {"frequencies", per_f},
                  {"standard", run_json(standard_config, standard)},
                  {"table3_markdown", table3.markdown()}};
  write_json(dir + "/summary.json", summary);
  return summary;
}

json run_cheapest_search(const StudyOptions& o) {
  validate(o);
  const std::string dir = study_dir(o, "cheapest");
  const RunStore store = store_for(o, "cheapest");
  json freq;
  const std::string freq_path = study_dir(o, "frequency") + "/summary.json";
  if (fs::is_regular_file(freq_path)) {
    try {
      freq = json::parse(read_file(freq_path));
    } catch (const std::exception&) {
      freq = nullptr;
    }
  }
  if (freq.is_null() || !same_options(freq, o)) freq = run_frequency_study(o);

  struct Feasible {
    double f_hz, k;
  };
  std::vector<Feasible> feasible;
  std::vector<double> infeasible;
  for (const auto& fj : freq.at("frequencies")) {
    const auto& g = fj.at("gain_search");
    if (g.at("best_meets_accuracy").get<bool>()) feasible.push_back({fj.at("f_hz"), g.at("best")});
    else infeasible.push_back(fj.at("f_hz"));
  }
  std::sort(feasible.begin(), feasible.end(), [](const Feasible& a, const Feasible& b) { return a.f_hz < b.f_hz; });

  // Beyond the paper: control frequencies between and below Table III's lowest ones, each gain-searched
  // at r = 1 around k ∝ f² from the nearest feasible higher frequency (the discrete PD's stability
  // limit k·dt² scales so). A frequency is tried only above one that the study found infeasible.
  json extra = json::array();
  if (!o.quick && !feasible.empty()) {
    std::vector<double> study_fs;
    for (const auto& fj : freq.at("frequencies")) study_fs.push_back(fj.at("f_hz"));
    std::vector<double> fs_extra, centers;
    for (double f : kLowFrequencies_hz) {
      if (std::find(study_fs.begin(), study_fs.end(), f) != study_fs.end()) continue;
      if (std::any_of(infeasible.begin(), infeasible.end(), [&](double g) { return g >= f && g < feasible.back().f_hz; }))
        continue;  // a higher frequency already failed: lower ones will not meet Table I
      const Feasible* above = nullptr;
      for (const auto& c : feasible)
        if (c.f_hz > f && (!above || c.f_hz < above->f_hz)) above = &c;
      if (!above) continue;
      fs_extra.push_back(f);
      centers.push_back(round_sig3(above->k * (f / above->f_hz) * (f / above->f_hz)));
    }
    if (!fs_extra.empty()) {
      const auto gs = search_gains(o, store, fs_extra, centers, "low f gains");
      for (const auto& g : gs) {
        const bool meets = g.tried.count(g.k_best) && g.tried.at(g.k_best).meets_accuracy;
        extra.push_back({{"f_hz", g.f_hz}, {"k_center", g.k_center}, {"k_best", g.k_best}, {"meets_accuracy", meets},
                         {"best_cost", nan_to_null(g.cost_best)}});
        if (meets) feasible.push_back({g.f_hz, g.k_best});
      }
      std::sort(feasible.begin(), feasible.end(), [](const Feasible& a, const Feasible& b) { return a.f_hz < b.f_hz; });
    }
  }

  // Effort ≈ f × (cost of a warm, frozen solve) + (f / r) × (cost of a factorization), so the cheapest
  // configuration lies among the low feasible frequencies at the largest r that keeps Table I: sweep r at
  // every feasible f ≤ 50 Hz (at least the lowest two) (cold) up to max_update_ratio, as long as Table I
  // holds. Warm start changes the solver's path, not its optimum, so it is tried at the largest r that
  // met Table I and just below.
  std::size_t n_freqs = 1;
  if (!o.quick) {
    n_freqs = std::min<std::size_t>(2, feasible.size());
    while (n_freqs < feasible.size() && feasible[n_freqs].f_hz <= kSweptFrequencyMax_hz) ++n_freqs;
  }
  std::vector<SweepSpec> specs;
  for (std::size_t i = 0; i < feasible.size() && i < n_freqs; ++i)
    specs.push_back({make_config(o, feasible[i].f_hz, feasible[i].k, 1, false, 0, 0),
                     o.quick ? std::min(3, o.max_update_ratio) : o.max_update_ratio});
  auto sweeps = sweep_ratios(o, store, specs, SweepRule::TableI, "cheapest");
  // The gain that tracks best at r = 1 is not the one that tolerates the stalest matrices: where the
  // sweep stopped short of max_update_ratio, sweep again with the gain a factor √2 lower (more phase
  // margin in the discrete PD, so more room for stale G and C).
  if (!o.quick) {
    std::vector<SweepSpec> softer;
    for (const auto& sw : sweeps)
      if (sw.highest_meeting_r > 0 && sw.highest_meeting_r < o.max_update_ratio) {
        RunConfig c = sw.base;
        c.controller.hand.gain = round_sig3(c.controller.hand.gain / std::sqrt(2.0));
        softer.push_back({c, o.max_update_ratio});
      }
    const auto more = sweep_ratios(o, store, softer, SweepRule::TableI, "cheapest, k/√2");
    sweeps.insert(sweeps.end(), more.begin(), more.end());
  }
  std::vector<RunConfig> warm_configs;
  for (const auto& s : sweeps)
    for (int r = s.highest_meeting_r; r >= 1 && r > s.highest_meeting_r - (o.quick ? 2 : 3); --r) {
      RunConfig c = s.base;
      c.controller.update_ratio = r;
      c.controller.warm_start = true;
      warm_configs.push_back(c);
    }
  const auto warm_runs = batch(o, store, warm_configs, "warm start");

  struct Candidate {
    RunConfig config;
    RunSummary run;
  };
  std::vector<Candidate> all;
  Table t(with_run_columns({"r"}));
  auto consider = [&](const RunConfig& c, const RunSummary& s) {
    t.row().add(c.controller.update_ratio);
    add_run_cells(t, c, s);
    if (s.meets_accuracy) all.push_back({c, s});
  };
  for (const auto& s : sweeps)
    for (std::size_t j = 0; j < s.runs.size(); ++j) consider(s.configs[j], s.runs[j]);
  for (std::size_t j = 0; j < warm_runs.size(); ++j) consider(warm_configs[j], warm_runs[j]);
  write_text(dir + "/candidates.csv", t.csv());
  std::sort(all.begin(), all.end(), [](const Candidate& a, const Candidate& b) {
    return a.run.qp_solve_ms_per_s < b.run.qp_solve_ms_per_s;
  });
  // The best few by parallel-run effort go to the sequential headline; at most two per control frequency,
  // so that the timing noise of parallel runs cannot crowd out a frequency whose cost is close.
  const std::size_t n_top = o.quick ? 2 : 5, per_frequency = o.quick ? n_top : 2;
  json top = json::array();
  std::map<double, std::size_t> taken;
  for (std::size_t i = 0; i < all.size() && top.size() < n_top; ++i) {
    std::size_t& n = taken[all[i].config.controller.control_frequency_hz];
    if (n == per_frequency) continue;
    ++n;
    top.push_back({{"config", to_json(all[i].config)}, {"run", run_json(all[i].config, all[i].run)}});
  }
  json sweeps_json = json::array();
  for (const auto& sw : sweeps)
    sweeps_json.push_back({{"f_hz", sw.base.controller.control_frequency_hz},
                           {"hand_gain", sw.base.controller.hand.gain},
                           {"highest_r_meeting_table1", sw.highest_meeting_r},
                           {"swept_r_max", sw.configs.empty() ? 0 : sw.configs.back().controller.update_ratio}});
  json feasible_json = json::array();
  for (const auto& f : feasible) feasible_json.push_back({{"f_hz", f.f_hz}, {"hand_gain", f.k}});
  json summary = {{"study", "cheapest"},
                  {"criterion", "least QP solve time per second of motion among runs meeting all four Table I "
                                "thresholds (effort here from parallel runs; re-measured sequentially in the headline)"},
                  {"quick", o.quick},
                  {"duration_s", o.duration_s},
                  {"feasible_frequencies", feasible_json},
                  {"extra_frequencies", extra},
                  {"ratio_sweeps", sweeps_json},
                  {"runs_meeting_accuracy", all.size()},
                  {"candidates", top},
                  {"best", top.empty() ? json(nullptr) : top[0]}};
  write_json(dir + "/summary.json", summary);
  return summary;
}

json run_headline(const StudyOptions& o, const json& cheapest) {
  validate(o);
  const std::string dir = study_dir(o, "headline");
  const RunStore store((fs::path(dir) / "runs").string());
  std::vector<RunConfig> configs{reference_config(o)};
  std::vector<std::string> roles{"reference"};
  for (const auto& c : cheapest.at("candidates")) {
    configs.push_back(run_config_from_json(c.at("config")));
    roles.push_back(fmt::format("candidate {}", configs.size() - 1));
  }
  // One job, interleaved repetitions: every configuration sees the same machine state on average.
  std::vector<RunJob> jobs;
  for (int rep = 1; rep <= o.timing_repetitions; ++rep)
    for (const auto& c : configs) jobs.push_back(RunJob{c, fmt::format("{}_rep{}", run_key(c), rep), "", false});
  StudyOptions seq = o;
  seq.jobs = 1;
  const auto runs = batch(seq, store, jobs, "headline");

  Table t(with_run_columns({"repetition", "role"}));
  std::vector<std::vector<const RunSummary*>> by_config(configs.size());
  for (std::size_t i = 0; i < jobs.size(); ++i) {
    const std::size_t ci = i % configs.size();
    by_config[ci].push_back(&runs[i]);
    t.row().add(static_cast<int>(i / configs.size()) + 1).add(roles[ci]);
    add_run_cells(t, configs[ci], runs[i]);
  }
  write_text(dir + "/headline.csv", t.csv());

  auto describe = [&](std::size_t ci) {
    std::vector<double> qp, ctl;
    bool meets = true;
    for (const auto* s : by_config[ci]) {
      qp.push_back(s->qp_solve_ms_per_s);
      ctl.push_back(s->controller_ms_per_s);
      meets = meets && s->meets_accuracy;
    }
    json j = run_json(configs[ci], *by_config[ci].front());
    j["qp_solve_ms_per_s"] = median(qp);
    j["qp_solve_ms_per_s_repetitions"] = qp;
    j["controller_ms_per_s"] = median(ctl);
    j["controller_ms_per_s_repetitions"] = ctl;
    j["meets_accuracy"] = meets;
    j["role"] = roles[ci];
    return j;
  };
  const json reference = describe(0);
  json candidates = json::array();
  std::size_t best = 0;
  for (std::size_t ci = 1; ci < configs.size(); ++ci) {
    candidates.push_back(describe(ci));
    const json& c = candidates.back();
    if (c.at("meets_accuracy").get<bool>() &&
        (best == 0 || c.at("qp_solve_ms_per_s").get<double>() <
                          candidates[best - 1].at("qp_solve_ms_per_s").get<double>()))
      best = ci;
  }
  json summary = {{"study", "headline"},
                  {"method", fmt::format("sequential (one job), {} interleaved repetitions per configuration, medians; "
                                         "QP solve time (factorization when refreshed + solve) per second of motion",
                                         o.timing_repetitions)},
                  {"reference", reference},
                  {"candidates", candidates}};
  if (best > 0) {
    const json& c = candidates[best - 1];
    summary["cheapest"] = c;
    summary["cheapest_config"] = to_json(configs[best]);
    summary["effort_reduction"] = reference.at("qp_solve_ms_per_s").get<double>() / c.at("qp_solve_ms_per_s").get<double>();
    summary["meets_accuracy"] = c.at("meets_accuracy").get<bool>();
  } else {
    summary["cheapest"] = nullptr;
    summary["cheapest_config"] = nullptr;
    summary["effort_reduction"] = nullptr;
    summary["meets_accuracy"] = false;
  }
  write_json(dir + "/summary.json", summary);
  return summary;
}

}  // namespace frugal::experiment

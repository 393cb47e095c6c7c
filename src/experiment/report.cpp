#include "experiment/report.hpp"

#include <fmt/chrono.h>
#include <fmt/format.h>

#include <cctype>
#include <cmath>

namespace frugal::experiment {

namespace {

std::string or_dash(double x, const char* format_spec = "{:.3g}") {
  return std::isfinite(x) ? fmt::format(fmt::runtime(format_spec), x) : "–";
}

// 1 -> "1e0", 0.1 -> "1e-1": a decade as the paper writes it.
std::string decade(double x) { return fmt::format("1e{}", std::lround(std::log10(x))); }

std::string yes_no(bool b) { return b ? "yes" : "no"; }

std::string header(const AllResult& r) {
  const StudyOptions& o = r.options;
  const MachineInfo& m = r.machine;
  std::string s = "# frugal study report\n\n";
  s += fmt::format("Generated {:%Y-%m-%d %H:%M} UTC by `frugal study all{}` in {:.0f} s of wall time.\n\n",
                   fmt::gmtime(r.finished), o.quick ? " --quick" : "", r.wall_time_s);
  s += fmt::format("Machine: {} ({} logical CPUs), {} job(s) for the parallel sweeps. Build: {}, {}. "
                   "Every run is {} s of simulated motion (the square's lap is 4 s).\n\n",
                   m.cpu_model, m.logical_cpus, o.jobs, m.build, m.compiler, o.duration_s);
  return s;
}

// "6.52 (6.31–6.90)": a median with its range over the repetitions.
std::string spread_cell(const Spread& x) {
  return fmt::format("{} ({}–{})", or_dash(x.median), or_dash(x.min), or_dash(x.max));
}

std::string candidate_row(const TimedConfig& c, const Budget& budget) {
  std::string margins;
  for (std::size_t i = 0; i < budget.thresholds.size() && i < c.margins.size(); ++i)
    margins += fmt::format("{}{} {}", margins.empty() ? "" : ", ", budget.thresholds[i].measure,
                           std::isfinite(c.margins[i]) ? fmt::format("{:.0f} %", 100 * c.margins[i]) : "–");
  const int b = c.judgement.binding;
  return fmt::format("| {} | {} | {} | {} | {} | {} | {} |\n", c.role, describe(c.config), spread_cell(c.qp()),
                     spread_cell(c.controller()), c.meets_accuracy() ? "yes" : "no: " + c.judgement.failure, margins,
                     b >= 0 ? budget.thresholds[static_cast<std::size_t>(b)].measure : "–");
}

std::string remeasured_table(const HeadlineResult& h, const std::string& thresholds_name) {
  std::string s = "Re-measured configurations (ms per second of motion, median and min–max of the sequential repetitions; "
                  "margin: relative distance to each threshold, least over the repetitions):\n\n";
  s += "| role | configuration | QP ms/s | controller ms/s | meets " + thresholds_name + " | margins | binding |\n";
  s += "|---|---|---|---|---|---|---|\n";
  s += candidate_row(h.reference, h.budget);
  for (const auto& c : h.candidates) s += candidate_row(c, h.budget);
  return s;
}

// "18.3 (12.1–25.0)": a ratio of medians with the per-repetition ratio's range.
std::string ratio_cell(double ratio_of_medians, const Spread& per_repetition) {
  return fmt::format("{} ({}–{})", or_dash(ratio_of_medians, "{:.1f}"), or_dash(per_repetition.min, "{:.1f}"),
                     or_dash(per_repetition.max, "{:.1f}"));
}

std::string headline_section(const AllResult& all) {
  const HeadlineResult& h = all.headline;
  const TimedConfig* ch = h.cheapest();
  std::string s = "## Headline: effort at equal motion accuracy\n\n";
  s += h.method() + ". The reference is the standard controller on the solver's cold "
       "path: " + describe_standard() + " (G, C and their factorization refreshed every period), no warm start, default "
       "solver settings. The cheapest case is the tuner's (below): the configuration with the least whole-controller "
       "time per second of motion that meets all four Table I thresholds (maximum over the run) in every "
       "repetition.\n\n";
  s += "| | paper | frugal: median (min–max) |\n|---|---|---|\n";
  s += fmt::format("| reference configuration | {} | {} |\n", describe_standard(), describe(h.reference.config));
  s += fmt::format("| reference QP time per second of motion | {:g} ms | {} ms |\n", paper::kReferenceQp_ms_per_s,
                   spread_cell(h.reference.qp()));
  s += fmt::format("| reference whole-controller time per second of motion | – | {} ms |\n",
                   spread_cell(h.reference.controller()));
  s += fmt::format("| cheapest configuration meeting Table I | {:g} Hz, k = {:g}, r = {} | {} |\n",
                   paper::kCheapestFrequency_hz, paper::kCheapestHandGain, paper::kCheapestUpdateRatio,
                   ch ? describe(ch->config) : "none");
  s += fmt::format("| cheapest QP time per second of motion | {:g} ms | {} ms |\n", paper::kCheapestQp_ms_per_s,
                   ch ? spread_cell(ch->qp()) : "–");
  s += fmt::format("| cheapest whole-controller time per second of motion | – | {} ms |\n",
                   ch ? spread_cell(ch->controller()) : "–");
  s += fmt::format("| QP effort reduction (ratio of medians; per-repetition ratio's range) | > {:g} ({:g} / {:g} = {:.1f}) | "
                   "{} ({}–{}) |\n",
                   paper::kEffortReductionMoreThan, paper::kReferenceQp_ms_per_s, paper::kCheapestQp_ms_per_s,
                   paper::kReferenceQp_ms_per_s / paper::kCheapestQp_ms_per_s, or_dash(h.effort_reduction(), "{:.1f}"),
                   or_dash(h.qp_ratio().min, "{:.1f}"), or_dash(h.qp_ratio().max, "{:.1f}"));
  s += fmt::format("| whole-controller effort reduction | – | {} ({}–{}) |\n",
                   or_dash(h.controller_effort_reduction(), "{:.1f}"), or_dash(h.controller_ratio().min, "{:.1f}"),
                   or_dash(h.controller_ratio().max, "{:.1f}"));
  s += fmt::format("| cheapest meets Table I | yes | {} |\n", yes_no(all.meets_accuracy()));
  s += fmt::format("| reference meets Table I | yes | {} |\n\n", yes_no(h.reference.meets_accuracy()));
  if (ch) {
    const int b = ch->judgement.binding;
    s += fmt::format("The cheapest case's least margin to a threshold over its repetitions is {:.0f} % ({} binds).\n\n",
                     100 * ch->judgement.worst_margin,
                     b >= 0 ? h.budget.thresholds[static_cast<std::size_t>(b)].measure : "–");
  }
  s += remeasured_table(h, "Table I");
  s += fmt::format("\nTable I thresholds: hand position {} m, hand orientation {} rad, CoM {} m, posture {} m.\n"
                   "Effort figures elsewhere in this report come from runs executed in parallel and are indicative only; "
                   "only the table above is measured for comparison.\n\n",
                   decade(kHandPositionThreshold_m), decade(kHandOrientationThreshold_rad), decade(kComThreshold_m),
                   decade(kPostureThreshold_m));
  return s;
}

// Where a scenario's files sit relative to DIR: "" for the square, "walk/" for the walk.
std::string prefix_of(Scenario s) { return s == Scenario::square ? "" : std::string(to_string(s)) + "/"; }

// The sections' headings: "##" for the square's (the paper's), "###" inside another scenario's section.
std::string heading(Scenario s) { return s == Scenario::square ? "## " : "### "; }

std::string noise_section(const NoiseResult& n) {
  const StudyScenario& sc = study_scenario(n.scenario);
  const bool square = n.scenario == Scenario::square;
  const std::string pre = prefix_of(n.scenario);
  std::string s = heading(n.scenario) + (square ? "Motion accuracy against QP solution accuracy (paper Fig. 3)"
                                                : "Noise tolerance") +
                  "\n\n![noise](" + pre + "noise/noise.png)\n\n";
  s += fmt::format("Uniform noise U(−I_σ, +I_σ) on every component of the QP solution, {}, "
                   "{} seeds per level (one run at I_σ = 0, which is deterministic). Largest I_σ such that it and every "
                   "smaller level meet the threshold in every seed:\n\n",
                   describe(n.reference), n.seeds);
  const double all = paper::kNoiseMeetsAllUpTo, com = paper::kNoiseComMeetsUpTo;
  s += square ? "| objective | paper | frugal |\n|---|---|---|\n" : "| measure | threshold | frugal |\n|---|---|---|\n";
  for (std::size_t mi = 0; mi < sc.measures.size(); ++mi) {
    const AccuracyMeasure& m = sc.measures[mi];
    const std::string label = std::string(m.label).substr(0, std::string(m.label).find(" ["));
    const std::string ref = square ? decade(mi == 2 ? com : all)
                                   : fmt::format("{} {:g} {}", m.lower_bound ? "min >" : "max <", m.threshold, m.unit());
    s += fmt::format("| {} | {} | {} |\n", label, ref, or_dash(n.largest[mi], "{:g}"));
  }
  s += fmt::format("| all {} | {} | {} |\n\n", square ? "four" : "together", square ? decade(com) : "–",
                   or_dash(n.largest_all, "{:g}"));
  std::string fallen;
  for (const auto& run : n.runs)
    if (run.run.fell)
      fallen += fmt::format("- I_σ = {:g}, seed {}, fell at t = {:.2f} s\n", run.config.controller.noise,
                            run.config.controller.seed, run.run.fall_time_s);
  if (!fallen.empty())
    s += "Runs in which the robot fell (excluded from the error statistics, counted as not meeting):\n\n" + fallen + "\n";
  return s + fmt::format("Data: `{0}noise/noise.csv` (per level), `{0}noise/noise_runs.csv` (per run).\n\n", pre);
}

std::string ratio_section(const RatioResult& r) {
  const RatioChoice& c = r.choice;
  const StudyScenario& sc = study_scenario(r.scenario);
  const bool square = r.scenario == Scenario::square;
  const std::string pre = prefix_of(r.scenario);
  std::string s = heading(r.scenario) + (square ? "Updating the QP matrices less often (paper Fig. 4)"
                                                : "Updating the QP matrices less often: the update-ratio knee") +
                  "\n\n![ratio](" + pre + "ratio/ratio.png)\n\n";
  s += fmt::format("Rule: the highest r such that every swept r' ≤ r keeps both {} maxima (position, orientation) "
                   "within 5 % of those at r = 1; a run that fell or had a QP failure never qualifies, and an isolated "
                   "good r after a violation does not count.\n\n",
                   sc.tracked_task);
  const auto paper_cell = [&](const std::string& x) { return square ? x : std::string("–"); };
  s += "| | paper (square) | frugal |\n|---|---|---|\n";
  s += fmt::format("| highest r within 5 % | {} | {} |\n", paper_cell(std::to_string(paper::kUpdateRatio)), c.r);
  s += fmt::format("| update frequency f_u = f / r | {} | {} Hz |\n", paper_cell(fmt::format("{:g} Hz", paper::kUpdateFrequency_hz)),
                   or_dash(c.r > 0 ? paper::kStandardFrequency_hz / c.r : NAN));
  s += fmt::format("| QP effort reduction at that r (parallel runs) | {} | {} |\n",
                   paper_cell(fmt::format("> {:g}", paper::kRatioEffortReductionMoreThan)),
                   or_dash(r.effort_reduction(), "{:.1f}"));
  s += fmt::format("| highest r within 5 % anywhere in the sweep | – | {} |\n", c.highest_r);
  s += fmt::format("| first r outside 5 % | – | {} |\n",
                   c.first_violation > 0 ? std::to_string(c.first_violation) : "none swept");
  int meeting = 0;
  for (const auto& run : r.runs) {
    if (!run.run.meets_accuracy) break;
    meeting = run.config.controller.update_ratio;
  }
  s += fmt::format("| highest r with every r' ≤ r meeting {} | – | {} |\n\n", sc.thresholds_name, meeting);
  const std::vector<int> fallen = r.fallen_ratios();
  if (!fallen.empty()) s += fmt::format("The robot fell at r = [{}].\n\n", fmt::join(fallen, ","));
  return s + fmt::format("Data: `{}ratio/ratio.csv`.\n\n", pre);
}

std::string frequency_section(const FrequencyResult& f) {
  const StudyScenario& sc = study_scenario(f.scenario);
  const bool square = f.scenario == Scenario::square;
  const std::string pre = prefix_of(f.scenario);
  std::string s = heading(f.scenario) + (square ? "Lower control frequencies (paper Table III, Fig. 5)"
                                                : "Lower control frequencies: the frequency table") + "\n\n";
  s += fmt::format("Per control frequency, the {} gain at the search's centre ({}) and the gain found by searching at "
                   "r = 1 (factors of 2 around the centre, then √2 and ⁴√2 refinements; objective: the larger {} maximum "
                   "relative to its threshold), and for each the highest r by the 5 % rule.\n\n",
                   sc.tracked_task,
                   square ? "Table III's" : "the walk's foot gain, capped by the square's Table III gain at that f",
                   sc.tracked_task);
  s += f.table3().markdown() + "\n";
  s += fmt::format("![frequency]({0}frequency/frequency.png)\n\n![gain search]({0}frequency/gain_search.png)\n\n", pre);
  return s + fmt::format("Data: `{0}frequency/table3.csv`, `{0}frequency/gain_search.csv`, `{0}frequency/ratio_sweeps.csv`.\n\n",
                         pre);
}

std::string push_section(const PushResult& p);
std::string scenario_headline_section(const ScenarioStudies& w);
std::string cheapest_section(const CheapestResult& c, Scenario scenario);
std::string lever_table(const CheapestResult& c);

// A scenario's own section: its thresholds, then its studies.
std::string scenario_section(const ScenarioStudies& w) {
  const StudyScenario& sc = study_scenario(w.options.base.scenario);
  std::string s = fmt::format("## {} (beyond the paper)\n\n", sc.title);
  s[3] = static_cast<char>(std::toupper(static_cast<unsigned char>(s[3])));
  s += fmt::format("The same studies on {}: every run {:g} s of simulated motion ({} steps of the footstep plan and the "
                   "settle time; docs/walking.md), judged by {} (max below, or for the margin min above):\n\n",
                   sc.title, w.options.duration_s, w.options.base.walk.plan.steps, sc.thresholds_name);
  s += "| measure | threshold |\n|---|---|\n";
  for (const AccuracyMeasure& m : sc.measures)
    s += fmt::format("| `{}` | {} {:g} {} |\n", m.name, m.lower_bound ? "min >" : "max <", m.threshold, m.unit());
  s += "\nplus: not fallen, no QP failure, every step completed, stopped on both feet. The tracked task (the 5 % rule "
       "and the gain search) is the swing foot. Studies' wall time: " +
       fmt::format("{:.0f} s.\n\n", w.wall_time_s);
  if (w.gait) {
    const GaitResult& g = *w.gait;
    s += "### The walk seen from above, its feet and a step\n\n![top view](walk/gait/top.png)\n\n"
         "![feet](walk/gait/feet.png)\n\n";
    if (g.snapshot) s += fmt::format("![a step]({})\n\nFrames at t = {} s (the first step).\n\n", *g.snapshot,
                                     fmt::join(g.frame_times_s, ", "));
    else if (!g.snapshot_error.empty()) s += "Step snapshot not rendered: " + g.snapshot_error + "\n\n";
    s += fmt::format("Reference ({}): {}, {} of {} steps, meets the walking thresholds: {}.\n\n",
                     describe(g.reference.config), g.reference.run.fell ? "fell" : "stood",
                     g.reference.run.walk ? g.reference.run.walk->steps_completed : 0,
                     g.reference.run.walk ? g.reference.run.walk->steps_planned : 0,
                     yes_no(g.reference.run.meets_accuracy));
  }
  s += noise_section(w.noise) + ratio_section(w.ratio) + frequency_section(w.frequency);
  s += scenario_headline_section(w) + cheapest_section(w.cheapest, w.options.base.scenario);
  if (w.push) s += push_section(*w.push);
  return s;
}

std::string cheapest_section(const CheapestResult& c, Scenario scenario) {
  const StudyScenario& sc = study_scenario(scenario);
  const std::string pre = prefix_of(scenario);
  std::string s = heading(scenario) + "The cheapest configuration meeting " + sc.thresholds_name + "\n\n";
  s += "Found by the tuner (`frugal tune" + std::string(scenario == Scenario::square ? "" : " --scenario ") +
       (scenario == Scenario::square ? "" : sc.name) +
       "`, docs/tuning.md): coordinate descent from the reference, bisecting each lever toward its cheap end for the "
       "farthest value that still meets " + sc.thresholds_name + ", then a local search over combinations; "
       "minimized: the whole controller's time per second of motion (screened in parallel runs). Levers: ";
  for (std::size_t i = 0; i < c.levers.size(); ++i)
    s += fmt::format("{}{} ({} values{})", i ? ", " : "", c.levers[i].name, c.levers[i].grid.size(),
                     c.levers[i].cost_neutral ? ", cost-neutral" : "");
  s += fmt::format(". {} configurations evaluated in {:.0f} s.\n\n", c.points.size(), c.wall_s);
  if (!c.path.empty()) {
    s += "Each lever's move on the way from the reference (screened effort of the point reached):\n\n";
    s += "| lever | from | to | controller ms/s | QP ms/s | least margin |\n|---|---|---|---|---|---|\n";
    for (const auto& st : c.path) {
      const TunePoint& p = c.points[static_cast<std::size_t>(st.point)];
      s += fmt::format("| {} | {:g} | {:g} | {} | {} | {:.0f} % |\n", st.lever, st.from, st.to, or_dash(p.cost()),
                       or_dash(p.run.qp_solve_ms_per_s), 100 * p.judgement.worst_margin);
    }
    s += "\n";
  }
  s += lever_table(c);
  for (const auto& n : c.notes) s += "- " + n + "\n";
  if (!c.notes.empty()) s += "\n";
  s += fmt::format("![pareto]({0}cheapest/pareto.png)\n\nData: `{0}cheapest/candidates.csv`, `{0}cheapest/summary.json`, "
                   "the configuration `{0}cheapest/tuned.json` (for `frugal simulate --config`).\n\n",
                   pre);
  return s;
}

// Every lever with the accuracy and effort the tuner measured for it (screened runs, in parallel).
std::string lever_table(const CheapestResult& c) {
  const auto point = [&](int p) -> const TunePoint& { return c.points[static_cast<std::size_t>(p)]; };
  const auto value = [&](std::size_t L, int i) { return fmt::format("{:g}", c.levers[L].grid[static_cast<std::size_t>(i)]); };
  const auto binding = [&](const TunePoint& p) {
    return p.judgement.binding >= 0 ? c.budget.thresholds[static_cast<std::size_t>(p.judgement.binding)].measure
                                    : std::string("–");
  };
  std::string s =
      "Each lever as the search measured it (screened runs: indicative effort; accuracy as in the re-measurement): the "
      "points that moved it off its reference value, the farthest value at which one of them met the budget (the "
      "cheapest such point's whole-controller and QP ms per s of motion, least margin and binding threshold), the "
      "nearest value beyond that at which a point missed it and why, its move on the search path (controller ms/s "
      "before → after) and its value in the cheapest configuration:\n\n";
  s += "| lever | field | values | points | farthest value meeting | controller ms/s | QP ms/s | least margin (binding) | "
       "beyond it: missed | path move | cheapest |\n|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const LeverSummary& ls : lever_summaries(c)) {
    const Lever& lv = c.levers[ls.lever];
    std::string met = "none", ctrl = "–", qp = "–", margin = "–", miss = "–", move = "–";
    if (ls.farthest_met > 0) {
      const TunePoint& p = point(ls.farthest_met_point);
      met = value(ls.lever, ls.farthest_met);
      ctrl = or_dash(p.cost());
      qp = or_dash(p.run.qp_solve_ms_per_s);
      margin = fmt::format("{:.0f} % ({})", 100 * p.judgement.worst_margin, binding(p));
    }
    if (ls.first_miss_point >= 0) {
      const TunePoint& p = point(ls.first_miss_point);
      miss = fmt::format("{}: {}", value(ls.lever, p.at[ls.lever]),
                         p.judgement.failure.empty() ? "margin below --margin" : p.judgement.failure);
    }
    if (ls.path_step >= 0) {
      const TuneStep& st = c.path[static_cast<std::size_t>(ls.path_step)];
      const int before = ls.path_step == 0 ? 0 : c.path[static_cast<std::size_t>(ls.path_step - 1)].point;
      move = fmt::format("{:g} → {:g}: {} → {}", st.from, st.to, or_dash(point(before).cost()), or_dash(point(st.point).cost()));
    }
    s += fmt::format("| {} | `{}` | {} ({}{}) | {} | {} | {} | {} | {} | {} | {} | {:g} |\n", lv.name, lv.field,
                     lv.grid.size(), value(ls.lever, 0), lv.grid.size() > 1 ? " … " + value(ls.lever, static_cast<int>(lv.grid.size()) - 1) : "",
                     ls.screened, met, ctrl, qp, margin, miss, move, ls.cheapest_value);
  }
  return s + "\n";
}

std::string scenario_headline_section(const ScenarioStudies& w) {
  const StudyScenario& sc = study_scenario(w.options.base.scenario);
  const HeadlineResult& h = w.headline();
  const TimedConfig* ch = h.cheapest();
  std::string s = "### Headline: effort at equal accuracy\n\n";
  s += h.method() + fmt::format(
      ". The reference is the scenario's standard controller on the solver's cold path ({}, no warm start, default "
      "solver settings); the cheapest case is the tuner's (below): the least whole-controller time per second of "
      "motion meeting {} in every repetition. Measured as the square's headline, in the same invocation.\n\n",
      describe(h.reference.config), sc.thresholds_name);
  s += "| | median (min–max) |\n|---|---|\n";
  s += fmt::format("| reference | {} |\n", describe(h.reference.config));
  s += fmt::format("| reference QP ms per s of motion | {} |\n", spread_cell(h.reference.qp()));
  s += fmt::format("| reference whole-controller ms per s of motion | {} |\n", spread_cell(h.reference.controller()));
  s += fmt::format("| cheapest configuration meeting {} | {} |\n", sc.thresholds_name, ch ? describe(ch->config) : "none");
  s += fmt::format("| cheapest QP ms per s of motion | {} |\n", ch ? spread_cell(ch->qp()) : "–");
  s += fmt::format("| cheapest whole-controller ms per s of motion | {} |\n", ch ? spread_cell(ch->controller()) : "–");
  s += fmt::format("| QP effort reduction (ratio of medians; per-repetition range) | {} |\n",
                   ratio_cell(h.effort_reduction(), h.qp_ratio()));
  s += fmt::format("| whole-controller effort reduction | {} |\n",
                   ratio_cell(h.controller_effort_reduction(), h.controller_ratio()));
  s += fmt::format("| cheapest and reference meet {} | {} |\n\n", sc.thresholds_name, yes_no(w.meets_accuracy()));
  if (ch) {
    const int b = ch->judgement.binding;
    s += fmt::format("The cheapest case's least margin to a threshold over its repetitions is {:.0f} % ({} binds). ",
                     100 * ch->judgement.worst_margin,
                     b >= 0 ? h.budget.thresholds[static_cast<std::size_t>(b)].measure : "–");
  }
  s += fmt::format("Tuner and re-measurement: {:.0f} s of wall time, 1-minute load average {:.2f} before, {:.2f} after "
                   "(other processes on the machine inflate every timing).\n\n",
                   w.cheapest.wall_s, w.cheapest.load_before, w.cheapest.load_after);
  return s + remeasured_table(h, sc.thresholds_name) + "\n";
}

std::string square_section(const SquareResult& q) {
  std::string s = "## The hand's path (paper Fig. 6)\n\n![square](square/square.png)\n\n";
  if (q.snapshot) s += "![snapshot](square/snapshot.png)\n\n";
  else if (!q.snapshot_error.empty()) s += "Snapshot not rendered: " + q.snapshot_error + "\n\n";
  return s;
}

// "23.3 (116 N)": a limit impulse with its force; "–" when the case was not searched.
std::string limit_cell(const PushCase* c, std::size_t d) {
  if (!c || !c->searched()) return "–";
  const PushLimit& l = c->limits[d];
  std::string s = fmt::format("{:.3g} ({:.4g} N)", l.limit_impulse_Ns(), l.search.limit_N());
  if (!l.search.bracketed()) s += l.search.upper_N() < ForceSearch::kInf ? ", none survived" : ", no fall found";
  return s;
}

std::string push_notes(const PushCase& c, const std::vector<PushDirection>& directions) {
  std::string s;
  for (std::size_t d = 0; d < c.limits.size(); ++d) {
    const PushLimit& l = c.limits[d];
    const ForceTrial* at = l.search.at_limit();
    std::vector<std::string> notes;
    if (at && at->qp_failures > 0) notes.push_back(fmt::format("{} QP failures in the run at the limit", at->qp_failures));
    if (l.search.limit_without_qp_failure_N() < l.search.limit_N())
      notes.push_back(fmt::format("without any QP failure up to {:.4g} N", l.search.limit_without_qp_failure_N()));
    if (l.search.non_monotone())
      notes.push_back(fmt::format("NOT monotone in the force: the bisection's {:.4g} N, but a smaller force was not "
                                  "survived, so the limit stated is {:.4g} N",
                                  l.search.lower_N(), l.search.limit_N()));
    if (!notes.empty()) s += fmt::format("- {}, {}: {}\n", c.role, directions[d].label, fmt::join(notes, "; "));
  }
  return s;
}

// "12 % (96/800)": a run's share of QPs with an active inequality; "–" when not recorded.
std::string share_cell(const RunSummary& s) {
  const double x = active_inequality_share(s);
  if (std::isnan(x)) return "–";
  return fmt::format("{:.0f} % ({}/{})", 100 * x, s.active_set.periods_with_inequality, s.control_periods);
}

// Where the constraints bind: without a push, at the limit, and just above it, per case and direction.
std::string push_constraints_table(const PushResult& p) {
  std::string s = fmt::format(
      "Where the constraints bind (issue 19: unpushed, no inequality of the QP is ever active). Per run: the share of "
      "control periods whose QP had an inequality in its active set (friction, torque, joint-limit or force bounds), "
      "the most active inequalities in one QP, the most active-set changes in one solve (adds and drops, the "
      "equalities included when a solve starts cold), and the QP failures; over each run's {:g} s.\n\n",
      run_duration_s(p.options));
  s += "| configuration | direction | unpushed: active-inequality QPs | at the limit: active-inequality QPs | max active "
       "inequalities | max changes in a solve | QP failures | just above: outcome | active-inequality QPs | QP "
       "failures |\n|---|---|---|---|---|---|---|---|---|---|\n";
  for (const PushCase& c : p.cases) {
    if (!c.searched()) continue;
    for (std::size_t d = 0; d < c.limits.size(); ++d) {
      const PushLimit& l = c.limits[d];
      std::string at = "– | – | – | –", above = "– | – | –";
      if (l.at_limit) {
        const RunSummary& r = l.at_limit->run;
        at = fmt::format("{} | {} | {} | {}", share_cell(r), r.active_set.inequalities_max, r.active_set.changes_max,
                         r.qp_failures);
      }
      if (l.above_limit) {
        const RunSummary& r = l.above_limit->run;
        const std::string outcome = r.fell ? fmt::format("fell at {:.2f} s", r.fall_time_s) : "not back at rest";
        above = fmt::format("{:.4g} N, {} | {} | {}", l.above_limit->config.push->force_world_N.norm(), outcome,
                            share_cell(r), r.qp_failures);
      }
      s += fmt::format("| {} | {} | {} | {} | {} |\n", c.role, l.direction.label, share_cell(c.unpushed.run), at, above);
    }
  }
  return s + "\n";
}

// The solver settings of c that are not the defaults (what describe() leaves out), e.g. ", solver: at most 20
// active-set changes": the levers that never bind unpushed and may under a push.
std::string solver_note(const RunConfig& c) {
  const qp::Settings d;
  const qp::Settings& q = c.controller.qp;
  std::vector<std::string> parts;
  if (q.max_iterations != d.max_iterations) parts.push_back(fmt::format("at most {} active-set changes", q.max_iterations));
  if (q.feasibility_tol != d.feasibility_tol) parts.push_back(fmt::format("feasibility tolerance {:g}", q.feasibility_tol));
  if (parts.empty()) return "";
  return fmt::format(", solver: {}", fmt::join(parts, ", "));
}

// The robust choice of the push study (RobustChoice): what was screened, what was chosen, its limits and its
// effort, measured sequentially against the reference.
std::string robust_paragraph(const PushResult& p) {
  if (!p.robust) return "";
  const RobustChoice& c = *p.robust;
  std::string s = fmt::format(
      "Because the cheapest configuration keeps less than most of the margin, the least change toward the reference "
      "that keeps it was looked for along a path from the cheapest: the reference's solver settings (iteration limit, "
      "tolerances), then its update ratio down to 1, then its control frequency up to the reference's at r = 1 "
      "(gains ∝ f², every other field the cheapest's; {} points), by "
      "bisection (the last point first), each point screened by its unpushed run against the budget and one push "
      "per direction at {:.0f} % of the reference's limit force:\n\n"
      "| configuration | meets the budget unpushed |",
      c.path.size(), 100 * PushResult::kMostOfTheMargin);
  for (const PushDirection& d : p.directions) s += fmt::format(" {} |", d.label);
  s += "\n|---|---|";
  for (std::size_t d = 0; d < p.directions.size(); ++d) s += "---|";
  s += "\n";
  for (const RobustScreen& x : c.screened) {
    std::vector<std::string> cells;
    for (std::size_t d = 0; d < x.survived.size(); ++d)
      cells.push_back(x.survived[d] ? (x.qp_failures[d] ? fmt::format("survived ({} QP failures)", x.qp_failures[d]) : "survived")
                                    : "not survived");
    s += fmt::format("| {}{} | {} | {} |\n", describe(x.config), solver_note(x.config),
                     x.meets_budget ? "yes" : "no: " + x.failure,
                     fmt::join(cells, " | "));
  }
  s += "\n";
  const PushCase* robust = p.find("robust");
  if (c.chosen < 0 || !robust) {
    return s + "Not even the path's last point passed: the cheapest's other levers (warm start, model terms, its "
               "gains) give up the margin by themselves.\n\n";
  }
  const std::vector<double> ratios = p.margin_ratios("robust");
  std::vector<std::string> cells;
  for (std::size_t d = 0; d < p.directions.size(); ++d)
    cells.push_back(fmt::format("{} {} ({})", p.directions[d].label, limit_cell(robust, d), or_dash(ratios[d], "{:.2f}")));
  s += fmt::format("The first point of the path that passed, **{}{}**, searched in full: limit impulses [N·s] (over "
                   "the reference's) {}; it keeps at least {:.0f} % of the reference's limit impulse in every direction: "
                   "{}.\n\n",
                   describe(robust->config), solver_note(robust->config), fmt::join(cells, ", "), 100 * p.smallest_margin_ratio("robust"),
                   p.smallest_margin_ratio("robust") >= PushResult::kMostOfTheMargin ? "most of its margin"
                                                                                    : "NOT most of its margin");
  if (c.effort && !c.effort->candidates.empty()) {
    const HeadlineResult& h = *c.effort;
    const TimedConfig& t = h.candidates.front();
    const Spread qr = h.qp_ratio(), cr = h.controller_ratio();
    s += fmt::format("Its effort, re-measured as the headline is ({} sequential interleaved repetitions against the "
                     "reference): QP {:.3g} ({:.3g}–{:.3g}) ms and whole controller {:.3g} ({:.3g}–{:.3g}) ms per second "
                     "of motion, against the reference's {:.3g} and {:.3g}: reductions of {:.1f}× (per repetition "
                     "{:.1f}–{:.1f}×) on the QP and {:.1f}× ({:.1f}–{:.1f}×) on the whole controller{}.\n\n",
                     h.repetitions, t.qp().median, t.qp().min, t.qp().max, t.controller().median, t.controller().min,
                     t.controller().max, h.reference.qp().median, h.reference.controller().median, h.effort_reduction(),
                     qr.min, qr.max, h.controller_effort_reduction(), cr.min, cr.max,
                     h.cheapest() ? "" : " (it missed the budget in a repetition)");
  }
  return s;
}

std::string push_section(const PushResult& p) {
  const PushStudyOptions& o = p.options;
  const StandingGeometry& g = p.geometry;
  const Pendulum lip = g.pendulum();
  const PushCase *ref = p.find("reference"), *cheap = p.find("cheapest");
  const bool walk = o.scenario == "walk";
  const std::string pre = walk ? "walk/" : "";
  std::string s = walk ? "### Mid-step pushes of the walking robot\n\n![push limits](walk/push/limits.png)\n\n"
                       : "## Pushes on the standing robot (beyond the paper)\n\n![push limits](push/limits.png)\n\n";
  if (walk)
    s += fmt::format(
        "A constant horizontal force F on the torso (at its centre of mass, {:.3g} m above the stance sole) during "
        "T = {:g} s from t = {:g} s, inside the single support of the walk's middle step; each run is the whole walk. "
        "Survived: no fall, every step completed and stopped on both feet at the end (the walk's own rule; QP "
        "failures reported apart). The capture-point bound below is the standing formula on the single-support "
        "polygon (the stance sole) with the CoM where the unpushed walk has it at the push's start: the walking robot "
        "is not at rest and can step, so the bound says how far the stance foot alone would carry it, not the limit. "
        "The force search is the standing robot's (below). {} runs ({} executed by this invocation), {:.0f} s of wall "
        "time.\n\n",
        g.push_point_m.z() - g.support_height_m, o.duration_s, o.start_s, p.runs_total, p.runs_executed, p.wall_time_s);
  else s += fmt::format(
      "A constant horizontal force F on the torso (at its centre of mass, {:.3g} m above the soles) during T = {:g} s "
      "from t = {:g} s of the square; each run lasts {:g} s ({:g} s after the push). Survived: no fall in the run and "
      "back at rest at its end (CoM error + CoM speed / ω0 ≤ {:g} m, so that a robot still toppling slowly is not "
      "counted); QP failures are reported apart. Per direction, the force is bracketed by doubling or halving from the "
      "capture-point force through the CoM, bisected until the bracket is narrower than {:g} % of its lower end, and "
      "forces at [{}] × the limit are run again to check that the outcome is monotone in the force. Limits are "
      "impulses J = F·T. {} runs ({} executed by this invocation), {:.0f} s of wall time. Method and derivation: "
      "docs/pushes.md.\n\n",
      g.push_point_m.z() - g.support_height_m, o.duration_s, o.start_s, o.start_s + o.duration_s + o.recovery_s,
      o.recovery_s, kRecoveredOffset_m, 100 * o.resolution, fmt::join(o.check_fractions, ", "), p.runs_total,
      p.runs_executed, p.wall_time_s);
  s += fmt::format(
      "Capture-point bound (linear inverted pendulum, centre of pressure at the support polygon's edge during the push): "
      "J_max = m ω0 d · ω0T / (1 − e^(−ω0T)) with m = {:.4g} kg, CoM {:.3g} m above the soles (ω0 = {:.3g} 1/s), d the "
      "distance from the CoM's ground projection to the edge of the polygon of the sole corners; at the torso's height "
      "(z_f / z_c = {:.3g}, constant angular momentum) it is divided by z_f / z_c.\n\n",
      g.mass_kg, lip.com_height_m, lip.omega0(), g.push_height_ratio());
  s += "| direction | d [m] | bound through the CoM [N·s] | bound at the torso's height [N·s] | reference limit [N·s] | "
       "reference / bound at the torso's height | cheapest limit [N·s] | cheapest / reference |\n";
  s += "|---|---|---|---|---|---|---|---|\n";
  const std::vector<double> ratios = p.margin_ratios();
  for (std::size_t d = 0; d < p.directions.size(); ++d) {
    const PushBound& b = p.bounds[d];
    const double ref_J = ref && ref->searched() ? ref->limits[d].limit_impulse_Ns() : NAN;
    s += fmt::format("| {} ({}) | {} | {} | {} | {} | {} | {} | {} |\n", p.directions[d].label, p.directions[d].name,
                     or_dash(b.edge_distance_m), or_dash(b.impulse_Ns), or_dash(b.impulse_at_push_height_Ns),
                     limit_cell(ref, d), or_dash(ref_J / b.impulse_at_push_height_Ns, "{:.2f}"), limit_cell(cheap, d),
                     or_dash(ratios[d], "{:.2f}"));
  }
  s += "\n";
  for (const PushCase* c : {ref, cheap})
    if (c) s += fmt::format("- {}: {}{}\n", c->role, describe(c->config), solver_note(c->config));
  if (!cheap) s += fmt::format("- cheapest: none (no configuration met {})\n", walk ? "the walking thresholds" : "Table I");
  for (const PushCase* c : {ref, cheap})
    if (c && !c->searched())
      s += fmt::format("- the {} did not stay at rest without a push: not searched\n", c->role);
  std::string notes;
  for (const PushCase* c : {ref, cheap})
    if (c) notes += push_notes(*c, p.directions);
  s += "\n";
  if (!notes.empty()) s += "Notes:\n\n" + notes + "\n";
  if (cheap && cheap->searched() && ref && ref->searched()) {
    const double m = p.smallest_margin_ratio();
    s += fmt::format("The cheapest configuration keeps at least {:.0f} % of the reference's limit impulse in every "
                     "direction: {} (most = at least {:.0f} %).\n\n",
                     100 * m, p.cheapest_keeps_most_of_the_margin() ? "most of its margin" : "NOT most of its margin",
                     100 * PushResult::kMostOfTheMargin);
  }
  s += robust_paragraph(p);
  s += push_constraints_table(p);
  s += fmt::format("![CoM and capture point at the limits]({}push/com.png)\n\n", pre);
  return s + fmt::format("Data: `{0}push/limits.csv` (per configuration and direction), `{0}push/trials.csv` (every "
                         "run).\n\n",
                         pre);
}

}  // namespace

std::string report_markdown(const AllResult& r) {
  return header(r) + headline_section(r) + balance_markdown(r.balance) + noise_section(r.noise) + ratio_section(r.ratio) +
         frequency_section(r.frequency) + cheapest_section(r.cheapest, Scenario::square) + square_section(r.square) +
         push_section(r.push) + (r.walk ? scenario_section(*r.walk) : std::string());
}

}  // namespace frugal::experiment

#include "experiment/report.hpp"

#include <fmt/chrono.h>
#include <fmt/format.h>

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

std::string candidate_row(const TimedConfig& c) {
  const RunSummary& s = c.repetitions.front();
  return fmt::format("| {} | {} | {} | {} | {} | {} | {} | {} |\n", c.role, describe(c.config), or_dash(c.qp_median()),
                     or_dash(c.controller_median()), or_dash(s.hand_position_m.max), or_dash(s.hand_orientation_rad.max),
                     or_dash(s.com_m.max), or_dash(s.posture_m.max));
}

std::string headline_section(const AllResult& all) {
  const HeadlineResult& h = all.headline;
  const TimedConfig* ch = h.cheapest();
  std::string s = "## Headline: QP effort at equal motion accuracy\n\n";
  s += h.method() + ". The reference is the standard controller on the solver's cold "
       "path: " + describe_standard() + " (G, C and their factorization refreshed every period), no warm start, default "
       "solver settings. The cheapest case is the configuration with the least QP time per second of motion that "
       "meets all four Table I thresholds (maximum over the run), found by the search below.\n\n";
  s += "| | paper | frugal |\n|---|---|---|\n";
  s += fmt::format("| reference configuration | {} | {} |\n", describe_standard(), describe(h.reference.config));
  s += fmt::format("| reference QP time per second of motion | {:g} ms | {} ms |\n", paper::kReferenceQp_ms_per_s,
                   or_dash(h.reference.qp_median()));
  s += fmt::format("| cheapest configuration meeting Table I | {:g} Hz, k = {:g}, r = {} | {} |\n",
                   paper::kCheapestFrequency_hz, paper::kCheapestHandGain, paper::kCheapestUpdateRatio,
                   ch ? describe(ch->config) : "none");
  s += fmt::format("| cheapest QP time per second of motion | {:g} ms | {} ms |\n", paper::kCheapestQp_ms_per_s,
                   ch ? or_dash(ch->qp_median()) : "–");
  s += fmt::format("| effort reduction | > {:g} ({:g} / {:g} = {:.1f}) | {} |\n", paper::kEffortReductionMoreThan,
                   paper::kReferenceQp_ms_per_s, paper::kCheapestQp_ms_per_s,
                   paper::kReferenceQp_ms_per_s / paper::kCheapestQp_ms_per_s, or_dash(h.effort_reduction(), "{:.1f}"));
  s += fmt::format("| cheapest meets Table I | yes | {} |\n", yes_no(all.meets_accuracy()));
  s += fmt::format("| reference meets Table I | yes | {} |\n\n", yes_no(h.reference.meets_accuracy()));
  s += "Re-measured candidates (medians of the sequential repetitions):\n\n";
  s += "| role | configuration | QP ms/s | controller ms/s | e_x max [m] | e_r max [rad] | CoM max [m] | posture max [m] |\n";
  s += "|---|---|---|---|---|---|---|---|\n";
  s += candidate_row(h.reference);
  for (const auto& c : h.candidates) s += candidate_row(c);
  s += fmt::format("\nTable I thresholds: hand position {} m, hand orientation {} rad, CoM {} m, posture {} m.\n"
                   "Effort figures elsewhere in this report come from runs executed in parallel and are indicative only; "
                   "only the table above is measured for comparison.\n\n",
                   decade(kHandPositionThreshold_m), decade(kHandOrientationThreshold_rad), decade(kComThreshold_m),
                   decade(kPostureThreshold_m));
  return s;
}

std::string noise_section(const NoiseResult& n) {
  std::string s = "## Motion accuracy against QP solution accuracy (paper Fig. 3)\n\n![noise](noise/noise.png)\n\n";
  s += fmt::format("Uniform noise U(−I_σ, +I_σ) on every component of the QP solution, {}, "
                   "{} seeds per level (one run at I_σ = 0, which is deterministic). Largest I_σ such that it and every "
                   "smaller level meet the threshold in every seed:\n\n",
                   describe_standard(), n.seeds);
  const double all = paper::kNoiseMeetsAllUpTo, com = paper::kNoiseComMeetsUpTo;
  s += "| objective | paper | frugal |\n|---|---|---|\n";
  const char* names[] = {"hand position", "hand orientation", "CoM", "posture"};
  for (std::size_t mi = 0; mi < 4; ++mi)
    s += fmt::format("| {} | {} | {} |\n", names[mi], decade(mi == 2 ? com : all), or_dash(n.largest[mi], "{:g}"));
  s += fmt::format("| all four | {} | {} |\n\n", decade(com), or_dash(n.largest_all, "{:g}"));
  std::string fallen;
  for (const auto& run : n.runs)
    if (run.run.fell)
      fallen += fmt::format("- I_σ = {:g}, seed {}, fell at t = {:.2f} s\n", run.config.controller.noise,
                            run.config.controller.seed, run.run.fall_time_s);
  if (!fallen.empty())
    s += "Runs in which the robot fell (excluded from the error statistics, counted as not meeting):\n\n" + fallen + "\n";
  return s + "Data: `noise/noise.csv` (per level), `noise/noise_runs.csv` (per run).\n\n";
}

std::string ratio_section(const RatioResult& r) {
  const RatioChoice& c = r.choice;
  std::string s = "## Updating the QP matrices less often (paper Fig. 4)\n\n![ratio](ratio/ratio.png)\n\n";
  s += "Rule: the highest r such that every swept r' ≤ r keeps both hand maxima within 5 % of those at r = 1; a run "
       "that fell or had a QP failure never qualifies, and an isolated good r after a violation does not count.\n\n";
  s += "| | paper | frugal |\n|---|---|---|\n";
  s += fmt::format("| highest r within 5 % | {} | {} |\n", paper::kUpdateRatio, c.r);
  s += fmt::format("| update frequency f_u = f / r | {:g} Hz | {} Hz |\n", paper::kUpdateFrequency_hz,
                   or_dash(c.r > 0 ? paper::kStandardFrequency_hz / c.r : NAN));
  s += fmt::format("| QP effort reduction at that r (parallel runs) | > {:g} | {} |\n",
                   paper::kRatioEffortReductionMoreThan, or_dash(r.effort_reduction(), "{:.1f}"));
  s += fmt::format("| highest r within 5 % anywhere in the sweep | – | {} |\n", c.highest_r);
  s += fmt::format("| first r outside 5 % | – | {} |\n\n",
                   c.first_violation > 0 ? std::to_string(c.first_violation) : "none swept");
  const std::vector<int> fallen = r.fallen_ratios();
  if (!fallen.empty()) s += fmt::format("The robot fell at r = [{}].\n\n", fmt::join(fallen, ","));
  return s + "Data: `ratio/ratio.csv`.\n\n";
}

std::string frequency_section(const FrequencyResult& f) {
  std::string s = "## Lower control frequencies (paper Table III, Fig. 5)\n\n";
  s += "Per control frequency, the hand gain of Table III and the gain found by searching at r = 1 (factors of 2 "
       "around Table III's value, then √2 and ⁴√2 refinements; objective: the larger hand maximum relative to its "
       "Table I threshold), and for each the highest r by the 5 % rule.\n\n";
  s += f.table3().markdown() + "\n";
  s += "![frequency](frequency/frequency.png)\n\n![gain search](frequency/gain_search.png)\n\n";
  return s + "Data: `frequency/table3.csv`, `frequency/gain_search.csv`, `frequency/ratio_sweeps.csv`.\n\n";
}

std::string cheapest_section(const CheapestResult& c) {
  std::string s = "## The cheapest configuration meeting Table I\n\n";
  s += "Beyond the paper: the frequencies of Table III plus 40, 30, 20 and 15 Hz (gain searched at r = 1, centered "
       "on k ∝ f² from the nearest feasible higher frequency), r swept cold at every feasible frequency up to 50 Hz "
       "(at least the two lowest), up to the largest r for which every r' ≤ r meets all four Table I thresholds (not "
       "only the 5 % rule), again with the gain √2 lower where r stayed below the sweep's end, then warm start of the "
       "active set at that r and just below. Every run samples the servo references at the servo rate "
       "(docs/controller.md), the reference included.\n\n";
  s += "| f [Hz] | hand gain k (searched) |\n|---|---|\n";
  for (const auto& f : c.feasible) s += fmt::format("| {:g} | {:g} |\n", f.f_hz, f.hand_gain);
  if (!c.sweeps.empty()) {
    s += "\n| f [Hz] | k | highest r meeting Table I | swept up to r |\n|---|---|---|---|\n";
    for (const auto& sw : c.sweeps)
      s += fmt::format("| {:g} | {:g} | {} | {} |\n", sw.base.controller.control_frequency_hz,
                       sw.base.controller.hand.gain, sw.highest_meeting_r, sw.swept_r_max());
  }
  s += fmt::format("\n{} runs met all four thresholds; the best {} by parallel-run effort (at most two per frequency) "
                   "were re-measured above. Data: `cheapest/candidates.csv`.\n\n",
                   c.meeting.size(), c.candidates.size());
  return s;
}

std::string square_section(const SquareResult& q) {
  std::string s = "## The hand's path (paper Fig. 6)\n\n![square](square/square.png)\n\n";
  if (q.snapshot) s += "![snapshot](square/snapshot.png)\n\n";
  else if (!q.snapshot_error.empty()) s += "Snapshot not rendered: " + q.snapshot_error + "\n\n";
  return s;
}

}  // namespace

std::string report_markdown(const AllResult& r) {
  return header(r) + headline_section(r) + noise_section(r.noise) + ratio_section(r.ratio) +
         frequency_section(r.frequency) + cheapest_section(r.cheapest) + square_section(r.square);
}

}  // namespace frugal::experiment

// The square study (paper Fig. 6), `all` (every study, DIR/summary.json and DIR/report.md) and dispatch.
#include <fmt/chrono.h>
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <filesystem>

#include "experiment/io.hpp"
#include "experiment/study_internal.hpp"
#include "model/robot_description.hpp"
#include "sim/simulator.hpp"

namespace frugal::experiment {

namespace fs = std::filesystem;
using nlohmann::json;
using namespace detail;

namespace {

struct Path2 {
  std::vector<double> t, ref_y, ref_z, hand_y, hand_z, e_x;
  std::vector<Eigen::Vector3d> ref, hand;
};

Path2 read_trajectory(const std::string& path) {
  Path2 p;
  const auto rows = read_csv(path);
  auto num = [&](const std::map<std::string, std::string>& r, const char* key) {
    const auto it = r.find(key);
    if (it == r.end()) throw std::runtime_error(fmt::format("{}: no column '{}'", path, key));
    return std::stod(it->second);
  };
  for (const auto& r : rows) {
    p.t.push_back(num(r, "t_s"));
    p.ref_y.push_back(num(r, "ref_y_m"));
    p.ref_z.push_back(num(r, "ref_z_m"));
    p.hand_y.push_back(num(r, "hand_y_m"));
    p.hand_z.push_back(num(r, "hand_z_m"));
    p.e_x.push_back(num(r, "e_hand_position_m"));
    p.ref.emplace_back(num(r, "ref_x_m"), p.ref_y.back(), p.ref_z.back());
    p.hand.emplace_back(num(r, "hand_x_m"), p.hand_y.back(), p.hand_z.back());
  }
  if (rows.empty()) throw std::runtime_error(path + ": no samples");
  return p;
}

std::string path_dat(const Path2& p) {
  Table t({"t_s", "ref_y_m", "ref_z_m", "hand_y_m", "hand_z_m", "e_hand_position_m"});
  for (std::size_t i = 0; i < p.t.size(); ++i)
    t.row().add(p.t[i]).add(p.ref_y[i]).add(p.ref_z[i]).add(p.hand_y[i]).add(p.hand_z[i]).add(p.e_x[i]);
  return t.dat();
}

std::vector<Eigen::Vector3d> subsample(const std::vector<Eigen::Vector3d>& v, std::size_t max_points) {
  if (v.size() <= max_points) return v;
  std::vector<Eigen::Vector3d> out;
  const double step = static_cast<double>(v.size() - 1) / (max_points - 1);
  for (std::size_t i = 0; i < max_points; ++i) out.push_back(v[static_cast<std::size_t>(std::round(i * step))]);
  return out;
}

std::string describe_config(const json& j) {
  if (j.is_null()) return "none";
  return fmt::format("{:g} Hz, k = {:g}, r = {}{}", j.at("control_frequency_hz").get<double>(), j.at("hand_gain").get<double>(),
                     j.at("update_ratio").get<int>(), j.value("warm_start", false) ? ", warm start" : "");
}

std::string fmt_or_dash(const json& j, const char* format_spec = "{:.3g}") {
  if (!j.is_number()) return "–";
  return fmt::format(fmt::runtime(format_spec), j.get<double>());
}

}  // namespace

json run_square_study(const StudyOptions& o, const json& cheapest_config) {
  validate(o);
  const std::string dir = study_dir(o, "square");
  json cheapest = cheapest_config;
  std::string source = "given";
  if (cheapest.is_null()) {
    const std::string top = o.out_dir + "/summary.json";
    if (fs::is_regular_file(top)) {
      try {
        const json s = json::parse(read_file(top));
        if (s.contains("cheapest_config") && !s["cheapest_config"].is_null()) {
          cheapest = s["cheapest_config"];
          source = top;
        }
      } catch (const std::exception&) {
      }
    }
  }
  if (cheapest.is_null()) {
    const json c = run_cheapest_search(o);
    if (!c.at("best").is_null()) {
      cheapest = c.at("best").at("config");
      source = "cheapest search (effort from parallel runs)";
    }
  }
  // Own store, no sharing: these runs must leave their trajectory files here.
  const RunStore store((fs::path(dir) / "runs").string());
  std::vector<RunJob> jobs;
  std::vector<std::string> names{"reference"};
  jobs.push_back(RunJob{reference_config(o), "", dir + "/reference", true});
  if (!cheapest.is_null()) {
    jobs.push_back(RunJob{run_config_from_json(cheapest), "", dir + "/cheapest", true});
    names.push_back("cheapest");
  }
  for (auto& j : jobs) j.cache = fs::is_regular_file(j.out_dir + "/trajectory.csv");
  const auto runs = batch(o, store, jobs, "square");

  std::vector<Path2> paths;
  for (std::size_t i = 0; i < jobs.size(); ++i) {
    paths.push_back(read_trajectory(jobs[i].out_dir + "/trajectory.csv"));
    write_text(dir + "/" + names[i] + ".dat", path_dat(paths.back()));
  }
  const std::string cheap_label =
      jobs.size() > 1 ? fmt::format("cheapest ({:g} Hz, k = {:g}, r = {}{})", jobs[1].config.controller.control_frequency_hz,
                                    jobs[1].config.controller.hand_gain, jobs[1].config.controller.update_ratio,
                                    jobs[1].config.controller.warm_start ? ", warm" : "")
                      : "";
  Panel yz;
  yz.title = "left hand in the y–z plane";
  yz.xlabel = "y [m] (world)";
  yz.ylabel = "z [m] (world)";
  yz.key = "inside center center";  // the square's empty middle: an outside key hid the x label
  yz.commands = {"set size ratio -1", "set format x '%.2f'", "set format y '%.2f'"};
  yz.series.push_back({"desired square", "reference.dat", "2:3", "lines", "lw 5 lc rgb '#66bb66'"});
  yz.series.push_back({"reference (200 Hz, k = 18000, r = 1)", "reference.dat", "4:5", "lines", "lw 2 lc rgb '#1f77b4'"});
  if (jobs.size() > 1) yz.series.push_back({cheap_label, "cheapest.dat", "4:5", "lines", "lw 2 dt 2 lc rgb '#d62728'"});
  Panel ex;
  ex.title = "hand position error over time";
  ex.xlabel = "time t [s]";
  ex.ylabel = "hand position error e_x [m]";
  ex.logy = true;
  ex.key = "inside top right";
  ex.commands = {"set yrange [*:1e-1]"};  // room above the 1e-3 threshold for the key
  ex.series.push_back({"reference", "reference.dat", "1:6", "lines", "lw 2 lc rgb '#1f77b4'"});
  if (jobs.size() > 1) ex.series.push_back({cheap_label, "cheapest.dat", "1:6", "lines", "lw 2 lc rgb '#d62728'"});
  ex.thresholds.push_back({kHandPositionThreshold_m, "Table I: 10^{-3} m"});
  Figure fig;
  fig.cols = 2;
  fig.width_px = 1500;
  fig.height_px = 700;
  fig.title = "Left hand motion (paper Fig. 6)";
  fig.panels = {yz, ex};
  figure(fig, dir, "square");

  json summary = {{"study", "square"}, {"figure", "square/square.png"}, {"cheapest_source", source}};
  summary["reference"] = run_json(jobs[0].config, runs[0]);
  summary["cheapest"] = jobs.size() > 1 ? run_json(jobs[1].config, runs[1]) : json(nullptr);
  // Deviation between the two hand paths (same time grid only when the frequencies agree).
  if (o.render_snapshot) {
    try {
      const auto robot = model::load_robot_description(o.robot.empty() ? model::default_robot_path() : o.robot);
      sim::Simulator simulator(robot);
      simulator.reset_to_nominal();
      sim::RenderOptions ro;
      ro.polyline = subsample(paths[0].ref, 200);
      ro.trace = subsample(paths.back().hand, 400);
      Eigen::Vector3d center = Eigen::Vector3d::Zero();
      for (const auto& p : ro.polyline) center += p;
      center /= static_cast<double>(ro.polyline.size());
      ro.lookat = Eigen::Vector3d(center.x(), center.y(), 0.5 * (center.z() + 0.9));
      ro.distance_m = 2.6;
      const std::string png = dir + "/snapshot.png";
      sim::render_png(robot, simulator.q(), ro, png);
      summary["snapshot"] = "square/snapshot.png";
    } catch (const std::exception& e) {
      summary["snapshot"] = nullptr;
      summary["snapshot_error"] = e.what();
      fmt::print(stderr, "frugal: snapshot skipped: {}\n", e.what());
    }
  } else {
    summary["snapshot"] = nullptr;
  }
  write_json(dir + "/summary.json", summary);
  return summary;
}

json run_all_studies(const StudyOptions& o) {
  validate(o);
  const auto t0 = std::chrono::steady_clock::now();
  const json noise = run_noise_study(o);
  const json ratio = run_ratio_study(o);
  const json freq = run_frequency_study(o);
  const json cheapest = run_cheapest_search(o);
  if (cheapest.at("candidates").empty())
    log_line(o, "frugal: no configuration met all four Table I thresholds; the headline has no cheapest case");
  const json headline = run_headline(o, cheapest);
  const json square = run_square_study(o, headline.at("cheapest_config"));
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const MachineInfo m = machine_info();

  json summary;
  summary["effort_reduction"] = headline.at("effort_reduction");
  summary["reference"] = headline.at("reference");
  summary["cheapest"] = headline.at("cheapest");
  summary["cheapest_config"] = headline.at("cheapest_config");
  summary["meets_accuracy"] = headline.at("meets_accuracy").get<bool>() &&
                              headline.at("reference").at("meets_accuracy").get<bool>();
  summary["reference_meets_accuracy"] = headline.at("reference").at("meets_accuracy");
  summary["method"] = headline.at("method");
  summary["paper"] = {{"reference_qp_ms_per_s", 91.9},
                      {"cheapest_qp_ms_per_s", 3.3},
                      {"effort_reduction", 91.9 / 3.3},
                      {"cheapest", {{"control_frequency_hz", 50}, {"hand_gain", 1150}, {"update_ratio", 5}}},
                      {"cpu", "Intel Core i7-13800H"}};
  summary["machine"] = {{"cpu", m.cpu_model}, {"logical_cpus", m.logical_cpus}, {"build", m.build},
                        {"compiler", m.compiler}, {"jobs", o.jobs}};
  summary["options"] = {{"quick", o.quick}, {"seeds", o.seeds}, {"duration_s", o.duration_s},
                        {"timing_repetitions", o.timing_repetitions}, {"max_update_ratio", o.max_update_ratio}};
  summary["wall_time_s"] = wall_s;
  summary["studies"] = {{"noise", noise.at("largest_noise_meeting")},
                        {"ratio", {{"r", ratio.at("r")}, {"update_frequency_hz", ratio.at("update_frequency_hz")}}},
                        {"square", square.at("figure")}};
  write_json(o.out_dir + "/summary.json", summary);

  // ---- report.md ----
  std::string r;
  const std::time_t now = std::time(nullptr);
  r += "# frugal study report\n\n";
  r += fmt::format("Generated {:%Y-%m-%d %H:%M} UTC by `frugal study all{}` in {:.0f} s of wall time.\n\n",
                   fmt::gmtime(now), o.quick ? " --quick" : "", wall_s);
  r += fmt::format("Machine: {} ({} logical CPUs), {} job(s) for the parallel sweeps. Build: {}, {}. "
                   "Every run is {} s of simulated motion (the square's lap is 4 s).\n\n",
                   m.cpu_model, m.logical_cpus, o.jobs, m.build, m.compiler, o.duration_s);
  r += "## Headline: QP effort at equal motion accuracy\n\n";
  r += headline.at("method").get<std::string>() + ". The reference is the standard controller on the solver's cold "
       "path: 200 Hz, k = 18000, r = 1 (G, C and their factorization refreshed every period), no warm start, default "
       "solver settings. The cheapest case is the configuration with the least QP time per second of motion that "
       "meets all four Table I thresholds (maximum over the run), found by the search below.\n\n";
  const json& ref = headline.at("reference");
  const json& ch = headline.at("cheapest");
  r += "| | paper | frugal |\n|---|---|---|\n";
  r += fmt::format("| reference configuration | 200 Hz, k = 18000, r = 1 | {} |\n", describe_config(ref));
  r += fmt::format("| reference QP time per second of motion | 91.9 ms | {} ms |\n", fmt_or_dash(ref.at("qp_solve_ms_per_s")));
  r += fmt::format("| cheapest configuration meeting Table I | 50 Hz, k = 1150, r = 5 | {} |\n", describe_config(ch));
  r += fmt::format("| cheapest QP time per second of motion | 3.3 ms | {} ms |\n",
                   ch.is_null() ? "–" : fmt_or_dash(ch.at("qp_solve_ms_per_s")));
  r += fmt::format("| effort reduction | > 27 (91.9 / 3.3 = 27.8) | {} |\n",
                   fmt_or_dash(headline.at("effort_reduction"), "{:.1f}"));
  r += fmt::format("| cheapest meets Table I | yes | {} |\n", summary["meets_accuracy"].get<bool>() ? "yes" : "no");
  r += fmt::format("| reference meets Table I | yes | {} |\n\n", ref.at("meets_accuracy").get<bool>() ? "yes" : "no");
  r += "Re-measured candidates (medians of the sequential repetitions):\n\n";
  r += "| role | configuration | QP ms/s | controller ms/s | e_x max [m] | e_r max [rad] | CoM max [m] | posture max [m] |\n";
  r += "|---|---|---|---|---|---|---|---|\n";
  auto cand_row = [&](const json& c) {
    const json& e = c.at("errors");
    r += fmt::format("| {} | {} | {} | {} | {} | {} | {} | {} |\n", c.at("role").get<std::string>(), describe_config(c),
                     fmt_or_dash(c.at("qp_solve_ms_per_s")), fmt_or_dash(c.at("controller_ms_per_s")),
                     fmt_or_dash(e.at("hand_position_m").at("max")), fmt_or_dash(e.at("hand_orientation_rad").at("max")),
                     fmt_or_dash(e.at("com_m").at("max")), fmt_or_dash(e.at("posture_m").at("max")));
  };
  cand_row(ref);
  for (const auto& c : headline.at("candidates")) cand_row(c);
  r += "\nTable I thresholds: hand position 1e-3 m, hand orientation 1e-3 rad, CoM 1e-2 m, posture 1e-2 m.\n"
       "Effort figures elsewhere in this report come from runs executed in parallel and are indicative only; "
       "only the table above is measured for comparison.\n\n";

  r += "## Motion accuracy against QP solution accuracy (paper Fig. 3)\n\n";
  r += "![noise](noise/noise.png)\n\n";
  r += fmt::format("Uniform noise U(−I_σ, +I_σ) on every component of the QP solution, 200 Hz, k = 18000, r = 1, "
                   "{} seeds per level (one run at I_σ = 0, which is deterministic). Largest I_σ such that it and every "
                   "smaller level meet the threshold in every seed:\n\n",
                   o.seeds);
  const json& ln = noise.at("largest_noise_meeting");
  r += "| objective | paper | frugal |\n|---|---|---|\n";
  r += fmt::format("| hand position | 1e0 | {} |\n", fmt_or_dash(ln.at("hand_position_m"), "{:g}"));
  r += fmt::format("| hand orientation | 1e0 | {} |\n", fmt_or_dash(ln.at("hand_orientation_rad"), "{:g}"));
  r += fmt::format("| CoM | 1e-1 | {} |\n", fmt_or_dash(ln.at("com_m"), "{:g}"));
  r += fmt::format("| posture | 1e0 | {} |\n", fmt_or_dash(ln.at("posture_m"), "{:g}"));
  r += fmt::format("| all four | 1e-1 | {} |\n\n", fmt_or_dash(ln.at("all"), "{:g}"));
  if (!noise.at("fallen_runs").empty()) {
    r += "Runs in which the robot fell (excluded from the error statistics, counted as not meeting):\n\n";
    for (const auto& f : noise.at("fallen_runs"))
      r += fmt::format("- I_σ = {:g}, seed {}, fell at t = {:.2f} s\n", f.at("noise").get<double>(),
                       f.at("seed").get<std::uint64_t>(), f.at("fall_time_s").is_number() ? f.at("fall_time_s").get<double>() : -1.0);
    r += "\n";
  }
  r += "Data: `noise/noise.csv` (per level), `noise/noise_runs.csv` (per run).\n\n";

  r += "## Updating the QP matrices less often (paper Fig. 4)\n\n![ratio](ratio/ratio.png)\n\n";
  r += "Rule: the highest r such that every swept r' ≤ r keeps both hand maxima within 5 % of those at r = 1; a run "
       "that fell or had a QP failure never qualifies, and an isolated good r after a violation does not count.\n\n";
  r += "| | paper | frugal |\n|---|---|---|\n";
  r += fmt::format("| highest r within 5 % | 22 | {} |\n", ratio.at("r").get<int>());
  r += fmt::format("| update frequency f_u = f / r | 9.1 Hz | {} Hz |\n", fmt_or_dash(ratio.at("update_frequency_hz")));
  r += fmt::format("| QP effort reduction at that r (parallel runs) | > 15 | {} |\n",
                   fmt_or_dash(ratio.value("effort_reduction_at_r", json(nullptr)), "{:.1f}"));
  r += fmt::format("| highest r within 5 % anywhere in the sweep | – | {} |\n", ratio.at("highest_r_within").get<int>());
  r += fmt::format("| first r outside 5 % | – | {} |\n\n",
                   ratio.at("first_violation").get<int>() > 0 ? std::to_string(ratio.at("first_violation").get<int>()) : "none swept");
  if (!ratio.at("fallen_ratios").empty()) r += fmt::format("The robot fell at r = {}.\n\n", ratio.at("fallen_ratios").dump());
  r += "Data: `ratio/ratio.csv`.\n\n";

  r += "## Lower control frequencies (paper Table III, Fig. 5)\n\n";
  r += "Per control frequency, the hand gain of Table III and the gain found by searching at r = 1 (factors of 2 "
       "around Table III's value, then √2 and ⁴√2 refinements; objective: the larger hand maximum relative to its "
       "Table I threshold), and for each the highest r by the 5 % rule.\n\n";
  r += freq.at("table3_markdown").get<std::string>() + "\n";
  r += "![frequency](frequency/frequency.png)\n\n![gain search](frequency/gain_search.png)\n\n";
  r += "Data: `frequency/table3.csv`, `frequency/gain_search.csv`, `frequency/ratio_sweeps.csv`.\n\n";

  r += "## The cheapest configuration meeting Table I\n\n";
  r += "Beyond the paper: the frequencies of Table III plus 40, 30, 20 and 15 Hz (gain searched at r = 1, centered "
       "on k ∝ f² from the nearest feasible higher frequency), r swept cold at every feasible frequency up to 50 Hz "
       "(at least the two lowest), up to the largest r for which every r' ≤ r meets all four Table I thresholds (not only the 5 % rule), again with the gain √2 lower where r stayed below "
       "the sweep's end, then warm start of the active set at that r and just below. Every run samples the servo references at the servo "
       "rate (docs/controller.md), the reference included.\n\n";
  r += "| f [Hz] | hand gain k (searched) |\n|---|---|\n";
  for (const auto& f : cheapest.at("feasible_frequencies"))
    r += fmt::format("| {:g} | {:g} |\n", f.at("f_hz").get<double>(), f.at("hand_gain").get<double>());
  if (cheapest.contains("ratio_sweeps") && !cheapest.at("ratio_sweeps").empty()) {
    r += "\n| f [Hz] | k | highest r meeting Table I | swept up to r |\n|---|---|---|---|\n";
    for (const auto& sw : cheapest.at("ratio_sweeps"))
      r += fmt::format("| {:g} | {:g} | {} | {} |\n", sw.at("f_hz").get<double>(), sw.at("hand_gain").get<double>(),
                       sw.at("highest_r_meeting_table1").get<int>(), sw.at("swept_r_max").get<int>());
  }
  r += fmt::format("\n{} runs met all four thresholds; the best {} by parallel-run effort (at most two per frequency) were re-measured above. "
                   "Data: `cheapest/candidates.csv`.\n\n",
                   cheapest.at("runs_meeting_accuracy").get<std::size_t>(), cheapest.at("candidates").size());

  r += "## The hand's path (paper Fig. 6)\n\n![square](square/square.png)\n\n";
  if (square.at("snapshot").is_string()) r += "![snapshot](square/snapshot.png)\n\n";
  else if (square.contains("snapshot_error"))
    r += "Snapshot not rendered: " + square.at("snapshot_error").get<std::string>() + "\n\n";
  write_text(o.out_dir + "/report.md", r);
  return summary;
}

json run_study(StudyKind kind, const StudyOptions& options) {
  validate(options);
  prepare_output_directory(options.out_dir);  // an unusable DIR fails here, before any run
  switch (kind) {
    case StudyKind::Noise: return run_noise_study(options);
    case StudyKind::Ratio: return run_ratio_study(options);
    case StudyKind::Frequency: return run_frequency_study(options);
    case StudyKind::Square: return run_square_study(options);
    case StudyKind::All: return run_all_studies(options);
  }
  throw std::invalid_argument("run_study: unknown kind");
}

}  // namespace frugal::experiment

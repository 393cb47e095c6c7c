// frugal tune: the cheapest configuration meeting an accuracy budget (src/experiment/tune.hpp,
// docs/tuning.md), written as a config file for `frugal simulate --config`.
#include <fmt/format.h>

#include <memory>
#include <string>

#include "commands.hpp"
#include "experiment/io.hpp"
#include "experiment/tune.hpp"

namespace frugal::cli {

namespace {

struct TuneArgs {
  std::string scenario = "square", robot, budget, out, config_file;
  int jobs = experiment::default_jobs();
  bool quick = false, no_progress = false;
  int repetitions = 5;
  double margin = 0, duration_s = 0;
  bool duration_given = false;
  int max_ratio = 40;
};

std::string spread_text(const nlohmann::json& s) {
  const auto num = [](const nlohmann::json& x) { return x.is_number() ? fmt::format("{:.3g}", x.get<double>()) : "–"; };
  return fmt::format("{} ({}–{})", num(s.at("median")), num(s.at("min")), num(s.at("max")));
}

void print_result(const experiment::TuneResult& r, const std::string& out) {
  const nlohmann::json h = experiment::to_json(r.headline);
  fmt::print("tuned in {:.0f} s ({} configurations screened, load average {:.2f} -> {:.2f})\n", r.wall_s,
             r.points.size(), r.load_before, r.load_after);
  for (const auto& n : r.notes) fmt::print("  note: {}\n", n);
  const auto line = [](const char* role, const nlohmann::json& c) {
    fmt::print("  {:<10} {}: QP {} ms/s, controller {} ms/s, binding {}\n", role,
               c.at("role").get<std::string>() == "reference" ? "reference" : c.at("role").get<std::string>(),
               spread_text(c.at("qp_solve_ms_per_s_spread")), spread_text(c.at("controller_ms_per_s_spread")),
               c.at("binding").is_string() ? c.at("binding").get<std::string>() : "–");
  };
  line("reference", h.at("reference"));
  if (!r.cheapest()) {
    fmt::print("  no configuration met the budget{}; no tuned.json written\n", r.feasible() ? " in the re-measurement" : "");
    return;
  }
  line("cheapest", h.at("cheapest"));
  fmt::print("  cheapest: {}\n", experiment::describe(r.cheapest()->config));
  fmt::print("  reduction: controller {}x, QP {}x (per-repetition ratio: median (min–max))\n",
             spread_text(h.at("controller_ratio")), spread_text(h.at("qp_ratio")));
  fmt::print("config: {}/tuned.json\nsummary: {}/summary.json\nfigure: {}/pareto.png\n", out, out, out);
}

}  // namespace

void add_tune_command(CLI::App& app, Action& action) {
  auto a = std::make_shared<TuneArgs>();
  CLI::App* cmd = app.add_subcommand(
      "tune", "Find the cheapest controller configuration (least whole-controller effort per second of motion) that "
              "meets an accuracy budget; writes DIR/tuned.json (for simulate --config), summary.json, candidates.csv, "
              "pareto.png");
  cmd->add_option("--scenario", a->scenario, "square (Table I) or walk (docs/walking.md)")
      ->check(CLI::IsMember({"square", "walk"}));
  cmd->add_option("--robot", a->robot, "robot description file (default: the shipped humanoid)");
  cmd->add_option("--budget", a->budget,
                  "JSON thresholds per measure over the scenario's defaults (docs/tuning.md); default Table I / the walk's")
      ->check(CLI::ExistingFile);
  cmd->add_option("--config", a->config_file, "JSON run configuration the reference starts from (weights, gains)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--out", a->out, "output directory (screened runs in DIR/runs are reused: a tune resumes)")->required();
  cmd->add_option("--jobs,-j", a->jobs, "parallel screening runs (default: all hardware threads)");
  cmd->add_flag("--quick", a->quick, "coarse grids, one descent pass, no local search, 2 s runs (smoke test)");
  cmd->add_option("--repetitions", a->repetitions,
                  "sequential interleaved repetitions of the reference and each finalist (default 5; >= 5 unless --quick)");
  cmd->add_option("--margin", a->margin, "required relative margin to every threshold, in [0, 1) (default 0)");
  cmd->add_option_function<double>(
      "--duration",
      [a](double d) {
        a->duration_s = d;
        a->duration_given = true;
      },
      "square: simulated seconds per run (default 8; 2 with --quick); the walk runs its plan");
  cmd->add_option("--max-ratio", a->max_ratio, "largest update ratio r tried (default 40)");
  cmd->add_flag("--no-progress", a->no_progress, "no progress output on stderr");
  cmd->callback([a, &action] {
    action = [a]() {
      const experiment::Scenario scenario = a->scenario == "walk" ? experiment::Scenario::walk : experiment::Scenario::square;
      if (a->repetitions < 5 && !a->quick)
        throw std::invalid_argument(fmt::format("--repetitions {}: at least 5 (fewer only with --quick)", a->repetitions));
      experiment::StudyOptions o;
      o.out_dir = a->out;
      o.jobs = a->jobs;
      o.quick = a->quick;
      o.base = a->config_file.empty() ? experiment::default_run_config(scenario)
                                      : experiment::read_run_config(a->config_file, scenario);
      o.robot = a->robot.empty() ? o.base.robot : a->robot;
      o.base.robot = o.robot;
      if (scenario == experiment::Scenario::walk) {
        if (a->duration_given) throw std::invalid_argument("--duration: the walk runs its plan (walk.* in --config)");
        o.duration_s = experiment::run_duration_s(o.base);
      } else {
        o.duration_s = a->duration_given ? a->duration_s : (a->quick ? 2.0 : 8.0);
      }
      o.timing_repetitions = a->repetitions;
      o.max_update_ratio = a->max_ratio;
      o.progress = !a->no_progress;
      experiment::validate(o);
      const experiment::Budget budget = a->budget.empty() ? experiment::default_budget(scenario)
                                                          : experiment::read_budget(a->budget, scenario);
      experiment::TuneOptions t = experiment::tune_options(o, budget);
      t.min_margin = a->margin;
      experiment::prepare_output_directory(o.out_dir);
      const experiment::TuneResult r = experiment::run_tune(t);
      print_result(r, o.out_dir);
      return r.cheapest() ? 0 : 1;
    };
  });
}

}  // namespace frugal::cli

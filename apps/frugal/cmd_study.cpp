// frugal study NAME --out DIR: the paper's sections III–IV end to end (see src/experiment/study.hpp).
#include <fmt/format.h>

#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "commands.hpp"
#include "experiment/study.hpp"

namespace frugal::cli {

namespace {

struct StudyArgs {
  std::string name;
  std::string out;
  int jobs = experiment::default_jobs();
  bool quick = false;
  int seeds = 5;
  double duration_s = 0;       // when not given: 8 s (2 s with --quick)
  bool duration_given = false;
  std::string robot;
  std::string config_file;
  std::string margin_config;
  std::string scenario;        // empty: the config file's, else the square; study all: both
  int repetitions = 5;
  bool no_progress = false;
  bool no_snapshot = false;
  // push study: when not given, the defaults of experiment::PushStudyOptions (or its quick_defaults)
  std::optional<double> push_start_s, push_duration_s, recovery_s, push_resolution;
  std::vector<std::string> push_directions;
  std::string shard;           // "I/N"
  bool wait = false;
  double poll_s = 10;
};

double json_number(const nlohmann::json& j, const char* key) {
  return j.contains(key) && j.at(key).is_number() ? j.at(key).get<double>() : std::nan("");
}

void print_headline(const nlohmann::json& s, const std::string& out) {
  fmt::print("report: {}/report.md\nsummary: {}/summary.json\n", out, out);
  auto line = [](const char* role, const nlohmann::json& c) {
    if (c.is_null()) {
      fmt::print("  {:<10} none met all four Table I thresholds\n", role);
      return;
    }
    fmt::print("  {:<10} {:g} Hz, k = {:g}, r = {}{}: QP {:.3f} ms per s of motion, {}\n", role,
               json_number(c, "control_frequency_hz"), json_number(c, "hand_gain"), c.at("update_ratio").get<int>(),
               c.value("warm_start", false) ? ", warm start" : "", json_number(c, "qp_solve_ms_per_s"),
               c.at("meets_accuracy").get<bool>() ? "meets Table I" : "does NOT meet Table I");
  };
  line("reference", s.at("reference"));
  line("cheapest", s.at("cheapest"));
  if (s.at("effort_reduction").is_number())
    fmt::print("  effort reduction {:.1f}x at equal Table I accuracy (paper: {:g} -> {:g} ms, {:.1f}x); meets accuracy: {}\n",
               s.at("effort_reduction").get<double>(), experiment::paper::kReferenceQp_ms_per_s,
               experiment::paper::kCheapestQp_ms_per_s,
               experiment::paper::kReferenceQp_ms_per_s / experiment::paper::kCheapestQp_ms_per_s,
               s.at("meets_accuracy").get<bool>() ? "true" : "false");
  else
    fmt::print("  effort reduction: none (no configuration met Table I); meets accuracy: false\n");
}

// Per direction: the limit impulse of each configuration, their ratio and the capture-point bounds.
void print_push(const nlohmann::json& s) {
  const nlohmann::json& dirs = s.at("directions");
  for (std::size_t d = 0; d < dirs.size(); ++d) {
    std::string line = fmt::format("  {:<9}", dirs[d].at("label").get<std::string>());
    for (const auto& c : s.at("cases")) {
      const nlohmann::json& l = c.at("limits");
      line += l.size() > d ? fmt::format(" {} {:.3g} N s,", c.at("role").get<std::string>(),
                                         json_number(l[d], "limit_impulse_Ns"))
                           : fmt::format(" {} not searched,", c.at("role").get<std::string>());
    }
    if (dirs[d].at("cheapest_over_reference").is_number())
      line += fmt::format(" ratio {:.2f},", dirs[d].at("cheapest_over_reference").get<double>());
    fmt::print("{} capture-point bound {:.3g} N s at the torso's height ({:.3g} through the CoM)\n", line,
               json_number(dirs[d], "bound_at_push_height_Ns"), json_number(dirs[d], "bound_Ns"));
  }
}

}  // namespace

void add_study_command(CLI::App& app, Action& action) {
  auto args = std::make_shared<StudyArgs>();
  CLI::App* cmd = app.add_subcommand(
      "study", "Run a study of the paper's sections III-IV (" + experiment::study_kind_names(" | ") +
                   "), writing CSV, PNG figures and summary.json into DIR/<study>/ (and DIR/report.md for all)");
  cmd->add_option("name", args->name, experiment::study_kind_names(" | "))->required();
  cmd->add_option("--out", args->out, "output directory (finished runs in it are reused: studies resume)")->required();
  cmd->add_option("--jobs,-j", args->jobs, "parallel runs (default: all hardware threads)");
  cmd->add_flag("--quick", args->quick, "few points per sweep and 2 s runs (smoke test)");
  cmd->add_option("--seeds", args->seeds, "noise study: seeds per noise level (default 5)");
  cmd->add_option_function<double>(
      "--duration",
      [args](double d) {
        args->duration_s = d;
        args->duration_given = true;
      },
      "simulated seconds per run (default 8, 2 with --quick; the walk: its plan and settle time, a 2-step plan with "
      "--quick)");
  cmd->add_option("--robot", args->robot, "robot description file (default: the shipped humanoid)");
  cmd->add_option("--config", args->config_file,
                  "JSON run configuration every run starts from (controller weights, square); the study sets "
                  "frequency, hand gain, update ratio, warm start, noise, seed, duration and robot")
      ->check(CLI::ExistingFile);
  cmd->add_option("--margin-config", args->margin_config,
                  "study all: the configuration laid over the reference when it keeps little margin on a Table I line "
                  "(default: the shipped configs/balance_margin.json)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--scenario", args->scenario,
                  "square or walk: the scenario the study runs (its own accuracy measures and thresholds; the walk's "
                  "studies write DIR/walk/<study>/); study all runs both unless --scenario square");
  cmd->add_option("--repetitions", args->repetitions, "headline: sequential timing repetitions per configuration (default 5)");
  cmd->add_flag("--no-progress", args->no_progress, "no progress output on stderr");
  cmd->add_flag("--no-snapshot", args->no_snapshot, "square: skip the rendered robot snapshot");
  const experiment::PushStudyOptions push_defaults, push_quick = experiment::PushStudyOptions::quick_defaults();
  cmd->add_option("--push-start", args->push_start_s,
                  fmt::format("push: when the push starts [s] (default {:g})", push_defaults.start_s));
  cmd->add_option("--push-duration", args->push_duration_s,
                  fmt::format("push: push duration T [s], constant force (default {:g})", push_defaults.duration_s));
  cmd->add_option("--recovery", args->recovery_s,
                  fmt::format("push: seconds after the push a survived run stays up (default {:g}; {:g} with --quick)",
                              push_defaults.recovery_s, push_quick.recovery_s));
  cmd->add_option("--push-resolution", args->push_resolution,
                  fmt::format("push: relative width of the final force bracket (default {:g}; {:g} with --quick)",
                              push_defaults.resolution, push_quick.resolution));
  cmd->add_option("--push-directions", args->push_directions,
                  "push: comma-separated world directions among +x,-x,+y,-y (forward, backward, left, right; default all)")
      ->delimiter(',');
  cmd->add_option("--shard", args->shard,
                  "I/N: run only the I-th of N shares of the study's runs into DIR (1 <= I <= N); the same command "
                  "without --shard composes the figures and summary from DIR (docs/studies_at_scale.md)");
  cmd->add_flag("--wait", args->wait,
                "with --shard: when a stage needs other shares' runs, wait for them in DIR instead of exiting with 75");
  cmd->add_option("--poll", args->poll_s, "with --wait: seconds between looks at DIR (default 10)")
      ->check(CLI::Range(0.01, 3600.0));
  cmd->callback([args, &action] {
    action = [args]() {
      const experiment::StudyKind kind = experiment::parse_study_kind(args->name);
      experiment::StudyOptions o;
      o.out_dir = args->out;
      o.jobs = args->jobs;
      o.quick = args->quick;
      o.seeds = args->seeds;
      o.duration_s = args->duration_given ? args->duration_s : (args->quick ? 2.0 : 8.0);
      std::optional<experiment::Scenario> scenario;
      if (!args->scenario.empty()) scenario = experiment::parse_scenario(args->scenario);
      if (!args->config_file.empty()) o.base = experiment::read_run_config(args->config_file, scenario);
      o.margin_config = args->margin_config;
      o.robot = args->robot.empty() ? o.base.robot : args->robot;
      o.base.robot = o.robot;
      o.timing_repetitions = args->repetitions;
      o.progress = !args->no_progress;
      o.render_snapshot = !args->no_snapshot;
      o.push = args->quick ? experiment::PushStudyOptions::quick_defaults() : experiment::PushStudyOptions{};
      if (args->push_start_s) o.push.start_s = *args->push_start_s;
      if (args->push_duration_s) o.push.duration_s = *args->push_duration_s;
      if (args->recovery_s) o.push.recovery_s = *args->recovery_s;
      if (args->push_resolution) o.push.resolution = *args->push_resolution;
      if (!args->push_directions.empty()) o.push.directions = args->push_directions;
      if (kind == experiment::StudyKind::All) {
        if (scenario == experiment::Scenario::walk)
          throw std::invalid_argument("study all --scenario walk: study all runs the square's studies and the walk's; "
                                      "--scenario square leaves the walk's out, or run a study of the walk by name");
        o.all_walk = !scenario.has_value();
      } else if (kind == experiment::StudyKind::Gait) {
        if (scenario == experiment::Scenario::square)
          throw std::invalid_argument("study gait: the walk's figures; --scenario square has none");
        o = experiment::scenario_options(o, experiment::Scenario::walk, args->duration_given);
      } else if (scenario.value_or(o.base.scenario) != experiment::Scenario::square) {
        o = experiment::scenario_options(o, scenario.value_or(o.base.scenario), args->duration_given);
      }
      if (args->push_start_s) o.push.start_s = *args->push_start_s;
      else if (o.base.scenario == experiment::Scenario::walk)
        o.push.start_s = experiment::walk_push_start_s(o.base.walk, o.push.duration_s);
      if (!args->shard.empty()) o.shard = experiment::parse_shard(args->shard);
      if (args->wait && !o.shard.active()) throw std::invalid_argument("study: --wait needs --shard I/N");
      if (args->wait) o.shard_wait_poll_s = args->poll_s;
      experiment::validate(o);
      if (kind == experiment::StudyKind::Push || kind == experiment::StudyKind::All) experiment::validate(o.push);
      nlohmann::json summary;
      try {
        summary = experiment::run_study(kind, o);
      } catch (const experiment::ShardStop& stop) {
        fmt::print("{}\n", stop.what());
        return stop.again() ? experiment::kShardAgainExitCode : 0;
      }
      if (o.shard.active())
        fmt::print("shard {}: every run of the {} study is stored in {}; compose: the same command without --shard\n",
                   o.shard.str(), args->name, o.out_dir);
      if (kind == experiment::StudyKind::All) {
        print_headline(summary, o.out_dir);
      } else {
        fmt::print("{} study: {}/summary.json\n", args->name, experiment::detail::study_dir(o, args->name));
        if (kind == experiment::StudyKind::Push) print_push(summary);
      }
      return 0;
    };
  });
}

}  // namespace frugal::cli

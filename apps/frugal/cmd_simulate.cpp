// frugal simulate — one closed-loop run of a scenario (the square or the walk); the loop lives in
// frugal_experiment (run_simulation), this file parses flags, merges them over the config file and
// prints a short human summary.
#include <fmt/core.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

#include "commands.hpp"
#include "experiment/io.hpp"
#include "experiment/run.hpp"

namespace frugal::cli {

namespace {

struct SimulateArgs {
  std::string config_file, robot, out_dir, record_qp_dir;
  double frequency = 0, gain = 0, noise = 0, duration = 0, side = 0, lap = 0;
  int update_ratio = 0;
  // The levers (docs/levers.md).
  std::string model_terms, refresh_trigger, factor_precision;
  int bias_update_ratio = 0, iteration_cap = 0;
  double refresh_threshold = 0, feasibility_tol = 0;
  CLI::Option *o_model_terms, *o_bias_ratio, *o_cap, *o_trigger, *o_threshold, *o_feasibility, *o_precision;
  std::string seed;  // parsed by parse_seed
  bool warm_start = false, sharp = false, feedforward = false, no_feedforward = false;
  double push_force = 0, push_start = 1.0, push_duration = 0.1;
  std::vector<double> push_direction{0, 1, 0};
  std::string push_body;
  std::string reference_sampling;
  // The scenario and the walk's numbers (walk.hpp; each also a config field under "walk").
  std::string scenario = "square", first_swing;
  int steps = 0;
  double step_length = 0, foot_spacing = 0, step_duration = 0, double_support = 0, initial_double_support = 0,
         final_double_support = 0, swing_height = 0, settle = 0, preview_dt = 0, preview_horizon = 0, zmp_weight = 0,
         jerk_weight = 0, com_height = 0;
  bool refresh_at_switch = false;
  CLI::Option *o_scenario, *o_first_swing, *o_steps, *o_step_length, *o_foot_spacing, *o_step_duration,
      *o_double_support, *o_initial_double_support, *o_final_double_support, *o_swing_height, *o_settle,
      *o_preview_dt, *o_preview_horizon, *o_zmp_weight, *o_jerk_weight, *o_com_height;
  // Options given on the command line (only those override the config file).
  CLI::Option *o_frequency, *o_gain, *o_ratio, *o_noise, *o_seed, *o_duration, *o_side, *o_lap, *o_push_force,
      *o_push_start, *o_push_duration, *o_push_direction, *o_push_body, *o_robot, *o_record,
      *o_sampling;
};

// The raw text of a given option, as typed.
std::string typed(const CLI::Option* o) {
  std::string out;
  for (const std::string& r : o->results()) out += (out.empty() ? "" : ",") + r;
  return out;
}

// --seed: any integer in [0, 2⁶⁴ − 1], exactly (CLI11 would wrap "-1" and saturate larger values).
std::uint64_t parse_seed(const std::string& text) {
  std::uint64_t seed = 0;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, seed);
  if (text.empty() || ec != std::errc() || ptr != end)
    throw std::invalid_argument(fmt::format("--seed {}: the noise seed must be an integer in [0, {}]", text,
                                            std::numeric_limits<std::uint64_t>::max()));
  return seed;
}

experiment::RunConfig make_config(const SimulateArgs& a) {
  // The scenario chooses the defaults (the walk has its own controller); the file on its own next:
  // its problems are reported with its name, even where a flag overrides.
  const std::optional<experiment::Scenario> scenario =
      *a.o_scenario ? std::optional(a.scenario == "walk" ? experiment::Scenario::walk : experiment::Scenario::square)
                    : std::nullopt;
  experiment::RunConfig c = experiment::default_run_config(scenario.value_or(experiment::Scenario::square));
  if (!a.config_file.empty()) c = experiment::read_run_config(a.config_file, scenario);
  if (*a.o_robot) c.robot = a.robot;
  if (*a.o_frequency) c.controller.control_frequency_hz = a.frequency;
  if (*a.o_gain) c.controller.hand.gain = a.gain;
  if (*a.o_ratio) c.controller.update_ratio = a.update_ratio;
  if (*a.o_noise) c.controller.noise = a.noise;
  if (*a.o_seed) c.controller.seed = parse_seed(a.seed);
  if (a.warm_start) c.controller.warm_start = true;
  if (*a.o_model_terms)
    c.controller.model_terms = a.model_terms == "at_refresh" ? control::ModelTerms::AtRefresh : control::ModelTerms::EveryPeriod;
  if (*a.o_bias_ratio) c.controller.bias_update_ratio = a.bias_update_ratio;
  if (*a.o_cap) c.controller.iteration_cap = a.iteration_cap;
  if (*a.o_trigger)
    c.controller.refresh_trigger = a.refresh_trigger == "state" ? control::RefreshTrigger::State : control::RefreshTrigger::Period;
  if (*a.o_threshold) c.controller.refresh_threshold = a.refresh_threshold;
  if (*a.o_feasibility) c.controller.qp.feasibility_tol = a.feasibility_tol;
  if (*a.o_precision)
    c.controller.qp.factor_precision = a.factor_precision == "single" ? qp::FactorPrecision::Single : qp::FactorPrecision::Double;
  if (a.feedforward && a.no_feedforward) throw std::invalid_argument("--feedforward and --no-feedforward contradict");
  if (a.feedforward) c.controller.servo.feedforward_torque = true;
  if (a.no_feedforward) c.controller.servo.feedforward_torque = false;
  if (*a.o_sampling)
    c.controller.servo.reference_sampling = a.reference_sampling == "held" ? model::ServoReference::Sampling::Held
                                                                           : model::ServoReference::Sampling::ServoRate;
  if (*a.o_duration) c.duration_s = a.duration;
  if (*a.o_side) c.square.side_m = a.side;
  if (*a.o_lap) c.square.lap_s = a.lap;
  if (a.sharp) c.square.sharp = true;
  control::walking::FootstepPlanConfig& plan = c.walk.plan;
  if (*a.o_steps) plan.steps = a.steps;
  if (*a.o_step_length) plan.step_length_m = a.step_length;
  if (*a.o_foot_spacing) plan.foot_spacing_m = a.foot_spacing;
  if (*a.o_step_duration) plan.step_duration_s = a.step_duration;
  if (*a.o_double_support) plan.double_support_s = a.double_support;
  if (*a.o_initial_double_support) plan.initial_double_support_s = a.initial_double_support;
  if (*a.o_final_double_support) plan.final_double_support_s = a.final_double_support;
  if (*a.o_first_swing) plan.first_swing = a.first_swing == "left" ? control::walking::Foot::left : control::walking::Foot::right;
  if (*a.o_swing_height) c.walk.swing_height_m = a.swing_height;
  if (*a.o_settle) c.walk.settle_s = a.settle;
  if (a.refresh_at_switch) c.walk.refresh_at_switch = true;
  if (*a.o_preview_dt) c.walk.preview.dt_s = a.preview_dt;
  if (*a.o_preview_horizon) c.walk.preview.horizon_s = a.preview_horizon;
  if (*a.o_zmp_weight) c.walk.preview.zmp_weight = a.zmp_weight;
  if (*a.o_jerk_weight) c.walk.preview.jerk_weight = a.jerk_weight;
  if (*a.o_com_height) c.walk.preview.com_height_m = a.com_height;
  const bool walk_flags = *a.o_steps || *a.o_step_length || *a.o_foot_spacing || *a.o_step_duration ||
                          *a.o_double_support || *a.o_initial_double_support || *a.o_final_double_support ||
                          *a.o_first_swing || *a.o_swing_height || *a.o_settle || a.refresh_at_switch ||
                          *a.o_preview_dt || *a.o_preview_horizon || *a.o_zmp_weight || *a.o_jerk_weight ||
                          *a.o_com_height;
  if (walk_flags && c.scenario != experiment::Scenario::walk)
    throw std::invalid_argument("the walk's flags (--steps, --step-length, …) need --scenario walk");
  if (*a.o_record) c.record_qp_dir = a.record_qp_dir;
  const bool push_flags = *a.o_push_start || *a.o_push_duration || *a.o_push_direction || *a.o_push_body;
  if (push_flags && !*a.o_push_force && !c.push)
    throw std::invalid_argument("--push-start/--push-duration/--push-direction/--push-body need --push-force N");
  if (*a.o_push_force || (push_flags && c.push)) {
    sim::Push p = c.push.value_or(sim::Push{});
    if (!c.push) {  // flag defaults for a push that only the command line defines
      p.start_s = a.push_start;
      p.duration_s = a.push_duration;
    }
    if (*a.o_push_start) p.start_s = a.push_start;
    if (*a.o_push_duration) p.duration_s = a.push_duration;
    if (*a.o_push_body) p.body = a.push_body;
    Eigen::Vector3d dir = p.force_world_N.norm() > 0 ? p.force_world_N.normalized() : Eigen::Vector3d::UnitY();
    if (*a.o_push_direction || p.force_world_N.norm() == 0) {
      dir = Eigen::Vector3d(a.push_direction[0], a.push_direction[1], a.push_direction[2]);
      if (!(dir.norm() > 0) || !dir.allFinite())
        throw std::invalid_argument(fmt::format("--push-direction {}: must be a finite, non-zero vector x,y,z",
                                                typed(a.o_push_direction)));
      dir.normalize();
    }
    const double magnitude = *a.o_push_force ? a.push_force : p.force_world_N.norm();
    if (!(magnitude >= 0 && magnitude <= experiment::kMaxPushForce_N))
      throw std::invalid_argument(fmt::format("--push-force {}: the push force must be in [0, {:g}] N",
                                              typed(a.o_push_force), experiment::kMaxPushForce_N));
    p.force_world_N = magnitude * dir;
    c.push = p;
  }

  // Ranges of the merged configuration; a problem in a value a flag set is reported by that flag.
  const std::vector<std::pair<const char*, const CLI::Option*>> flags = {
      {"controller.control_frequency_hz", a.o_frequency}, {"controller.hand.gain", a.o_gain},
      {"controller.update_ratio", a.o_ratio}, {"controller.noise", a.o_noise}, {"duration_s", a.o_duration},
      {"controller.bias_update_ratio", a.o_bias_ratio}, {"controller.iteration_cap", a.o_cap},
      {"controller.refresh_threshold", a.o_threshold}, {"controller.qp.feasibility_tol", a.o_feasibility},
      {"square.side_m", a.o_side}, {"square.lap_s", a.o_lap}, {"push.start_s", a.o_push_start},
      {"push.duration_s", a.o_push_duration}, {"push.force_world_N", a.o_push_force}};
  std::vector<std::string> lines;
  std::vector<experiment::ConfigProblem> others;
  for (const experiment::ConfigProblem& p : experiment::config_problems(c)) {
    const auto flag = std::find_if(flags.begin(), flags.end(), [&](const auto& f) { return p.field == f.first; });
    if (flag != flags.end() && *flag->second)
      lines.push_back(fmt::format("{} {}: {}", flag->second->get_name(), typed(flag->second), p.message));
    else
      others.push_back(p);
  }
  if (!others.empty()) lines.push_back(experiment::describe_problems(others, a.config_file));
  if (lines.size() == 1) throw std::invalid_argument(lines.front());
  if (!lines.empty()) {
    std::string text = fmt::format("{} problems:", lines.size());
    for (const std::string& l : lines) text += "\n  " + l;
    throw std::invalid_argument(text);
  }
  return c;
}

void print_summary(const experiment::RunConfig& c, const experiment::RunSummary& s, const std::string& out) {
  using namespace experiment;
  const bool walk = c.scenario == Scenario::walk;
  fmt::print("frugal simulate: {:g} s of the {} at f = {:g} Hz, {}r = {}{}, noise I = {:g}, {} references{}\n",
             run_duration_s(c), walk ? "walk" : "square", s.control_frequency_hz,
             walk ? "" : fmt::format("k = {:g}, ", s.hand_gain), s.update_ratio,
             c.controller.warm_start ? ", warm start" : "", s.noise,
             c.controller.servo.reference_sampling == model::ServoReference::Sampling::Held ? "held" : "servo-rate",
             c.push ? fmt::format(", push {:g} N for {:g} s at t = {:g} s", c.push->force_world_N.norm(),
                                  c.push->duration_s, c.push->start_s)
                    : "");
  if (walk)
    fmt::print("  {} steps of {:g} m, {:g} s each ({:g} s double support), swing apex {:g} m{}\n", c.walk.plan.steps,
               c.walk.plan.step_length_m, c.walk.plan.step_duration_s, c.walk.plan.double_support_s,
               c.walk.swing_height_m, c.walk.refresh_at_switch ? ", G and C refreshed at each contact switch" : "");
  if (s.diverged)
    fmt::print("  DIVERGED at t = {:.3f} s (after {} control periods): {}; counted as a fall\n", s.fall_time_s,
               s.control_periods, s.divergence);
  else if (s.fell)
    fmt::print("  FELL at t = {:.3f} s (after {} control periods)\n", s.fall_time_s, s.control_periods);
  else
    fmt::print("  stood for the whole run ({} control periods)\n", s.control_periods);
  fmt::print("  {:<22} {:>10} {:>10}   {}\n", walk ? "error (walking)" : "error (Table I)", "mean",
             "max|min", "threshold");
  for (const Measure& m : s.measures) {
    const double worst = m.lower_bound ? m.stat.min : m.stat.max;
    fmt::print("  {:<22} {:>10.3e} {:>10.3e}   {} {} {:g}\n", m.key, m.stat.mean, worst, m.met() ? "✓" : "✗",
               m.lower_bound ? "min >" : "max <", m.threshold);
  }
  if (s.walk)
    fmt::print("  steps completed {} of {}; {} on both feet (final CoM speed {:.3g} m/s); {} periods of swing-foot scuff\n",
               s.walk->steps_completed, s.walk->steps_planned, s.walk->stopped_on_both_feet ? "stopped" : "NOT stopped",
               s.walk->final_com_speed_mps, s.walk->scuff_periods);
  fmt::print("  effort per second of motion: QP solve {:.2f} ms, whole controller {:.2f} ms; {:.1f} QP iterations on average\n",
             s.qp_solve_ms_per_s, s.controller_ms_per_s, s.qp_iterations_mean);
  fmt::print("  QP failures: {} of {} periods; capped solves (iterate used): {}; G and C refreshed in {} periods\n",
             s.qp_failures, s.control_periods, s.qp_capped, s.refreshes);
  fmt::print("  QPs with an active inequality: {} of {} periods (at most {} at once; at most {} active-set changes in a solve)\n",
             s.active_set.periods_with_inequality, s.control_periods, s.active_set.inequalities_max, s.active_set.changes_max);
  fmt::print("  meets {} accuracy: {}\n", walk ? "the walking" : "Table I", s.meets_accuracy ? "yes ✓" : "no ✗");
  fmt::print("  loop wall time {:.2f} s ({:.1f} simulated s per wall s)\n", s.wall_time_s,
             s.wall_time_s > 0 ? s.duration_s / s.wall_time_s : 0.0);
  fmt::print("  wrote {}/trajectory.csv and {}/summary.json{}\n", out, out,
             c.record_qp_dir.empty() ? "" : fmt::format(", QPs in {}/", c.record_qp_dir));
}

}  // namespace

void add_simulate_command(CLI::App& app, Action& action) {
  auto args = std::make_shared<SimulateArgs>();
  SimulateArgs& a = *args;
  CLI::App* cmd = app.add_subcommand(
      "simulate", "Run the closed loop: the left hand tracks a vertical square, or (--scenario walk) the robot walks");
  a.o_scenario = cmd->add_option("--scenario", a.scenario, "square (default) or walk")
                     ->check(CLI::IsMember({"square", "walk"}));
  cmd->add_option("--config", a.config_file,
                  "JSON run configuration (flags override it; fields and ranges: docs/configuration.md)")
      ->check(CLI::ExistingFile);
  a.o_robot = cmd->add_option("--robot", a.robot, "Robot description file (default: the shipped humanoid)");
  a.o_frequency = cmd->add_option("--frequency", a.frequency, "Control frequency f [Hz], in (0, 1000] (default 200)");
  a.o_gain = cmd->add_option("--gain", a.gain, "Hand task gain k [1/s²], in [0, 1e7] (default 18000)");
  a.o_ratio = cmd->add_option("--update-ratio", a.update_ratio,
                              "QP matrices refreshed every r-th period, r in [1, 1000000] (default 1)");
  a.o_noise =
      cmd->add_option("--noise", a.noise, "Uniform noise amplitude I on the QP solution, in [0, 1000] (default 0)");
  a.o_seed = cmd->add_option("--seed", a.seed, "Seed of the noise, an integer in [0, 2^64 - 1] (default 0)");
  a.o_duration = cmd->add_option("--duration", a.duration,
                                 "Simulated duration [s], in (0, 3600] and at most 1e7 physics steps (default 8; the walk: 0, its plan and settle time)");
  cmd->add_flag("--warm-start", a.warm_start, "Warm start each QP from the previous active set");
  // The levers of inexactness (docs/levers.md); ranges are validated with the config.
  a.o_model_terms = cmd->add_option("--model-terms", a.model_terms,
                                    "M computed every_period (default) or at_refresh only (it enters only G and C)")
                        ->check(CLI::IsMember({"every_period", "at_refresh"}));
  a.o_bias_ratio = cmd->add_option("--bias-update-ratio", a.bias_update_ratio,
                                   "Bias forces h recomputed every n-th period and at each refresh, n in [1, 1000000] (default 1)");
  a.o_cap = cmd->add_option("--iteration-cap", a.iteration_cap,
                            "Stop each QP after k active-set changes beyond the equalities and use its iterate, k in "
                            "[0, 1000000]; 0: no cap (default)");
  a.o_trigger = cmd->add_option("--refresh-trigger", a.refresh_trigger,
                                "G and C refreshed every r-th period (period, default) or when the state moved by more "
                                "than --refresh-threshold or a contact switched (state; r then bounds the interval)")
                    ->check(CLI::IsMember({"period", "state"}));
  a.o_threshold = cmd->add_option("--refresh-threshold", a.refresh_threshold,
                                  "State trigger: sqrt(dq' M dq) over the base orientation and joints [sqrt(kg)*m], in "
                                  "(0, 1000] (default 0.05)");
  a.o_feasibility = cmd->add_option("--feasibility-tol", a.feasibility_tol,
                                    "QP feasibility tolerance (relative to row norms), in (0, 1) (default 1e-9)");
  a.o_precision = cmd->add_option("--factor-precision", a.factor_precision,
                                  "Storage of the QP solver's J = L^-T Q: double (default) or single (float, read "
                                  "into double sums, solution refined in double)")
                      ->check(CLI::IsMember({"double", "single"}));
  cmd->add_flag("--feedforward", a.feedforward, "Send the feed-forward torque of equation (12) to the servos");
  cmd->add_flag("--no-feedforward", a.no_feedforward, "Servo references only, no feed-forward torque");
  a.o_sampling = cmd->add_option("--reference-sampling", a.reference_sampling,
                                  "Servo references between control periods: servo_rate (the integrated "
                                  "polynomial at every physics step, default) or held (zero-order hold at mid-period)")
                     ->check(CLI::IsMember({"servo_rate", "held"}));
  a.o_push_force = cmd->add_option("--push-force", a.push_force, "Push on the torso [N], in [0, 1e9]");
  a.o_push_start = cmd->add_option("--push-start", a.push_start, "Push start [s], in [0, 3600] (default 1)");
  a.o_push_duration =
      cmd->add_option("--push-duration", a.push_duration, "Push duration [s], in [0, 3600] (default 0.1)");
  a.o_push_direction = cmd->add_option("--push-direction", a.push_direction, "Push direction, world x y z (default 0 1 0)")
                           ->expected(3)
                           ->delimiter(',');
  a.o_push_body = cmd->add_option("--push-body", a.push_body, "Body pushed (default: the description's torso)");
  a.o_side = cmd->add_option("--side", a.side, "Square side [m], in (0, 1] (default 0.15)");
  a.o_lap = cmd->add_option("--lap", a.lap, "Time for one lap [s], in [0.1, 3600] (default 4)");
  cmd->add_flag("--sharp", a.sharp, "Sharp corners: constant speed along each side");
  // The walk (docs/walking.md); ranges are validated with the config (walk.* fields).
  a.o_steps = cmd->add_option("--steps", a.steps, "walk: number of steps, [1, 100] (default 8)");
  a.o_step_length = cmd->add_option("--step-length", a.step_length, "walk: forward step length [m] (default 0.2)");
  a.o_foot_spacing =
      cmd->add_option("--foot-spacing", a.foot_spacing, "walk: lateral distance between the feet [m]; 0: the start stance's");
  a.o_step_duration = cmd->add_option("--step-duration", a.step_duration, "walk: time per step [s] (default 0.8)");
  a.o_double_support =
      cmd->add_option("--double-support", a.double_support, "walk: double support within each step [s] (default 0.2)");
  a.o_initial_double_support = cmd->add_option("--initial-double-support", a.initial_double_support,
                                               "walk: double support before the first step [s] (default 1)");
  a.o_final_double_support = cmd->add_option("--final-double-support", a.final_double_support,
                                             "walk: double support after the last step [s] (default 1)");
  a.o_first_swing = cmd->add_option("--first-swing", a.first_swing, "walk: the foot that steps first, left or right (default right)")
                        ->check(CLI::IsMember({"left", "right"}));
  a.o_swing_height = cmd->add_option("--swing-height", a.swing_height, "walk: swing-foot apex height [m] (default 0.05)");
  a.o_settle = cmd->add_option("--settle", a.settle, "walk: standing time after the plan [s] (default 1)");
  cmd->add_flag("--refresh-at-switch", a.refresh_at_switch,
                "walk: refresh G and C at each contact switch (default: the switch changes vectors only)");
  a.o_preview_dt = cmd->add_option("--preview-dt", a.preview_dt, "walk: ZMP preview sampling period [s] (default 0.005)");
  a.o_preview_horizon = cmd->add_option("--preview-horizon", a.preview_horizon, "walk: ZMP preview horizon [s] (default 1.6)");
  a.o_zmp_weight = cmd->add_option("--zmp-weight", a.zmp_weight, "walk: preview weight Q on the ZMP error [1/m²] (default 1)");
  a.o_jerk_weight = cmd->add_option("--jerk-weight", a.jerk_weight, "walk: preview weight R on the jerk increment (default 1e-6)");
  a.o_com_height = cmd->add_option("--com-height", a.com_height,
                                   "walk: CoM height of the cart-table model [m]; 0: the start height (default)");
  a.o_record = cmd->add_option("--record-qp", a.record_qp_dir, "Write each period's QP as DIR/NNNNNN.qp");
  cmd->add_option("--out", a.out_dir, "Output directory (trajectory.csv, summary.json)")->required();
  // The action is installed only when this subcommand was parsed.
  cmd->callback([&action, args]() {
    action = [args]() {
      const experiment::RunConfig config = make_config(*args);
      const experiment::RunSummary s = experiment::run_simulation(config, args->out_dir);
      print_summary(config, s, args->out_dir);
      return 0;  // a fall is a result, not an error
    };
  });
}

}  // namespace frugal::cli

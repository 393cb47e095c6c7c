// frugal simulate — one closed-loop run of the square scenario; the loop lives in
// frugal_experiment (run_simulation), this file parses flags, merges them over the config file and
// prints a short human summary.
#include <fmt/core.h>

#include <cmath>
#include <memory>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

#include "commands.hpp"
#include "experiment/io.hpp"
#include "experiment/run.hpp"

namespace frugal::cli {

experiment::RunConfig read_run_config(const std::string& path) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(experiment::read_file(path));
  } catch (const nlohmann::json::parse_error& e) {
    throw std::runtime_error(fmt::format("{}: not valid JSON: {}", path, e.what()));
  }
  try {
    return experiment::run_config_from_json(j);
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(fmt::format("{}: {}", path, e.what()));
  }
}

namespace {

struct SimulateArgs {
  std::string config_file, robot, out_dir, record_qp_dir;
  double frequency = 0, gain = 0, noise = 0, duration = 0, side = 0, lap = 0;
  int update_ratio = 0;
  std::uint64_t seed = 0;
  bool warm_start = false, sharp = false, feedforward = false, no_feedforward = false;
  double push_force = 0, push_start = 1.0, push_duration = 0.1;
  std::vector<double> push_direction{0, 1, 0};
  std::string push_body;
  std::string reference_sampling;
  // Options given on the command line (only those override the config file).
  CLI::Option *o_frequency, *o_gain, *o_ratio, *o_noise, *o_seed, *o_duration, *o_side, *o_lap, *o_push_force,
      *o_push_start, *o_push_duration, *o_push_direction, *o_push_body, *o_robot, *o_record,
      *o_sampling;
};

experiment::RunConfig make_config(const SimulateArgs& a) {
  experiment::RunConfig c;
  if (!a.config_file.empty()) c = read_run_config(a.config_file);
  if (*a.o_robot) c.robot = a.robot;
  if (*a.o_frequency) c.controller.control_frequency_hz = a.frequency;
  if (*a.o_gain) c.controller.hand.gain = a.gain;
  if (*a.o_ratio) c.controller.update_ratio = a.update_ratio;
  if (*a.o_noise) c.controller.noise = a.noise;
  if (*a.o_seed) c.controller.seed = a.seed;
  if (a.warm_start) c.controller.warm_start = true;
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
      if (!(dir.norm() > 0) || !dir.allFinite()) throw std::invalid_argument("--push-direction must be a non-zero vector");
      dir.normalize();
    }
    const double magnitude = *a.o_push_force ? a.push_force : p.force_world_N.norm();
    if (!std::isfinite(magnitude) || magnitude < 0) throw std::invalid_argument("--push-force must be ≥ 0 N");
    p.force_world_N = magnitude * dir;
    c.push = p;
  }
  experiment::validate(c);
  return c;
}

std::string mark(double value, double threshold) { return value < threshold ? "✓" : "✗"; }

void print_summary(const experiment::RunConfig& c, const experiment::RunSummary& s, const std::string& out) {
  using namespace experiment;
  fmt::print("frugal simulate: {:g} s of the square at f = {:g} Hz, k = {:g}, r = {}{}, noise I = {:g}, {} references{}\n",
             c.duration_s, s.control_frequency_hz, s.hand_gain, s.update_ratio,
             c.controller.warm_start ? ", warm start" : "", s.noise,
             c.controller.servo.reference_sampling == model::ServoReference::Sampling::Held ? "held" : "servo-rate",
             c.push ? fmt::format(", push {:g} N for {:g} s at t = {:g} s", c.push->force_world_N.norm(),
                                  c.push->duration_s, c.push->start_s)
                    : "");
  if (s.fell)
    fmt::print("  FELL at t = {:.3f} s (after {} control periods)\n", s.fall_time_s, s.control_periods);
  else
    fmt::print("  stood for the whole run ({} control periods)\n", s.control_periods);
  fmt::print("  {:<18} {:>10} {:>10}   {}\n", "error (Table I)", "mean", "max", "max < threshold");
  auto row = [](const char* name, const Stat& st, double thr, const char* unit) {
    fmt::print("  {:<18} {:>10.3e} {:>10.3e}   {:<3} {:.0e} {:<3}\n", name, st.mean, st.max, mark(st.max, thr), thr, unit);
  };
  row("hand position", s.hand_position_m, kHandPositionThreshold_m, "m");
  row("hand orientation", s.hand_orientation_rad, kHandOrientationThreshold_rad, "rad");
  row("CoM", s.com_m, kComThreshold_m, "m");
  row("posture", s.posture_m, kPostureThreshold_m, "m");
  fmt::print("  effort per second of motion: QP solve {:.2f} ms, whole controller {:.2f} ms; {:.1f} QP iterations on average\n",
             s.qp_solve_ms_per_s, s.controller_ms_per_s, s.qp_iterations_mean);
  fmt::print("  QP failures: {} of {} periods\n", s.qp_failures, s.control_periods);
  fmt::print("  QPs with an active inequality: {} of {} periods (at most {} at once; at most {} active-set changes in a solve)\n",
             s.qp_active_inequality_periods, s.control_periods, s.active_inequalities_max, s.qp_iterations_max);
  fmt::print("  meets Table I accuracy: {}\n", s.meets_accuracy ? "yes ✓" : "no ✗");
  fmt::print("  loop wall time {:.2f} s ({:.1f} simulated s per wall s)\n", s.wall_time_s,
             s.wall_time_s > 0 ? s.duration_s / s.wall_time_s : 0.0);
  fmt::print("  wrote {}/trajectory.csv and {}/summary.json{}\n", out, out,
             c.record_qp_dir.empty() ? "" : fmt::format(", QPs in {}/", c.record_qp_dir));
}

}  // namespace

void add_simulate_command(CLI::App& app, Action& action) {
  auto args = std::make_shared<SimulateArgs>();
  SimulateArgs& a = *args;
  CLI::App* cmd = app.add_subcommand("simulate", "Run the closed loop: the left hand tracks a vertical square");
  cmd->add_option("--config", a.config_file, "JSON run configuration (flags override it)")->check(CLI::ExistingFile);
  a.o_robot = cmd->add_option("--robot", a.robot, "Robot description file (default: the shipped humanoid)");
  a.o_frequency = cmd->add_option("--frequency", a.frequency, "Control frequency f [Hz], in (0, 1000] (default 200)");
  a.o_gain = cmd->add_option("--gain", a.gain, "Hand task gain k [1/s²] (default 18000)");
  a.o_ratio = cmd->add_option("--update-ratio", a.update_ratio, "QP matrices refreshed every r-th period (default 1)");
  a.o_noise = cmd->add_option("--noise", a.noise, "Uniform noise amplitude I on the QP solution (default 0)");
  a.o_seed = cmd->add_option("--seed", a.seed, "Seed of the noise (default 0)");
  a.o_duration = cmd->add_option("--duration", a.duration, "Simulated duration [s] (default 8)");
  cmd->add_flag("--warm-start", a.warm_start, "Warm start each QP from the previous active set");
  cmd->add_flag("--feedforward", a.feedforward, "Send the feed-forward torque of equation (12) to the servos");
  cmd->add_flag("--no-feedforward", a.no_feedforward, "Servo references only, no feed-forward torque");
  a.o_sampling = cmd->add_option("--reference-sampling", a.reference_sampling,
                                  "Servo references between control periods: servo_rate (the integrated "
                                  "polynomial at every physics step, default) or held (zero-order hold at mid-period)")
                     ->check(CLI::IsMember({"servo_rate", "held"}));
  a.o_push_force = cmd->add_option("--push-force", a.push_force, "Push on the torso [N]");
  a.o_push_start = cmd->add_option("--push-start", a.push_start, "Push start [s] (default 1)");
  a.o_push_duration = cmd->add_option("--push-duration", a.push_duration, "Push duration [s] (default 0.1)");
  a.o_push_direction = cmd->add_option("--push-direction", a.push_direction, "Push direction, world x y z (default 0 1 0)")
                           ->expected(3)
                           ->delimiter(',');
  a.o_push_body = cmd->add_option("--push-body", a.push_body, "Body pushed (default: the description's torso)");
  a.o_side = cmd->add_option("--side", a.side, "Square side [m] (default 0.15)");
  a.o_lap = cmd->add_option("--lap", a.lap, "Time for one lap [s] (default 4)");
  cmd->add_flag("--sharp", a.sharp, "Sharp corners: constant speed along each side");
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

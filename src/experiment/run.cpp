// The closed loop of the experiment (issue "The loop"):
//   setup:  the controller's model::Model and the simulator's own MuJoCo from one robot description;
//           the simulated robot starts at its nominal standing state (no settling phase: the
//           controller is reset from the measured state at t = 0 and holds it from the first period);
//   period: the hand target ξ*(t) → measured (q, v) → controller.step(q, v) → its servo reference
//           → N physics steps that sample it, with N·dt = 1/f exactly (see physics_steps_per_period);
//   measures of Table I on the simulated state at the start of every period, with our own
//           model::Data, outside the controller's timed effort.
#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <stdexcept>

#include "experiment/io.hpp"
#include "experiment/measures.hpp"
#include "experiment/run.hpp"
#include "experiment/square.hpp"
#include "qp/qp_file.hpp"
#include "qp/stopwatch.hpp"

namespace frugal::experiment {

namespace {

void require(bool ok, const std::string& message) {
  if (!ok) throw std::invalid_argument(message);
}

}  // namespace

void validate(const RunConfig& c) {
  // The controller's fields are the controller's to check (control::config_problems); these are the
  // run's own, and the one relation between them and the controller's that the run imposes.
  std::vector<control::ConfigProblem> problems = control::config_problems(c.controller);
  for (auto& p : problems) p.field = "controller." + p.field;
  control::ConfigChecker k(problems);
  k.positive("duration_s", c.duration_s, "s");
  k.positive("square.side_m", c.square.side_m, "m");
  k.positive("square.lap_s", c.square.lap_s, "s");
  k.positive("sim.timestep_s", c.sim.timestep_s, "s");
  const double f = c.controller.control_frequency_hz;
  if (std::isfinite(f) && f > 0 && std::isfinite(c.sim.timestep_s) && c.sim.timestep_s > 0) {
    if (f * c.sim.timestep_s > 1 + 1e-12)
      k.fail("controller.control_frequency_hz",
             fmt::format("must be at most the physics rate 1/sim.timestep_s = {} Hz (a control period holds at least one "
                         "physics step), got {} Hz",
                         1 / c.sim.timestep_s, f));
    if (std::isfinite(c.duration_s) && std::lround(c.duration_s * f) < 1)
      k.fail("duration_s", fmt::format("must hold at least one control period (1/{} Hz), got {} s", f, c.duration_s));
  }
  if (c.push) {
    if (!c.push->force_world_N.allFinite()) k.fail("push.force_world_N", "must be finite");
    k.non_negative("push.start_s", c.push->start_s, "s");
    k.non_negative("push.duration_s", c.push->duration_s, "s");
  }
  if (!problems.empty()) throw std::invalid_argument("invalid configuration: " + control::describe(problems));
}

int physics_steps_per_period(double control_frequency_hz, double nominal_timestep_s) {
  require(control_frequency_hz > 0 && nominal_timestep_s > 0, "physics_steps_per_period: non-positive argument");
  return std::max(1, static_cast<int>(std::lround(1.0 / (control_frequency_hz * nominal_timestep_s))));
}

std::string trajectory_csv(const std::vector<TrajectorySample>& samples) {
  fmt::memory_buffer b;
  fmt::format_to(std::back_inserter(b),
                 "t_s,ref_x_m,ref_y_m,ref_z_m,hand_x_m,hand_y_m,hand_z_m,com_x_m,com_y_m,com_z_m,"
                 "e_hand_position_m,e_hand_orientation_rad,e_com_m,e_posture_m,"
                 "qp_status,qp_iterations,qp_solve_us,controller_us,refactorized\n");
  for (const TrajectorySample& s : samples) {
    // "{}" is the shortest decimal that reads back to the same double.
    fmt::format_to(std::back_inserter(b), "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n", s.t_s,
                   s.hand_reference_m.x(), s.hand_reference_m.y(), s.hand_reference_m.z(), s.hand_m.x(), s.hand_m.y(),
                   s.hand_m.z(), s.com_m.x(), s.com_m.y(), s.com_m.z(), s.e_hand_position_m, s.e_hand_orientation_rad,
                   s.e_com_m, s.e_posture_m, qp::to_string(s.qp_status), s.qp_iterations, s.qp_solve_us,
                   s.controller_us, s.refactorized ? 1 : 0);
  }
  return fmt::to_string(b);
}

RunSummary run_simulation(const RunConfig& config, const std::string& out_dir) {
  return run_simulation(config, out_dir, nullptr);
}

RunSummary run_simulation(const RunConfig& config, const std::string& out_dir,
                          std::vector<TrajectorySample>* trajectory) {
  validate(config);
  if (!out_dir.empty()) ensure_directory(out_dir);
  if (!config.record_qp_dir.empty()) ensure_directory(config.record_qp_dir);

  const model::Model model = model::Model::load(config.robot.empty() ? model::default_robot_path() : config.robot);
  const double f = config.controller.control_frequency_hz;
  const int steps_per_period = physics_steps_per_period(f, config.sim.timestep_s);
  sim::Settings sim_settings = config.sim;
  sim_settings.timestep_s = 1.0 / (f * steps_per_period);
  sim::Simulator sim(model.description(), sim_settings);
  sim.reset_to_nominal();
  if (config.push) sim.add_push(*config.push);

  control::WholeBodyController controller(model, config.controller);
  controller.reset(sim.q(), sim.v());  // every task holds where the robot stands
  constexpr int hand_task = 0;         // the configuration's hand
  const SquareTrajectory square(controller.frame_task(hand_task).target().pose, config.square);
  const Eigen::Vector3d com_target = controller.com_task().target().position;
  // Desired posture for e_post: the nominal joint angles, with the base at its initial pose.
  Eigen::VectorXd q_desired = model.nominal_q();
  q_desired.head<7>() = sim.q().head<7>();
  Measures measures(model, q_desired);

  const int periods = static_cast<int>(std::lround(config.duration_s * f));
  std::vector<TrajectorySample> samples;
  samples.reserve(static_cast<std::size_t>(periods));
  RunningStat e_x, e_r, e_com, e_post;
  double qp_us = 0, controller_us = 0, recording_s = 0;
  long iterations = 0;
  RunSummary s;
  s.qp_active_inequality_periods = s.active_inequalities_max = s.qp_iterations_max = 0;
  qp::Problem problem;

  const qp::Stopwatch loop;
  for (int k = 0; k < periods; ++k) {
    const double t = k / f;
    const control::FrameReference ref = square.at(t);
    controller.set_frame_target(hand_task, ref);
    const control::StepOutput& out = controller.step(sim.q(), sim.v());
    const Errors& e = measures.evaluate(sim.q(), sim.v(), ref.pose, com_target);

    TrajectorySample row;
    row.t_s = t;
    row.hand_reference_m = ref.pose.p;
    row.hand_m = measures.hand_pose().p;
    row.com_m = measures.com();
    row.e_hand_position_m = e.hand_position_m;
    row.e_hand_orientation_rad = e.hand_orientation_rad;
    row.e_com_m = e.com_m;
    row.e_posture_m = e.posture_m;
    row.qp_status = out.status;
    row.qp_failed = out.qp_failed;
    row.refactorized = out.refactorized;
    row.qp_iterations = out.qp_iterations;
    row.qp_solve_us = out.qp_solve_us;
    row.controller_us = out.controller_us;
    samples.push_back(row);
    e_x.add(e.hand_position_m);
    e_r.add(e.hand_orientation_rad);
    e_com.add(e.com_m);
    e_post.add(e.posture_m);
    qp_us += out.qp_solve_us;
    controller_us += out.controller_us;
    iterations += out.qp_iterations;
    s.qp_failures += out.qp_failed ? 1 : 0;
    s.qp_iterations_max = std::max(s.qp_iterations_max, out.qp_iterations);
    if (!out.qp_failed) {
      int inequalities = 0;
      for (const qp::ActiveConstraint& a : controller.solver().active_set())
        inequalities += a.side != qp::ActiveConstraint::Side::Equal;
      s.qp_active_inequality_periods += inequalities > 0;
      s.active_inequalities_max = std::max(s.active_inequalities_max, inequalities);
    }

    if (!config.record_qp_dir.empty()) {  // not part of the loop's wall time
      const qp::Stopwatch recording;
      problem.name = fmt::format("{:06d}", k);
      // The .qp format stores G exactly symmetric; the solver reads only G's lower triangle, so
      // that triangle mirrored is the problem it actually solved.
      problem.G = controller.G().selfadjointView<Eigen::Lower>();
      problem.a = controller.a();
      problem.C = controller.C();
      problem.l = controller.l();
      problem.u = controller.u();
      problem.xl = controller.xl();
      problem.xu = controller.xu();
      qp::write_qp_file(fmt::format("{}/{:06d}.qp", config.record_qp_dir, k), problem,
                        fmt::format("frugal simulate: control period {}, t = {} s, f = {} Hz, r = {}, {}, status {}", k,
                                    t, f, config.controller.update_ratio,
                                    out.refactorized ? "G and C refreshed" : "G and C frozen",
                                    qp::to_string(out.status)));
      recording_s += recording.elapsed_s();
    }

    // The servos read the period's reference at the start of each physics step (s = i·h).
    sim.set_servo_reference(out.servo);
    for (int i = 0; i < steps_per_period; ++i) sim.step();
    ++s.control_periods;
    // A state that blew up counts as a fall too: it must never be averaged in as a result.
    if (sim.fallen() || !sim.q().allFinite() || !sim.v().allFinite()) {
      s.fell = true;
      s.fall_time_s = sim.time();
      break;
    }
  }
  s.wall_time_s = loop.elapsed_s() - recording_s;
  if (sim.q().allFinite() && sim.v().allFinite()) {
    const Errors& end = measures.evaluate(sim.q(), sim.v(), square.at(sim.time()).pose, com_target);
    s.final_com_error_m = end.com_m;
    s.final_com_speed_mps = measures.com_velocity().norm();
  }

  s.duration_s = s.control_periods / f;  // simulated time actually run (shorter when it fell)
  s.control_frequency_hz = f;
  s.hand_gain = config.controller.hand.gain;
  s.update_ratio = config.controller.update_ratio;
  s.noise = config.controller.noise;
  s.seed = config.controller.seed;
  s.hand_position_m = e_x.stat();
  s.hand_orientation_rad = e_r.stat();
  s.com_m = e_com.stat();
  s.posture_m = e_post.stat();
  s.qp_solve_ms_per_s = qp_us / 1000 / s.duration_s;
  s.controller_ms_per_s = controller_us / 1000 / s.duration_s;
  s.qp_iterations_mean = static_cast<double>(iterations) / s.control_periods;
  // NaN maxima compare false, so they fail the test as they should.
  s.meets_accuracy = !s.fell && s.qp_failures == 0 && s.hand_position_m.max < kHandPositionThreshold_m &&
                     s.hand_orientation_rad.max < kHandOrientationThreshold_rad && s.com_m.max < kComThreshold_m &&
                     s.posture_m.max < kPostureThreshold_m;

  if (!out_dir.empty()) {
    write_file_atomic(out_dir + "/trajectory.csv", trajectory_csv(samples));
    nlohmann::json j = to_json(s);
    j["config"] = to_json(config);
    // Written last: its presence means the run finished and its files are complete.
    write_file_atomic(out_dir + "/summary.json", j.dump(2) + "\n");
  }
  if (trajectory) *trajectory = std::move(samples);
  return s;
}

}  // namespace frugal::experiment

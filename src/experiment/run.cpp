// The closed loop of the experiment (issue "The loop"):
//   setup:  the controller's model::Model and the simulator's own MuJoCo from one robot description;
//           the simulated robot starts at its nominal standing state (no settling phase: the
//           controller is reset from the measured state at t = 0 and holds it from the first period);
//           the scenario (scenario.hpp: the square or the walk) starts from there;
//   period: the scenario's targets and contacts → measured (q, v) → controller.step(q, v) → its
//           servo reference → N physics steps that sample it, with N·dt = 1/f exactly (see
//           physics_steps_per_period);
//   measures: the scenario's, on the simulated state at the start of every period, with its own
//           model::Data, outside the controller's timed effort; the effort and the active sets here.
#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <stdexcept>

#include "experiment/io.hpp"
#include "experiment/run.hpp"
#include "experiment/scenario.hpp"
#include "experiment/schema.hpp"
#include "qp/qp_file.hpp"
#include "qp/stopwatch.hpp"

namespace frugal::experiment {

namespace {

void require(bool ok, const std::string& message) {
  if (!ok) throw std::invalid_argument(message);
}

}  // namespace

std::vector<control::ConfigProblem> config_problems(const RunConfig& c) {
  // The controller's fields are the controller's to check (control::config_problems); these are the
  // run's own, and the relations between them and the controller's that the run imposes.
  using End = control::ConfigChecker::End;
  std::vector<control::ConfigProblem> problems = control::config_problems(c.controller);
  for (auto& p : problems) p.field = "controller." + p.field;
  control::ConfigChecker k(problems);
  k.in_range("sim.timestep_s", c.sim.timestep_s, 1e-5, 1e-2, "s");
  k.in_range("sim.friction", c.sim.friction, 0, 10, "", End::Open);
  k.in_range("square.side_m", c.square.side_m, 0, 1, "m", End::Open);
  k.in_range("square.lap_s", c.square.lap_s, 0.1, kMaxDuration_s, "s");
  const std::size_t before_duration = problems.size();
  if (c.scenario == Scenario::walk) {
    k.in_range("duration_s", c.duration_s, 0, kMaxDuration_s, "s (0: the walk's plan and settle time)");
    check(c.walk, k.sub("walk"));
    for (control::walking::Foot foot : {control::walking::Foot::left, control::walking::Foot::right})
      if (foot_task_index(c.controller, foot) < 0)
        k.fail("controller.frame_tasks", fmt::format("the walk needs a frame task on \"{}_foot\" (its swing task), none "
                                                     "has that frame",
                                                     control::walking::to_string(foot)));
  } else {
    k.in_range("duration_s", c.duration_s, 0, kMaxDuration_s, "s", End::Open);
  }
  const bool duration_ok = problems.size() == before_duration;
  const double f = c.controller.control_frequency_hz, dt = c.sim.timestep_s;
  if (duration_ok && f > 0 && f <= 1000 && dt >= 1e-5 && dt <= 1e-2) {
    if (f * dt > 1 + 1e-12)
      k.fail("controller.control_frequency_hz",
             fmt::format("must be at most the physics rate 1/sim.timestep_s = {} Hz (a control period holds at least one "
                         "physics step), got {} Hz",
                         1 / dt, f));
    const long periods = std::lround(run_duration_s(c) * f);
    const long steps = periods * physics_steps_per_period(f, dt);
    if (periods < 1)
      k.fail("duration_s", fmt::format("must hold at least one control period (1/{} Hz), got {} s", f, run_duration_s(c)));
    else if (steps > kMaxPhysicsSteps)
      k.fail("duration_s", fmt::format("at a physics step of {} s and {} Hz is {} physics steps, more than the limit of "
                                       "{} (shorten the run or lengthen sim.timestep_s), got {} s",
                                       dt, f, steps, kMaxPhysicsSteps, run_duration_s(c)));
  }
  if (c.push) {
    const Eigen::Vector3d& force = c.push->force_world_N;
    if (!force.allFinite() || !(force.norm() <= kMaxPushForce_N))
      k.fail("push.force_world_N", fmt::format("must be finite, of norm <= {:g} N, got [{}, {}, {}]", kMaxPushForce_N,
                                               force.x(), force.y(), force.z()));
    k.in_range("push.start_s", c.push->start_s, 0, kMaxDuration_s, "s");
    k.in_range("push.duration_s", c.push->duration_s, 0, kMaxDuration_s, "s");
  }
  return problems;
}

void validate(const RunConfig& c) {
  const std::vector<control::ConfigProblem> problems = config_problems(c);
  if (!problems.empty()) throw std::invalid_argument(describe_problems(problems));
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
                 "qp_status,qp_iterations,qp_solve_us,controller_us,refactorized,active_inequalities\n");
  for (const TrajectorySample& s : samples) {
    // "{}" is the shortest decimal that reads back to the same double.
    fmt::format_to(std::back_inserter(b), "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n", s.t_s,
                   s.hand_reference_m.x(), s.hand_reference_m.y(), s.hand_reference_m.z(), s.hand_m.x(), s.hand_m.y(),
                   s.hand_m.z(), s.com_m.x(), s.com_m.y(), s.com_m.z(), s.e_hand_position_m, s.e_hand_orientation_rad,
                   s.e_com_m, s.e_posture_m, qp::to_string(s.qp_status), s.qp_iterations, s.qp_solve_us,
                   s.controller_us, s.refactorized ? 1 : 0, s.active_inequalities);
  }
  return fmt::to_string(b);
}

RunSummary run_simulation(const RunConfig& config, const std::string& out_dir) {
  return run_simulation(config, out_dir, static_cast<RunTrace*>(nullptr));
}

RunSummary run_simulation(const RunConfig& config, const std::string& out_dir,
                          std::vector<TrajectorySample>* trajectory) {
  RunTrace trace;
  const RunSummary s = run_simulation(config, out_dir, trajectory ? &trace : nullptr);
  if (trajectory) *trajectory = std::move(trace.square);
  return s;
}

namespace {

// Active inequalities of the last solve: entries of the active set at one side of a row or bound
// (equalities and fixed variables are "Equal").
int active_inequalities(const qp::Solver& solver) {
  int n = 0;
  for (const qp::ActiveConstraint& a : solver.active_set()) n += a.side != qp::ActiveConstraint::Side::Equal ? 1 : 0;
  return n;
}

}  // namespace

RunSummary run_simulation(const RunConfig& config, const std::string& out_dir, RunTrace* trace) {
  validate(config);
  if (!out_dir.empty()) {
    ensure_directory(out_dir);
    remove_stale_temporaries(out_dir);  // of a killed earlier run into the same directory
  }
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
  const std::unique_ptr<ScenarioRun> scenario = start_scenario(config, model, sim, controller);

  const int periods = static_cast<int>(std::lround(run_duration_s(config) * f));
  double qp_us = 0, controller_us = 0, recording_s = 0;
  long iterations = 0;
  RunSummary s;
  s.scenario = config.scenario;
  s.active_set.periods_with_inequality = s.active_set.inequalities_max = s.active_set.changes_max = 0;
  qp::Problem problem;
  long solved = 0, with_inequality = 0, inequalities = 0, inequality_changes = 0;

  const qp::Stopwatch loop;
  for (int k = 0; k < periods; ++k) {
    const double t = k / f;
    scenario->command(t, controller);
    const control::StepOutput& out = controller.step(sim.q(), sim.v());
    PeriodInfo info{out};
    if (!out.qp_failed) {
      info.active_inequalities = active_inequalities(controller.solver());
      const int equalities = static_cast<int>(controller.solver().active_set().size()) - info.active_inequalities;
      const int changes = out.qp_iterations - equalities;
      ++solved;
      with_inequality += info.active_inequalities > 0 ? 1 : 0;
      inequalities += info.active_inequalities;
      inequality_changes += changes;
      s.active_set.inequalities_max = std::max(s.active_set.inequalities_max, info.active_inequalities);
      s.active_set.inequality_changes_max = std::max(s.active_set.inequality_changes_max, changes);
    }
    scenario->record(t, controller, info);
    qp_us += out.qp_solve_us;
    controller_us += out.controller_us;
    iterations += out.qp_iterations;
    s.qp_failures += out.qp_failed ? 1 : 0;
    s.active_set.changes_max = std::max(s.active_set.changes_max, out.qp_iterations);
    s.active_set.periods_with_inequality += !out.qp_failed && info.active_inequalities > 0;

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
                        fmt::format("frugal simulate: {}, control period {}, t = {} s, f = {} Hz, r = {}, {}, status {}",
                                    to_string(config.scenario), k, t, f, config.controller.update_ratio,
                                    out.refactorized ? "G and C refreshed" : "G and C frozen",
                                    qp::to_string(out.status)));
      recording_s += recording.elapsed_s();
    }

    // The servos read the period's reference at the start of each physics step (s = i·h).
    sim.set_servo_reference(out.servo);
    bool stop = false;
    for (int i = 0; i < steps_per_period && !stop; ++i) {
      sim.step();
      // A state that blew up (MuJoCo's warnings: it then resets the state silently) counts as a fall
      // too: it must never be averaged in as a result. The time is the controller's clock.
      stop = sim.fallen() || sim.diverged() || !sim.q().allFinite() || !sim.v().allFinite();
      if (stop) {
        s.fell = true;
        s.fall_time_s = t + (i + 1) * sim.timestep();
        if (sim.diverged()) {
          s.diverged = true;
          s.divergence = sim.divergence();
        } else if (!sim.q().allFinite() || !sim.v().allFinite()) {
          s.diverged = true;
          s.divergence = "the simulated state is not finite";
        }
      }
    }
    ++s.control_periods;
    if (stop) break;
  }
  s.wall_time_s = loop.elapsed_s() - recording_s;

  s.duration_s = s.control_periods / f;  // simulated time actually run (shorter when it fell)
  s.control_frequency_hz = f;
  s.hand_gain = config.controller.hand.gain;
  s.update_ratio = config.controller.update_ratio;
  s.noise = config.controller.noise;
  s.seed = config.controller.seed;
  s.qp_solve_ms_per_s = qp_us / 1000 / s.duration_s;
  s.controller_ms_per_s = controller_us / 1000 / s.duration_s;
  s.qp_iterations_mean = static_cast<double>(iterations) / s.control_periods;
  if (solved > 0) {
    s.active_set.inequality_share = static_cast<double>(with_inequality) / solved;
    s.active_set.inequalities_mean = static_cast<double>(inequalities) / solved;
    if (!config.controller.warm_start) s.active_set.inequality_changes_mean = static_cast<double>(inequality_changes) / solved;
  }
  scenario->finish(s);

  if (!out_dir.empty()) {
    write_file_atomic(out_dir + "/trajectory.csv", scenario->trajectory_csv());
    nlohmann::json j = to_json(s);
    j["config"] = to_json(config);
    j["schema"] = kSimulateSchema;
    // Written last: its presence means the run finished and its files are complete.
    write_file_atomic(out_dir + "/summary.json", j.dump(2) + "\n");
  }
  if (trace) {
    scenario->hand_over(*trace);
    trace->final_q = sim.q();
  }
  return s;
}

}  // namespace frugal::experiment

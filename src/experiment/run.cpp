// The closed loop of the experiment (issue "The loop"):
//   setup:  the controller's model::Model and the simulator's own MuJoCo from one robot description;
//           the simulated robot starts at its nominal standing state (no settling phase: the
//           controller is reset from the measured state at t = 0 and holds it from the first period);
//   period: measured (q, v) → controller.step(t, q, v, ξ*(t)) → servo references (and τ_ff) →
//           N physics steps, with N·dt = 1/f exactly (see physics_steps_per_period);
//   measures of Table I on the simulated state at the start of every period, with our own
//           model::Data, outside the controller's timed effort.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <fmt/format.h>
#include <stdexcept>

#include "experiment/io.hpp"
#include "experiment/measures.hpp"
#include "experiment/run.hpp"
#include "experiment/square.hpp"
#include "qp/qp_file.hpp"

namespace frugal::experiment {

namespace {

void require(bool ok, const std::string& message) {
  if (!ok) throw std::invalid_argument(message);
}

// Range checks that record a ConfigProblem per value outside its interval (NaN never is inside).
class Checker {
 public:
  explicit Checker(std::vector<ConfigProblem>& out) : out_(out) {}
  enum End { Closed, Open };
  // what must be in [lo, hi] (or open ends) unit.
  void real(const std::string& field, double x, const char* what, double lo, double hi, const char* unit,
            End lo_end = Closed, End hi_end = Closed) {
    const bool ok = (lo_end == Closed ? x >= lo : x > lo) && (hi_end == Closed ? x <= hi : x < hi);
    if (!ok)
      add(field, fmt::format("{}", x),
          fmt::format("{} must be in {}{}, {}{}{}{}", what, lo_end == Closed ? "[" : "(", lo, hi,
                      hi_end == Closed ? "]" : ")", *unit ? " " : "", unit));
  }
  void integer(const std::string& field, long long x, const char* what, long long lo, long long hi) {
    if (x < lo || x > hi) add(field, std::to_string(x), fmt::format("{} must be an integer in [{}, {}]", what, lo, hi));
  }
  void add(const std::string& field, std::string value, std::string message) {
    out_.push_back({field, std::move(value), std::move(message)});
  }

 private:
  std::vector<ConfigProblem>& out_;
};

std::string vector_text(const Eigen::Vector3d& v) { return fmt::format("[{}, {}, {}]", v.x(), v.y(), v.z()); }

// The solver's settings as a configuration file may set them (controller.qp.*).
void qp_problems(Checker& c, const qp::Settings& q, const std::string& at) {
  using E = Checker::End;
  c.integer(at + "max_iterations", q.max_iterations, "the QP's iteration cap", 1, 10'000'000);
  c.real(at + "feasibility_tol", q.feasibility_tol, "the QP's feasibility tolerance", 0, 1, "", E::Open, E::Open);
  c.real(at + "zero_row_tol", q.zero_row_tol, "the QP's zero-row tolerance", 0, 1, "", E::Closed, E::Open);
  c.real(at + "dependency_tol", q.dependency_tol, "the QP's dependency tolerance", 0, 1, "", E::Open, E::Open);
  c.real(at + "dependent_residual_tol", q.dependent_residual_tol, "the QP's dependent-residual tolerance", 0, 1, "",
         E::Closed, E::Open);
  c.real(at + "stationarity_check_tol", q.stationarity_check_tol, "the QP's stationarity check tolerance", 0, 1, "",
         E::Open, E::Closed);
  c.real(at + "proximal_epsilon", q.proximal_epsilon, "the QP's proximal epsilon", 0, 1e3, "", E::Open);
  c.integer(at + "proximal_max_outer", q.proximal_max_outer, "the QP's proximal outer-iteration cap", 1, 1'000'000);
  c.real(at + "proximal_tol", q.proximal_tol, "the QP's proximal step tolerance", 0, 1, "", E::Open, E::Open);
  c.real(at + "proximal_stationarity_tol", q.proximal_stationarity_tol, "the QP's proximal stationarity tolerance", 0,
         1, "", E::Open, E::Open);
}

// The controller's fields (controller.*). Ranges keep every term of the QP finite and meaningful.
void controller_problems(Checker& c, const control::ControllerConfig& k, const std::string& at) {
  using E = Checker::End;
  c.real(at + "control_frequency_hz", k.control_frequency_hz, "control frequency", 0, 1000, "Hz", E::Open);
  c.real(at + "hand_gain", k.hand_gain, "hand gain", 0, 1e7, "1/s²", E::Open);
  c.real(at + "hand_position_weight", k.hand_position_weight, "hand position weight", 0, 1e8, "");
  c.real(at + "hand_orientation_weight", k.hand_orientation_weight, "hand orientation weight", 0, 1e8, "");
  c.real(at + "com_gain", k.com_gain, "CoM gain", 0, 1e7, "1/s²");
  c.real(at + "com_weight_xy", k.com_weight_xy, "CoM weight (x, y)", 0, 1e8, "");
  c.real(at + "com_weight_z", k.com_weight_z, "CoM weight (z)", 0, 1e8, "");
  c.real(at + "posture_gain", k.posture_gain, "posture gain", 0, 1e7, "1/s²");
  c.real(at + "posture_weight_left_arm", k.posture_weight_left_arm, "posture weight (left arm)", 0, 1e8, "");
  c.real(at + "posture_weight_other", k.posture_weight_other, "posture weight (other joints)", 0, 1e8, "");
  c.real(at + "force_weight", k.force_weight, "contact force weight", 0, 1e8, "", E::Open);
  c.real(at + "foot_gain", k.foot_gain, "foot gain", 0, 1e7, "1/s²");
  c.real(at + "friction_coefficient", k.friction_coefficient, "friction coefficient", 0, 10, "", E::Open);
  c.real(at + "torque_limit_scale", k.torque_limit_scale, "torque limit scale", 0, 10, "", E::Open);
  c.real(at + "damper_influence_rad", k.damper_influence_rad, "damper influence distance", 0, M_PI, "rad", E::Open);
  c.real(at + "damper_security_rad", k.damper_security_rad, "damper security margin", 0,
         std::isfinite(k.damper_influence_rad) ? k.damper_influence_rad : 0, "rad (below the influence distance)",
         E::Closed, E::Open);
  c.real(at + "damper_xi", k.damper_xi, "damper coefficient", 0, 1e3, "", E::Open);
  c.integer(at + "update_ratio", k.update_ratio, "update ratio", 1, 1'000'000);
  qp_problems(c, k.qp, at + "qp.");
  c.real(at + "noise", k.noise, "noise amplitude", 0, 1e3, "");
  c.real(at + "reference_lead", k.reference_lead, "reference lead", 0, 1, "periods");
}

}  // namespace

std::vector<ConfigProblem> config_problems(const RunConfig& c) {
  using E = Checker::End;
  std::vector<ConfigProblem> out;
  Checker check(out);
  controller_problems(check, c.controller, "controller.");
  check.real("sim.timestep_s", c.sim.timestep_s, "physics time step", 1e-5, 1e-2, "s");
  check.real("sim.friction", c.sim.friction, "simulated friction", 0, 10, "", E::Open);
  check.real("square.side_m", c.square.side_m, "square side", 0, 1, "m", E::Open);
  check.real("square.lap_s", c.square.lap_s, "square lap time", 0.1, kMaxDuration_s, "s");
  const std::size_t before_duration = out.size();
  check.real("duration_s", c.duration_s, "simulated duration", 0, kMaxDuration_s, "s", E::Open);
  const double f = c.controller.control_frequency_hz, dt = c.sim.timestep_s;
  const bool rates_ok = f > 0 && f <= 1000 && dt >= 1e-5 && dt <= 1e-2;
  if (out.size() == before_duration && rates_ok) {
    const long periods = std::lround(c.duration_s * f);
    const long steps = periods * physics_steps_per_period(f, dt);
    if (periods < 1)
      check.add("duration_s", fmt::format("{}", c.duration_s),
                fmt::format("simulated duration is shorter than one control period at {} Hz ({} s)", f, 1 / f));
    else if (steps > kMaxPhysicsSteps)
      check.add("duration_s", fmt::format("{}", c.duration_s),
                fmt::format("simulated duration at a physics step of {} s and {} Hz is {} physics steps, more "
                            "than the limit of {} (shorten the run or lengthen sim.timestep_s)",
                            dt, f, steps, kMaxPhysicsSteps));
  }
  if (c.push) {
    const sim::Push& p = *c.push;
    const double norm = p.force_world_N.norm();
    if (!p.force_world_N.allFinite() || !(norm <= 1e9))
      check.add("push.force_world_N", vector_text(p.force_world_N), "push force must be finite, of norm ≤ 1e9 N");
    check.real("push.start_s", p.start_s, "push start", 0, kMaxDuration_s, "s");
    check.real("push.duration_s", p.duration_s, "push duration", 0, kMaxDuration_s, "s");
  }
  return out;
}

void validate(const RunConfig& c) {
  const std::vector<ConfigProblem> problems = config_problems(c);
  if (!problems.empty()) throw std::invalid_argument(describe(problems));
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
  using Clock = std::chrono::steady_clock;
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
  controller.reset(sim.q(), sim.v());
  const SquareTrajectory square(controller.hand_pose_at_reset(), config.square);
  const Eigen::Vector3d com_target = controller.com_target();
  // Desired posture for e_post: the nominal joint angles, with the base at its initial pose.
  Eigen::VectorXd q_desired = model.nominal_q();
  q_desired.head<7>() = sim.q().head<7>();
  Measures measures(model, q_desired);

  const bool servo_rate =
      config.controller.reference_sampling == control::ControllerConfig::ReferenceSampling::ServoRate;
  const double physics_dt = sim.timestep();
  Eigen::VectorXd q_servo(model.nj()), v_servo(model.nj());
  const int periods = static_cast<int>(std::lround(config.duration_s * f));
  std::vector<TrajectorySample> samples;
  samples.reserve(static_cast<std::size_t>(periods));
  RunningStat e_x, e_r, e_com, e_post;
  double qp_us = 0, controller_us = 0, recording_s = 0;
  long iterations = 0;
  RunSummary s;
  qp::Problem problem;

  const auto start = Clock::now();
  for (int k = 0; k < periods; ++k) {
    const double t = k / f;
    const control::HandReference ref = square.at(t);
    const control::StepOutput& out = controller.step(t, sim.q(), sim.v(), ref);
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

    if (!config.record_qp_dir.empty()) {  // not part of the loop's wall time
      const auto r0 = Clock::now();
      problem.name = fmt::format("{:06d}", k);
      // The .qp format stores G exactly symmetric; the solver factorizes G's lower triangle
      // (Eigen LLT<Lower>), so that triangle mirrored is the problem it actually solved.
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
      recording_s += std::chrono::duration<double>(Clock::now() - r0).count();
    }

    // Each physics step's servo torque is computed from the state at its start, so the references it
    // reads are those at s = i·h into the period (held ones: set once).
    if (config.controller.feedforward_torque) sim.set_feedforward(out.tau_ff);
    bool stop = false;
    for (int i = 0; i < steps_per_period && !stop; ++i) {
      if (i == 0 || servo_rate) {
        controller.servo_references(i * physics_dt, q_servo, v_servo);
        sim.set_references(q_servo, v_servo);
      }
      sim.step();
      // A state that blew up (MuJoCo's warnings: it then resets the state silently) counts as a fall
      // too: it must never be averaged in as a result. The time is the controller's clock.
      stop = sim.fallen() || sim.diverged() || !sim.q().allFinite() || !sim.v().allFinite();
      if (stop) {
        s.fell = true;
        s.fall_time_s = t + (i + 1) * physics_dt;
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
  s.wall_time_s = std::chrono::duration<double>(Clock::now() - start).count() - recording_s;

  s.duration_s = s.control_periods / f;  // simulated time actually run (shorter when it fell)
  s.control_frequency_hz = f;
  s.hand_gain = config.controller.hand_gain;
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

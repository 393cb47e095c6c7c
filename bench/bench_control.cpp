// One control period of the whole-body controller (model terms + assembly + solve + integration)
// at the reference setting (f = 200 Hz, k = 18000), from the nominal posture with a small
// perturbation. Counters: the time inside the QP solver and the active-set iterations per period.
//   ControllerPeriod/r1        G, C and the factorization refreshed every period (the reference case)
//   ControllerPeriod/r22       update ratio 22: the mean over a refresh and 21 frozen periods
//   ControllerPeriod/frozen    frozen periods only (vectors from the state, solve with the kept factorization)
//   ControllerPeriod/r1_warm   r = 1 with the QP warm started from the previous active set
//   KidPeriod/eliminate        the kid (URDF, 6 mimic gripper followers, 2 passive toes) at r = 1,
//                              followers eliminated from the QP (n = 60, m = 80)
//   KidPeriod/constrain        the same with the followers kept and one equality row each (n = 66, m = 86)
// and the period as the closed loop meets it (LoopPeriod): frugal simulate's loop on the square
// (scenario targets, controller step, servo reference, 1/(f·h) physics steps, the scenario's
// measures), so that each step starts with the caches as the simulator and the measures left them.
// One iteration is one control period; its time is the controller's (StepOutput::controller_us),
// so the mean is the effort per period (× f: per second of motion). 8 s laps of the square,
// restarted at their end.
//   LoopPeriod/cheap           25 Hz, k = 396, r = 11, warm start, model_terms at_refresh (the
//                              tuner's cheapest of `make run`, docs/benchmarks.md)
//   LoopPeriod/reference       200 Hz, k = 18000, r = 1, cold (the reference of Table I)
//   …_stages                   the same with StepOutput::stages timed (a few clock reads more per
//                              period): per-stage medians as counters, over the frozen and over the
//                              refreshed periods apart
#include <benchmark/benchmark.h>

#include <iterator>
#include <memory>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "control/controller.hpp"
#include "experiment/run.hpp"
#include "experiment/scenario.hpp"
#include "model/model.hpp"
#include "qp/replay.hpp"
#include "sim/simulator.hpp"

namespace {

using namespace frugal;

struct Setup {
  Eigen::VectorXd q, v;
  control::FrameReference hand;
};

Setup make_setup(const model::Model& model) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> unit(-1, 1);
  Setup s;
  s.q = model.nominal_q();
  for (const auto& j : model.joints()) {
    double qj = s.q[j.q_index] + 0.005 * unit(rng);
    if (j.upper > j.lower) qj = std::min(std::max(qj, j.lower + 0.02), j.upper - 0.02);
    s.q[j.q_index] = qj;
  }
  s.v = Eigen::VectorXd::NullaryExpr(model.nv(), [&] { return 0.02 * unit(rng); });
  model::Data data(model);
  model::compute_terms(model, data, s.q, s.v);
  s.hand.pose = model::frame_pose(model, data, model.left_hand());
  s.hand.pose.p += Eigen::Vector3d(0, 0.002, 0.002);
  s.hand.velocity << 0, 0.1, 0.1, 0, 0, 0;
  return s;
}

void run_periods(benchmark::State& state, const model::Model& model, const control::ControllerConfig& config) {
  control::WholeBodyController controller(model, config);
  const Setup s = make_setup(model);
  controller.reset(model.nominal_q(), Eigen::VectorXd::Zero(model.nv()));
  controller.set_frame_target(0, s.hand);
  controller.step(s.q, s.v);  // the first period always refreshes
  double qp_us = 0, iterations = 0;
  long periods = 0, failures = 0;
  for (auto _ : state) {
    controller.set_frame_target(0, s.hand);
    const control::StepOutput& out = controller.step(s.q, s.v);
    benchmark::DoNotOptimize(out.servo.q0.data());
    qp_us += out.qp_solve_us;
    iterations += out.qp_iterations;
    failures += out.qp_failed;
    ++periods;
  }
  state.counters["qp_solve_us"] = qp_us / periods;
  state.counters["qp_iterations"] = iterations / periods;
  state.counters["qp_failures"] = static_cast<double>(failures);
  state.counters["n"] = controller.layout().n;
  state.counters["m"] = controller.layout().m;
}

void ControllerPeriod(benchmark::State& state, int update_ratio, bool warm_start) {
  static const model::Model model = model::Model::load();
  control::ControllerConfig config;
  config.update_ratio = update_ratio;
  config.warm_start = warm_start;
  run_periods(state, model, config);
}

void KidPeriod(benchmark::State& state, control::MimicMethod method) {
  static const model::Model model = model::Model::load(std::string(FRUGAL_MODELS_DIR) + "/kid/robot.json");
  control::ControllerConfig config;
  config.mimic_joints = method;
  run_periods(state, model, config);
}

// The closed loop of run_simulation (src/experiment/run.cpp) with the controller's period exposed.
class Loop {
 public:
  explicit Loop(const experiment::RunConfig& config)
      : config_(config),
        model_(model::Model::load()),
        steps_per_period_(experiment::physics_steps_per_period(config.controller.control_frequency_hz, config.sim.timestep_s)),
        periods_(static_cast<int>(config.duration_s * config.controller.control_frequency_hz + 0.5)),
        sim_(model_.description(), sim_settings(config, steps_per_period_)),
        controller_(model_, config.controller) {
    restart();
  }

  void set_stage_timing(bool on) { controller_.set_stage_timing(on); }
  double frequency_hz() const { return config_.controller.control_frequency_hz; }

  // One period; the next lap starts when this one is over or the robot fell.
  const control::StepOutput& period() {
    if (k_ == periods_ || fell_) restart();
    const double t = k_ / frequency_hz();
    scenario_->command(t, controller_);
    const control::StepOutput& out = controller_.step(sim_.q(), sim_.v());
    scenario_->record(t, controller_, experiment::PeriodInfo{out});
    sim_.set_servo_reference(out.servo);
    for (int i = 0; i < steps_per_period_ && !fell_; ++i) {
      sim_.step();
      fell_ = sim_.fallen() || sim_.diverged();
    }
    ++k_;
    return out;
  }
  bool fell() const { return fell_; }

 private:
  static sim::Settings sim_settings(const experiment::RunConfig& c, int steps) {
    sim::Settings s = c.sim;
    s.timestep_s = 1.0 / (c.controller.control_frequency_hz * steps);
    return s;
  }
  void restart() {
    sim_.reset_to_nominal();
    controller_.reset(sim_.q(), sim_.v());
    scenario_ = experiment::start_scenario(config_, model_, sim_, controller_);
    k_ = 0;
    fell_ = false;
  }

  experiment::RunConfig config_;
  model::Model model_;
  int steps_per_period_, periods_;
  sim::Simulator sim_;
  control::WholeBodyController controller_;
  std::unique_ptr<experiment::ScenarioRun> scenario_;
  int k_ = 0;
  bool fell_ = false;
};

experiment::RunConfig loop_config(bool cheap) {
  experiment::RunConfig c;  // the reference: 200 Hz, k = 18000, r = 1, cold
  if (cheap) {
    c.controller.control_frequency_hz = 25;
    c.controller.hand.gain = 396;
    c.controller.update_ratio = 11;
    c.controller.warm_start = true;
    c.controller.model_terms = control::ModelTerms::AtRefresh;
  }
  return c;
}

// The stages of StageTimes, by name, for the counters.
constexpr std::pair<const char*, double control::StageTimes::*> kStages[] = {
    {"refresh_check", &control::StageTimes::refresh_check}, {"model_terms", &control::StageTimes::model_terms},
    {"matrices", &control::StageTimes::matrices},           {"task_targets", &control::StageTimes::task_targets},
    {"objective", &control::StageTimes::objective},         {"bounds", &control::StageTimes::bounds},
    {"solve", &control::StageTimes::solve},                 {"result", &control::StageTimes::result},
    {"torque", &control::StageTimes::torque},               {"servo", &control::StageTimes::servo}};

void LoopPeriod(benchmark::State& state, bool cheap, bool stages) {
  static Loop cheap_loop(loop_config(true)), reference_loop(loop_config(false));
  Loop& loop = cheap ? cheap_loop : reference_loop;
  loop.set_stage_timing(stages);
  // Per period, apart for frozen and refreshed periods: the stages, then the whole period.
  constexpr std::size_t kCount = std::size(kStages);
  std::vector<double> frozen[kCount + 1], refreshed[kCount + 1];
  double qp_us = 0, refreshes = 0, periods = 0, falls = 0;
  for (auto _ : state) {
    const control::StepOutput& out = loop.period();
    state.SetIterationTime(out.controller_us * 1e-6);
    qp_us += out.qp_solve_us;
    refreshes += out.refactorized;
    falls += loop.fell();
    std::vector<double>* kind = out.refactorized ? refreshed : frozen;
    for (std::size_t i = 0; i < kCount; ++i) kind[i].push_back(out.stages.*kStages[i].second);
    kind[kCount].push_back(out.controller_us);
    ++periods;
  }
  if (falls > 0) state.SkipWithError("the robot fell");
  state.counters["qp_solve_us"] = qp_us / periods;  // mean per period, as the controller's time
  state.counters["refresh_share"] = refreshes / periods;
  state.counters["f_hz"] = loop.frequency_hz();
  // Medians [µs]: "frozen_…" over the frozen periods, "refreshed_…" over the others.
  for (auto [prefix, kind] : {std::pair{"frozen_", frozen}, {"refreshed_", refreshed}}) {
    if (kind[kCount].empty()) continue;
    state.counters[std::string(prefix) + "period"] = qp::median(kind[kCount]);
    if (stages)
      for (std::size_t i = 0; i < kCount; ++i) state.counters[std::string(prefix) + kStages[i].first] = qp::median(kind[i]);
  }
}

// 1000 periods: five laps at 25 Hz, 0.6 of one at 200 Hz.
BENCHMARK_CAPTURE(LoopPeriod, cheap, true, false)->UseManualTime()->Iterations(1000)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(LoopPeriod, cheap_stages, true, true)->UseManualTime()->Iterations(1000)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(LoopPeriod, reference, false, false)->UseManualTime()->Iterations(1000)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(LoopPeriod, reference_stages, false, true)->UseManualTime()->Iterations(1000)->Unit(benchmark::kMicrosecond);

BENCHMARK_CAPTURE(ControllerPeriod, r1, 1, false)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(ControllerPeriod, r22, 22, false)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(ControllerPeriod, frozen, 1000000, false)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(ControllerPeriod, r1_warm, 1, true)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(KidPeriod, eliminate, control::MimicMethod::Eliminate)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(KidPeriod, constrain, control::MimicMethod::Constrain)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();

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
#include <benchmark/benchmark.h>

#include <random>
#include <string>

#include "control/controller.hpp"
#include "model/model.hpp"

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

BENCHMARK_CAPTURE(ControllerPeriod, r1, 1, false)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(ControllerPeriod, r22, 22, false)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(ControllerPeriod, frozen, 1 << 30, false)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(ControllerPeriod, r1_warm, 1, true)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(KidPeriod, eliminate, control::MimicMethod::Eliminate)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(KidPeriod, constrain, control::MimicMethod::Constrain)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();

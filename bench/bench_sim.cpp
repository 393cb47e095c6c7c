// Cost of the dynamic simulation: one physics step (servos + MuJoCo step with 8 foot contacts), and one
// second of simulated standing (1000 steps at 1 kHz, references refreshed at 200 Hz as the controller does).
#include <benchmark/benchmark.h>

#include "model/robot_description.hpp"
#include "sim/simulator.hpp"

namespace {

frugal::sim::Simulator make_sim() {
  return frugal::sim::Simulator(frugal::model::load_robot_description(frugal::model::default_robot_path()));
}

void BM_PhysicsStep(benchmark::State& state) {
  auto sim = make_sim();
  for (int i = 0; i < 500; ++i) sim.step();  // settled on its contacts
  for (auto _ : state) {
    sim.step();
    benchmark::DoNotOptimize(sim.q().data());
  }
}
BENCHMARK(BM_PhysicsStep)->Unit(benchmark::kMicrosecond);

void BM_OneSecondStanding(benchmark::State& state) {
  auto sim = make_sim();
  const frugal::model::ServoReference hold = frugal::model::ServoReference::hold(
      sim.nominal_q().tail(sim.nj()), Eigen::VectorXd::Zero(sim.nj()), Eigen::VectorXd::Zero(sim.nj()));
  for (auto _ : state) {
    state.PauseTiming();
    sim.reset_to_nominal();
    state.ResumeTiming();
    for (int i = 0; i < 1000; ++i) {
      if (i % 5 == 0) sim.set_servo_reference(hold);
      sim.step();
    }
    benchmark::DoNotOptimize(sim.q().data());
  }
}
BENCHMARK(BM_OneSecondStanding)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();

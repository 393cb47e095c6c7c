// One simulated second of the closed loop (controller + 1 kHz physics + measures) at the reference
// setting (200 Hz, k = 18000, r = 1), and at r = 22. Target: ≥ 10 simulated seconds per wall second.
// Setup (loading the MJCF twice, building the controller) is excluded: the time is the loop's own
// (RunSummary::wall_time_s), reported through manual timing.
#include <benchmark/benchmark.h>

#include <vector>

#include "experiment/run.hpp"
#include "qp/replay.hpp"

namespace {

void BM_ClosedLoopOneSecond(benchmark::State& state) {
  frugal::experiment::RunConfig c;
  c.duration_s = 1.0;
  c.controller.update_ratio = static_cast<int>(state.range(0));
  double simulated = 0, wall = 0, qp_ms = 0, controller_ms = 0;
  for (auto _ : state) {
    const frugal::experiment::RunSummary s = frugal::experiment::run_simulation(c);
    if (s.fell) state.SkipWithError("the robot fell");
    state.SetIterationTime(s.wall_time_s);
    simulated += s.duration_s;
    wall += s.wall_time_s;
    qp_ms += s.qp_solve_ms_per_s * s.duration_s;
    controller_ms += s.controller_ms_per_s * s.duration_s;
  }
  state.counters["sim_s_per_wall_s"] = simulated / wall;
  state.counters["qp_ms_per_sim_s"] = qp_ms / simulated;
  state.counters["controller_ms_per_sim_s"] = controller_ms / simulated;
}
BENCHMARK(BM_ClosedLoopOneSecond)->Arg(1)->Arg(22)->ArgName("r")->UseManualTime()->Unit(benchmark::kMillisecond)
    ->MinTime(2.0);

// One controller period (model terms + assembly + solve + integration) at the reference setting,
// on the states the controller really meets: every period of an 8 s reference run of the square
// (the whole lap, corners included). Median and p90 of the per-period steady-clock times, in µs;
// bench_control times a single perturbed state instead.
void BM_ControllerPeriodAlongTheSquare(benchmark::State& state) {
  frugal::experiment::RunConfig c;
  c.duration_s = 8.0;
  std::vector<double> period_us, qp_us;
  std::vector<frugal::experiment::TrajectorySample> samples;
  for (auto _ : state) {
    const frugal::experiment::RunSummary s = frugal::experiment::run_simulation(c, "", &samples);
    if (s.fell) state.SkipWithError("the robot fell");
    state.SetIterationTime(s.wall_time_s);
    for (const auto& p : samples) {
      period_us.push_back(p.controller_us);
      qp_us.push_back(p.qp_solve_us);
    }
  }
  state.counters["period_median_us"] = frugal::qp::median(period_us);
  state.counters["period_p90_us"] = frugal::qp::percentile_nearest_rank(period_us, 0.9);
  state.counters["qp_median_us"] = frugal::qp::median(qp_us);
  state.counters["periods"] = static_cast<double>(period_us.size());
}
BENCHMARK(BM_ControllerPeriodAlongTheSquare)->UseManualTime()->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace

BENCHMARK_MAIN();

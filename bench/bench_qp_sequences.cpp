// Benchmark of the QP solver on recorded closed-loop QP sequences (bench/data/qp_sequences/, how they
// were recorded in its README.md): the QPs where inequalities bind, unlike the standing square's.
//
//   walk    a stretch of the walk at 200 Hz, r = 1, across lift-offs and touch-downs
//   push    the standing robot pushed on the torso near its limit (friction and force bounds active)
//
// per sequence, solved in order as the controller would:
//   Cold/<seq>              factorize + cold solve, every problem
//   Frozen/<seq>/R          G, C factorized on every R-th problem only (frozen in between), cold solve
//   WarmFrozen/<seq>/R      the same, warm-started from the previous active set (R = 1: warm only)
//   SingleCold/<seq>, SingleWarmFrozen/<seq>/R  Cold and WarmFrozen with Settings::factor_precision =
//                           Single (J in float, refined in double), for the ratio against double
//
// One benchmark iteration is one problem (cycling over the sequence). Each solve is also timed with a
// steady clock; the counters give per solve the median and p99 including the factorization of the
// solves that do one (median_us, p99_us) and of the solve alone (median_solve_us), the active-set
// changes (adds + drops, Info::iterations: mean and max), the active inequalities at the solution
// (mean, max), the solves not optimal, and what freezing costs: max ‖x − x_exact‖∞ over the sequence.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdlib>
#include <map>
#include <string>
#include <vector>

#include "qp/qp_sequence.hpp"
#include "qp/replay.hpp"
#include "qp/solver.hpp"
#include "timed_sequence.hpp"

namespace {

using frugal::qp::Problem;

const char* const kSequences[] = {"walk", "push"};

std::string data_dir() {
  if (const char* d = std::getenv("FRUGAL_BENCHDATA")) return d;
  return FRUGAL_BENCHDATA_DIR;
}

// Inequalities in a final active set: rows or bounds at one side, not equalities or fixed variables.
int active_inequalities(const std::vector<frugal::qp::ActiveConstraint>& set) {
  int n = 0;
  for (const auto& a : set) n += a.side != frugal::qp::ActiveConstraint::Side::Equal;
  return n;
}

const std::vector<Problem>& sequence(int which) {
  static std::map<int, std::vector<Problem>> cache;
  auto& seq = cache[which];
  if (seq.empty()) seq = frugal::qp::read_qp_sequence(data_dir() + "/qp_sequences/" + kSequences[which] + ".qps");
  return seq;
}

void run(benchmark::State& state, int which, int update_ratio, bool warm_start,
         const frugal::qp::Settings& settings = {}) {
  const std::vector<Problem>& seq = sequence(which);
  state.SetLabel(kSequences[which]);
  frugal::bench::TimedSequence timed(seq.front().n(), seq.front().m(), settings);
  const frugal::qp::Solver& solver = timed.solver();
  double changes = 0, inequalities = 0;
  int changes_max = 0, inequalities_max = 0;
  std::size_t k = 0;
  for (auto _ : state) {
    timed.step(seq[k], k, update_ratio, warm_start);
    const int it = solver.info().iterations, ineq = active_inequalities(solver.active_set());
    changes += it;
    changes_max = std::max(changes_max, it);
    inequalities += ineq;
    inequalities_max = std::max(inequalities_max, ineq);
    k = (k + 1) % seq.size();
  }
  const double count = double(timed.steps());
  state.counters["qps"] = double(seq.size());
  timed.set_counters(state);
  state.counters["changes_mean"] = changes / count;
  state.counters["changes_max"] = changes_max;
  state.counters["active_ineq_mean"] = inequalities / count;
  state.counters["active_ineq_max"] = inequalities_max;
  frugal::qp::ReplayOptions options;  // accuracy cost of the schedule, outside the timed loop
  options.update_ratio = update_ratio;
  options.warm_start = warm_start;
  options.settings = settings;
  state.counters["dev_max"] = frugal::qp::replay(seq, options).max_deviation_inf;
}

void Cold(benchmark::State& state) { run(state, int(state.range(0)), 1, false); }
void Frozen(benchmark::State& state) { run(state, int(state.range(0)), int(state.range(1)), false); }
void WarmFrozen(benchmark::State& state) { run(state, int(state.range(0)), int(state.range(1)), true); }
frugal::qp::Settings single() {
  frugal::qp::Settings s;
  s.factor_precision = frugal::qp::FactorPrecision::Single;
  return s;
}
void SingleCold(benchmark::State& state) { run(state, int(state.range(0)), 1, false, single()); }
void SingleWarmFrozen(benchmark::State& state) { run(state, int(state.range(0)), int(state.range(1)), true, single()); }

// Two passes over each sequence (their lengths are in bench/data/qp_sequences/README.md).
constexpr benchmark::IterationCount kIterations = 2 * 100;
BENCHMARK(Cold)->ArgName("seq")->Arg(0)->Arg(1)->Iterations(kIterations)->Unit(benchmark::kMicrosecond);
BENCHMARK(Frozen)
    ->ArgNames({"seq", "R"})
    ->ArgsProduct({{0, 1}, {5, 20}})
    ->Iterations(kIterations)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(WarmFrozen)
    ->ArgNames({"seq", "R"})
    ->ArgsProduct({{0, 1}, {1, 5, 20}})
    ->Iterations(kIterations)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(SingleCold)->ArgName("seq")->Arg(0)->Arg(1)->Iterations(kIterations)->Unit(benchmark::kMicrosecond);
BENCHMARK(SingleWarmFrozen)
    ->ArgNames({"seq", "R"})
    ->ArgsProduct({{0, 1}, {1, 5, 20}})
    ->Iterations(kIterations)
    ->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();

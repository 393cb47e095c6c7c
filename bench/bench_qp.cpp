// Benchmark of the QP solver on the controller-like family (bench/qp_family.hpp): a slowly
// drifting sequence of 1000 problems, n = 72, m = 92, solved in order as the controller would.
//
//   Cold            factorize + cold solve, every problem
//   Warm            factorize + solve warm-started from the previous active set
//   Frozen/R        factorize G, C on every R-th problem only (frozen in between), cold solve
//   WarmFrozen/R    the same, warm-started
//   WarmFrozenEvicted/R  the same, with 8 MiB of other memory written between solves (outside the
//                   per-solve clock, but inside Google Benchmark's own time column), as
//                   the simulator and the model do between two control periods in the closed loop:
//                   the solver then reads its matrices from the outer caches or memory
//   WarmFrozenEvictedToMemory/R  the same with 64 MiB, more than the last-level cache: everything
//                   the solve reads comes from memory, as in the closed loop's slow phases
//   ColdNoEquilibration  Cold with Settings::equilibrate off: on these QPs (every G_jj and row norm
//                   inside [2^-64, 2^64]) the scaling is the identity, so this must match Cold
//   ColdRescaled/e  Cold on the same sequence in other units: the torque rows (and their bounds)
//                   times 2^e, G and a times 2^-e, so that equilibration triggers (e = 70) and
//                   solves the equivalent scaled problem; e = 0 is Cold itself, for the ratio
//   SingleCold, SingleWarmFrozen/R, SingleWarmFrozenEvicted/R, SingleWarmFrozenEvictedToMemory/R
//                   Cold and the warm frozen rows with Settings::factor_precision = Single (J in
//                   float, products in double, the solution refined in double): the ratio to double
//   SizeCold/n, SizeWarm/n  Cold and Warm on the family for another joint count, n = 30 + joints
//                   variables (n = 72, 74, 77, 80): what sizes that are not multiples of 8 cost
//                   against the n³ scaling from 72
//
// One benchmark iteration is one problem of the sequence (cycling). Each solve is also timed
// with a steady clock, so the counters give the median and p99 per solve — the figures the
// issue's targets are about — including the factorization for the solves that do one
// (median_us, p99_us) and without it (median_solve_us), plus mean iterations, the active fraction,
// and what freezing costs in accuracy: median and max of ‖x − x_exact‖∞ against fresh solves.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <vector>

#include "qp/replay.hpp"
#include "qp/solver.hpp"
#include "qp_family.hpp"
#include "timed_sequence.hpp"

namespace {

using frugal::bench::QpFamily;

const std::vector<frugal::qp::Problem>& sequence() {
  static const std::vector<frugal::qp::Problem> seq = QpFamily().sequence(1000);
  return seq;
}

// The family for a joint count and its sequence, built once per size.
struct Sized {
  QpFamily family;
  std::vector<frugal::qp::Problem> seq;
  explicit Sized(int joints) : family(20240613, {}, joints), seq(family.sequence(1000)) {}
};
const Sized& sized(int joints) {
  static std::map<int, std::unique_ptr<Sized>> cache;
  auto& s = cache[joints];
  if (!s) s = std::make_unique<Sized>(joints);
  return *s;
}

// The default sequence in other units (see ColdRescaled): the same solutions.
const std::vector<frugal::qp::Problem>& rescaled_sequence(int e) {
  static std::map<int, std::vector<frugal::qp::Problem>> cache;
  auto& seq = cache[e];
  if (seq.empty()) {
    seq = sequence();
    const double up = std::ldexp(1.0, e), down = std::ldexp(1.0, -e);
    for (frugal::qp::Problem& p : seq) {
      p.C.middleRows(QpFamily::kEqualities, QpFamily::kTorqueRows) *= up;
      p.l.segment(QpFamily::kEqualities, QpFamily::kTorqueRows) *= up;
      p.u.segment(QpFamily::kEqualities, QpFamily::kTorqueRows) *= up;
      p.G *= down;
      p.a *= down;
    }
  }
  return seq;
}

void run(benchmark::State& state, int update_ratio, bool warm_start, std::size_t evict_bytes = 0,
         const std::vector<frugal::qp::Problem>* sequence_in = nullptr, const QpFamily* family_in = nullptr,
         const frugal::qp::Settings& settings = {}) {
  std::vector<double> other(evict_bytes / sizeof(double), 1.0);
  static const QpFamily default_family;
  const QpFamily& family = family_in ? *family_in : default_family;
  const auto& seq = sequence_in ? *sequence_in : sequence();
  frugal::bench::TimedSequence timed(family.n(), family.m(), settings);
  const frugal::qp::Solver& solver = timed.solver();
  double iterations = 0, active = 0;
  std::size_t k = 0;

  for (auto _ : state) {
    // (Not PauseTiming/ResumeTiming: they read the CPU-time clock, a system call, right before
    // the timed solve, which slows it on this VM.)
    if (!other.empty()) {
      for (std::size_t i = 0; i < other.size(); i += 8) other[i] += 1.0;  // one write per cache line
      benchmark::DoNotOptimize(other.data());
    }
    timed.step(seq[k], k, update_ratio, warm_start);
    iterations += solver.info().iterations;
    active += family.active_fraction(solver.active_set());
    k = (k + 1) % seq.size();
  }
  const double count = double(timed.steps());
  timed.set_counters(state);
  state.counters["mean_iters"] = iterations / count;
  state.counters["active_frac"] = active / count;
  // Accuracy cost of the schedule (outside the timed loop): ‖x − x_exact‖∞ over the sequence.
  frugal::qp::ReplayOptions options;
  options.update_ratio = update_ratio;
  options.warm_start = warm_start;
  options.settings = settings;
  const frugal::qp::ReplayResult r = frugal::qp::replay(seq, options);
  std::vector<double> dev;
  for (const auto& s : r.steps)
    if (s.deviation_inf == s.deviation_inf) dev.push_back(s.deviation_inf);
  state.counters["dev_median"] = frugal::qp::median(dev);
  state.counters["dev_max"] = r.max_deviation_inf;
}

void Cold(benchmark::State& state) { run(state, 1, false); }
void Warm(benchmark::State& state) { run(state, 1, true); }
void Frozen(benchmark::State& state) { run(state, int(state.range(0)), false); }
void WarmFrozen(benchmark::State& state) { run(state, int(state.range(0)), true); }
void WarmFrozenEvicted(benchmark::State& state) { run(state, int(state.range(0)), true, std::size_t(8) << 20); }
void WarmFrozenEvictedToMemory(benchmark::State& state) { run(state, int(state.range(0)), true, std::size_t(64) << 20); }
void ColdNoEquilibration(benchmark::State& state) {
  frugal::qp::Settings off;
  off.equilibrate = false;
  run(state, 1, false, 0, nullptr, nullptr, off);
}
void ColdRescaled(benchmark::State& state) { run(state, 1, false, 0, &rescaled_sequence(int(state.range(0)))); }
frugal::qp::Settings single() {
  frugal::qp::Settings s;
  s.factor_precision = frugal::qp::FactorPrecision::Single;
  return s;
}
void SingleCold(benchmark::State& state) { run(state, 1, false, 0, nullptr, nullptr, single()); }
void SingleWarmFrozen(benchmark::State& state) { run(state, int(state.range(0)), true, 0, nullptr, nullptr, single()); }
void SingleWarmFrozenEvicted(benchmark::State& state) {
  run(state, int(state.range(0)), true, std::size_t(8) << 20, nullptr, nullptr, single());
}
void SingleWarmFrozenEvictedToMemory(benchmark::State& state) {
  run(state, int(state.range(0)), true, std::size_t(64) << 20, nullptr, nullptr, single());
}
void SizeCold(benchmark::State& state) {
  const Sized& s = sized(int(state.range(0)) - 30);
  run(state, 1, false, 0, &s.seq, &s.family);
}
void SizeWarm(benchmark::State& state) {
  const Sized& s = sized(int(state.range(0)) - 30);
  run(state, 1, true, 0, &s.seq, &s.family);
}

// Two passes over the sequence each, so that every benchmark averages over the same problems.
constexpr benchmark::IterationCount kPasses = 2 * 1000;
BENCHMARK(Cold)->Iterations(kPasses)->Unit(benchmark::kMicrosecond);
BENCHMARK(Warm)->Iterations(kPasses)->Unit(benchmark::kMicrosecond);
BENCHMARK(Frozen)->ArgName("R")->Arg(1)->Arg(5)->Arg(10)->Arg(20)->Iterations(kPasses)->Unit(benchmark::kMicrosecond);
BENCHMARK(WarmFrozen)->ArgName("R")->Arg(5)->Arg(10)->Arg(20)->Iterations(kPasses)->Unit(benchmark::kMicrosecond);
BENCHMARK(WarmFrozenEvicted)->ArgName("R")->Arg(20)->Iterations(kPasses)->Unit(benchmark::kMicrosecond);
BENCHMARK(WarmFrozenEvictedToMemory)->ArgName("R")->Arg(20)->Iterations(kPasses)->Unit(benchmark::kMicrosecond);
BENCHMARK(ColdNoEquilibration)->Iterations(kPasses)->Unit(benchmark::kMicrosecond);
BENCHMARK(ColdRescaled)->ArgName("e")->Arg(0)->Arg(70)->Iterations(kPasses)->Unit(benchmark::kMicrosecond);
BENCHMARK(SingleCold)->Iterations(kPasses)->Unit(benchmark::kMicrosecond);
BENCHMARK(SingleWarmFrozen)->ArgName("R")->Arg(5)->Arg(10)->Arg(20)->Iterations(kPasses)->Unit(benchmark::kMicrosecond);
BENCHMARK(SingleWarmFrozenEvicted)->ArgName("R")->Arg(20)->Iterations(kPasses)->Unit(benchmark::kMicrosecond);
BENCHMARK(SingleWarmFrozenEvictedToMemory)->ArgName("R")->Arg(20)->Iterations(kPasses)->Unit(benchmark::kMicrosecond);
BENCHMARK(SizeCold)->ArgName("n")->Arg(72)->Arg(74)->Arg(77)->Arg(80)->Iterations(kPasses)->Unit(benchmark::kMicrosecond);
BENCHMARK(SizeWarm)->ArgName("n")->Arg(72)->Arg(74)->Arg(77)->Arg(80)->Iterations(kPasses)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();

#pragma once
// The timed loop body shared by the benchmarks that replay a QP sequence (bench_qp, bench_qp_sequences):
// factorize when the update ratio says so (or when nothing is factorized), solve warm from the last
// optimal active set when asked, and keep each step's times for the median and p99.
#include <benchmark/benchmark.h>

#include <chrono>
#include <cstddef>
#include <vector>

#include "qp/qp_file.hpp"
#include "qp/replay.hpp"
#include "qp/solver.hpp"

namespace frugal::bench {

class TimedSequence {
 public:
  TimedSequence(int n, int m, const qp::Settings& settings = {}) {
    solver_.setup(n, m, settings);
    warm_.reserve(std::size_t(n + m));
    total_us_.reserve(1 << 20);
    solve_us_.reserve(1 << 20);
  }

  // Step k of the sequence on problem p (solver() then holds its result); the status of its solve.
  qp::Status step(const qp::Problem& p, std::size_t k, int update_ratio, bool warm_start) {
    const auto t0 = Clock::now();
    if (k % std::size_t(update_ratio) == 0 || !factorized_) {
      solver_.factorize(p.G, p.C);
      factorized_ = solver_.factorized();
    }
    const auto t1 = Clock::now();
    const qp::Status status = solver_.solve(p.a, p.l, p.u, p.xl, p.xu, warm_start && have_warm_ ? &warm_ : nullptr);
    const auto t2 = Clock::now();
    benchmark::DoNotOptimize(solver_.x().data());
    total_us_.push_back(std::chrono::duration<double, std::micro>(t2 - t0).count());
    solve_us_.push_back(std::chrono::duration<double, std::micro>(t2 - t1).count());
    have_warm_ = status == qp::Status::Optimal;
    not_optimal_ += !have_warm_;
    if (have_warm_) warm_.assign(solver_.active_set().begin(), solver_.active_set().end());
    return status;
  }

  const qp::Solver& solver() const { return solver_; }
  std::size_t steps() const { return total_us_.size(); }
  // median_us (factorization when refreshed + solve), p99_us, median_solve_us, not_optimal.
  void set_counters(benchmark::State& state) {
    state.counters["median_us"] = qp::median(total_us_);
    state.counters["p99_us"] = qp::percentile_nearest_rank(total_us_, 0.99);
    state.counters["median_solve_us"] = qp::median(solve_us_);
    state.counters["not_optimal"] = double(not_optimal_);
  }

 private:
  using Clock = std::chrono::steady_clock;
  qp::Solver solver_;
  std::vector<qp::ActiveConstraint> warm_;
  bool have_warm_ = false, factorized_ = false;
  std::vector<double> total_us_, solve_us_;
  long not_optimal_ = 0;
};

}  // namespace frugal::bench

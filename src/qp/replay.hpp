#pragma once
// Replaying a recorded sequence of QPs the way the controller solves them: G and C are
// refactorized only every R-th problem (the first of each block of R) and kept frozen in
// between, where only a, l, u, xl, xu are taken from each problem; optionally each solve is warm
// started from the previous active set. Each solution is compared with the exact solution of its
// own problem (a fresh factorization and cold solve), which measures what freezing costs in accuracy.
//
// Used by `frugal qp replay`, by the tests and by the benchmarks; it only computes, never prints.
#include <array>
#include <string>
#include <vector>

#include "qp/qp_file.hpp"
#include "qp/solver.hpp"

namespace frugal::qp {

struct ReplayOptions {
  int update_ratio = 1;     // R ≥ 1: refactorize G and C on problems 0, R, 2R, …
  bool warm_start = false;  // start each solve from the previous optimal active set
  Settings settings;        // for the replayed solves; the exact reference solves use them too,
                            // with at least Settings{}.max_iterations iterations
  bool compare_exact = true;  // false skips the reference solves (deviation_inf stays NaN)
  bool keep_solutions = false; // store each step's x in ReplayStep::x
};

struct ReplayStep {
  std::string name;
  bool refactorized = false;      // this problem started a block: its G and C were factorized
  Status status = Status::NotSolved;
  int iterations = 0;
  double factorize_us = 0;        // steady-clock time of factorize() (0 when frozen)
  double solve_us = 0;            // steady-clock time of solve()
  double total_us() const { return factorize_us + solve_us; }
  Status exact_status = Status::NotSolved;
  double deviation_inf;           // ‖x − x_exact‖∞; NaN unless both solves are Optimal
  Eigen::VectorXd x;              // the replayed solution, with ReplayOptions::keep_solutions
};

struct ReplayResult {
  int update_ratio = 1;
  bool warm_start = false;
  std::vector<ReplayStep> steps;  // in replay order
  // Per solve, over all steps: solve only, and including the factorization of the steps that do one.
  double median_solve_us = 0, p99_solve_us = 0;
  double median_total_us = 0, p99_total_us = 0;
  double mean_iterations = 0;
  std::array<int, kStatusCount> status_counts{};  // indexed by static_cast<int>(Status)
  double max_deviation_inf = 0;   // max of deviation_inf over the steps where it is defined
  int worst_step = -1;            // index of that step (-1 when none is defined)
  int deviations_compared = 0;    // steps where both solves were Optimal
  int exact_not_optimal = 0;      // reference solves that were not Optimal
};

// The problems must all have the same n and m (std::invalid_argument otherwise, naming the problem).
ReplayResult replay(const std::vector<Problem>& problems, const ReplayOptions& options = {});

// The `.qp` files directly inside dir, sorted by file name. Throws std::runtime_error when dir is
// not a directory or holds no `.qp` file.
std::vector<std::string> list_qp_files(const std::string& dir);

// Reads every `.qp` file of dir (list_qp_files order; parse time not measured) and replays them.
// Each file's header must give the first file's n and m (ParseError "FILE:LINE: expected
// dimensions …" otherwise, raised before that file is parsed).
ReplayResult replay_directory(const std::string& dir, const ReplayOptions& options = {});

// Quantile q ∈ [0, 1] of values by the nearest-rank rule (median: mean of the two middle values).
double median(std::vector<double> values);
double percentile_nearest_rank(std::vector<double> values, double q);

}  // namespace frugal::qp

#include "qp/replay.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <limits>
#include <stdexcept>

namespace frugal::qp {
namespace {

using Clock = std::chrono::steady_clock;
double microseconds(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::micro>(b - a).count();
}

}  // namespace

double median(std::vector<double> v) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  const std::size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + mid, v.end());
  if (v.size() % 2) return v[mid];
  const double upper = v[mid];
  return 0.5 * (upper + *std::max_element(v.begin(), v.begin() + mid));
}

double percentile_nearest_rank(std::vector<double> v, double q) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  const double rank = std::ceil(std::clamp(q, 0.0, 1.0) * double(v.size()));
  const std::size_t k = rank < 1 ? 0 : std::size_t(rank) - 1;
  std::nth_element(v.begin(), v.begin() + k, v.end());
  return v[k];
}

ReplayResult replay(const std::vector<Problem>& problems, const ReplayOptions& options) {
  if (options.update_ratio < 1)
    throw std::invalid_argument("replay: update ratio must be >= 1, got " + std::to_string(options.update_ratio));
  if (problems.empty()) throw std::invalid_argument("replay: no problems");
  const int n = problems.front().n(), m = problems.front().m();
  for (const Problem& p : problems)
    if (p.n() != n || p.m() != m)
      throw std::invalid_argument("replay: problem '" + p.name + "' is " + std::to_string(p.n()) + "x" +
                                  std::to_string(p.m()) + " (n x m) but '" + problems.front().name + "' is " +
                                  std::to_string(n) + "x" + std::to_string(m));

  ReplayResult r;
  r.update_ratio = options.update_ratio;
  r.warm_start = options.warm_start;
  r.steps.resize(problems.size());

  Solver solver;
  solver.setup(n, m, options.settings);
  Settings exact_settings = options.settings;
  exact_settings.max_iterations = std::max(exact_settings.max_iterations, Settings{}.max_iterations);
  Solver exact;
  exact.setup(n, m, exact_settings);

  std::vector<ActiveConstraint> warm;
  warm.reserve(std::size_t(n + m));
  bool have_warm = false;
  bool factorized = false;

  for (std::size_t k = 0; k < problems.size(); ++k) {
    const Problem& p = problems[k];
    ReplayStep& s = r.steps[k];
    s.name = p.name;
    s.deviation_inf = std::numeric_limits<double>::quiet_NaN();
    if (k % std::size_t(options.update_ratio) == 0) {
      s.refactorized = true;
      const auto t0 = Clock::now();
      factorized = solver.factorize(p.G, p.C) == Status::NotSolved;
      s.factorize_us = microseconds(t0, Clock::now());
    }
    if (!factorized) {  // G of this block's first problem is not positive definite
      s.status = Status::NonConvex;
      have_warm = false;
    } else {
      const auto t0 = Clock::now();
      s.status = solver.solve(p.a, p.l, p.u, p.xl, p.xu, options.warm_start && have_warm ? &warm : nullptr);
      s.solve_us = microseconds(t0, Clock::now());
      s.iterations = solver.info().iterations;
      have_warm = s.status == Status::Optimal;
      if (have_warm) warm.assign(solver.active_set().begin(), solver.active_set().end());
      if (options.keep_solutions) s.x = solver.x();
    }
    ++r.status_counts[static_cast<int>(s.status)];

    if (options.compare_exact) {
      s.exact_status = exact.factorize(p.G, p.C) == Status::NotSolved ? exact.solve(p.a, p.l, p.u, p.xl, p.xu)
                                                                      : Status::NonConvex;
      if (s.exact_status != Status::Optimal) ++r.exact_not_optimal;
      if (s.exact_status == Status::Optimal && s.status == Status::Optimal) {
        s.deviation_inf = (solver.x() - exact.x()).lpNorm<Eigen::Infinity>();
        ++r.deviations_compared;
        if (r.worst_step < 0 || s.deviation_inf > r.max_deviation_inf) {
          r.max_deviation_inf = s.deviation_inf;
          r.worst_step = int(k);
        }
      }
    }
  }

  std::vector<double> solve_us, total_us;
  solve_us.reserve(r.steps.size());
  total_us.reserve(r.steps.size());
  double iterations = 0;
  for (const ReplayStep& s : r.steps) {
    solve_us.push_back(s.solve_us);
    total_us.push_back(s.total_us());
    iterations += s.iterations;
  }
  r.median_solve_us = median(solve_us);
  r.p99_solve_us = percentile_nearest_rank(solve_us, 0.99);
  r.median_total_us = median(total_us);
  r.p99_total_us = percentile_nearest_rank(total_us, 0.99);
  r.mean_iterations = iterations / double(r.steps.size());
  return r;
}

std::vector<std::string> list_qp_files(const std::string& dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw std::runtime_error("'" + dir + "' is not a directory");
  std::vector<std::string> files;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.is_regular_file() && e.path().extension() == ".qp") files.push_back(e.path().string());
  if (files.empty()) throw std::runtime_error("no .qp files in '" + dir + "'");
  // Name order; with zero-padded step numbers this is the recording order.
  std::sort(files.begin(), files.end(), [](const std::string& a, const std::string& b) {
    return fs::path(a).filename().string() < fs::path(b).filename().string();
  });
  return files;
}

ReplayResult replay_directory(const std::string& dir, const ReplayOptions& options) {
  std::vector<Problem> problems;
  QpDims first;
  std::string first_name;
  for (const std::string& f : list_qp_files(dir)) {
    // Each file's header is compared with the first file's before the file is parsed, so that a
    // wrong header costs nothing beyond its own text.
    const std::string text = read_text_file(f);
    const QpDims dims = parse_qp_dims(text, f);
    if (problems.empty()) {
      first = dims;
      first_name = std::filesystem::path(f).filename().string();
    } else if (dims.n != first.n || dims.m != first.m) {
      throw ParseError(f + ":" + std::to_string(dims.line) + ": expected dimensions '" + std::to_string(first.n) + " " +
                       std::to_string(first.m) + "' as in " + first_name + " (a replayed sequence has one size), found '" +
                       std::to_string(dims.n) + " " + std::to_string(dims.m) + "'");
    }
    problems.push_back(parse_qp(text, f));
  }
  return replay(problems, options);
}

}  // namespace frugal::qp

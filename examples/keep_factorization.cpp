// Keep one factorization for r solves, warm started, as frugal's controller does with its update
// ratio r: G and C (the O(n³) part) stay, the vectors a, l, u change every solve, and each solve
// starts from the previous active set. Each solution is checked against a cold solve from scratch.
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "qp/solver.hpp"

int main() {
  using Eigen::MatrixXd, Eigen::VectorXd;
  namespace qp = frugal::qp;
  const int n = 30, m = 40, r = 10;
  std::mt19937 rng(7);
  std::normal_distribution<double> normal;
  const auto random_matrix = [&](int rows, int cols) {
    MatrixXd M(rows, cols);
    for (int i = 0; i < M.size(); ++i) M.data()[i] = normal(rng);
    return M;
  };
  const MatrixXd B = random_matrix(n, n);
  const MatrixXd G = B * B.transpose() + n * MatrixXd::Identity(n, n);
  const MatrixXd C = random_matrix(m, n);
  const VectorXd xl = VectorXd::Constant(n, -1), xu = VectorXd::Constant(n, 1);

  qp::Solver kept, fresh;
  kept.setup(n, m);
  fresh.setup(n, m);
  kept.factorize(G, C);  // once, for all r solves
  std::vector<qp::ActiveConstraint> warm;
  warm.reserve(m + n);
  int failures = 0;
  const VectorXd a0 = 100 * random_matrix(n, 1), da = 10 * random_matrix(n, 1);
  for (int k = 0; k < r; ++k) {
    // The vectors drift slowly, as a controller's targets do from one period to the next; the
    // unconstrained minimum −G⁻¹a lies well outside the constraints, so that many are active.
    const VectorXd a = a0 + std::sin(0.3 * k) * da;
    const VectorXd l = VectorXd::Constant(m, -1.0 - 0.05 * k), u = VectorXd::Constant(m, 1.0 + 0.05 * k);
    const qp::Status s = kept.solve(a, l, u, xl, xu, k == 0 ? nullptr : &warm);
    warm = kept.active_set();  // the next solve starts from this one's active set

    fresh.factorize(G, C);     // reference: factorization and cold start every time
    fresh.solve(a, l, u, xl, xu);
    const double diff = (kept.x() - fresh.x()).lpNorm<Eigen::Infinity>();
    const qp::KKTResiduals kkt = qp::kkt_residuals(G, a, C, l, u, xl, xu, kept.x(), kept.active_set());
    std::printf("solve %d: %s, %2d active, %2d changes (cold: %2d), |x - x_cold| %.1e, stationarity %.1e\n", k,
                qp::to_string(s).data(), kept.info().active_set_size, kept.info().iterations,
                fresh.info().iterations, diff, kkt.stationarity);
    if (s != qp::Status::Optimal || diff > 1e-8 || kkt.stationarity > 1e-8 || kkt.primal > 1e-8) ++failures;
  }
  return failures == 0 ? 0 : 1;
}

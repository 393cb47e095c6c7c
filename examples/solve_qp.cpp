// Solve one QP with frugal's solver and check its KKT residuals independently of the solver.
//
//   minimize ½ xᵀ G x + aᵀ x   s.t.  l ≤ C x ≤ u,  xl ≤ x ≤ xu
//
// Here: 3 variables, one equality x0 + x1 + x2 = 1, one inequality x0 − x1 ≥ 0.2, bounds 0 ≤ x ≤ 0.6.
#include <cmath>
#include <cstdio>
#include <limits>

#include "qp/solver.hpp"

int main() {
  using Eigen::MatrixXd, Eigen::VectorXd;
  const double inf = std::numeric_limits<double>::infinity();
  MatrixXd G(3, 3);
  G << 4, 1, 0,  //
      1, 3, 0,   //
      0, 0, 2;   // symmetric positive definite (the solver reads its lower triangle)
  VectorXd a(3);
  a << -1, -2, 0.5;
  MatrixXd C(2, 3);
  C << 1, 1, 1,  // row 0: an equality (l = u)
      1, -1, 0;  // row 1: one-sided (u = +inf)
  VectorXd l(2), u(2);
  l << 1, 0.2;
  u << 1, inf;
  const VectorXd xl = VectorXd::Zero(3), xu = VectorXd::Constant(3, 0.6);

  frugal::qp::Solver solver;
  solver.setup(3, 2);       // allocates every buffer: nothing after this does
  solver.factorize(G, C);   // Cholesky of G and the products with C
  const frugal::qp::Status status = solver.solve(a, l, u, xl, xu);
  const VectorXd& x = solver.x();
  std::printf("status %s, x = [%.6f %.6f %.6f], objective %.6f, %d active-set changes\n",
              frugal::qp::to_string(status).data(), x[0], x[1], x[2], solver.info().objective,
              solver.info().iterations);

  // Independent check of optimality from (x, multipliers of the active set).
  const frugal::qp::KKTResiduals r = frugal::qp::kkt_residuals(G, a, C, l, u, xl, xu, x, solver.active_set());
  std::printf("KKT: stationarity %.2e, primal %.2e, complementarity %.2e, dual sign %.2e\n", r.stationarity,
              r.primal, r.complementarity, r.dual_sign);
  const bool ok = status == frugal::qp::Status::Optimal && r.stationarity < 1e-9 && r.primal < 1e-9 &&
                  r.complementarity < 1e-9 && r.dual_sign < 1e-9;
  return ok ? 0 : 1;
}

#include "control/qp_problem.hpp"

#include <limits>

namespace frugal::control {

void QpProblem::resize(int n, int m) {
  constexpr double inf = std::numeric_limits<double>::infinity();
  G = Eigen::MatrixXd::Zero(n, n);
  C = Eigen::MatrixXd::Zero(m, n);
  a = Eigen::VectorXd::Zero(n);
  l = Eigen::VectorXd::Zero(m);
  u = Eigen::VectorXd::Zero(m);
  xl = Eigen::VectorXd::Constant(n, -inf);
  xu = Eigen::VectorXd::Constant(n, inf);
}

QpOutcome solve(qp::Solver& solver, const QpProblem& p, bool refresh, const std::vector<qp::ActiveConstraint>* warm) {
  QpOutcome out;
  out.factorized = solver.factorized() && !refresh;
  if (refresh) out.factorized = solver.factorize(p.G, p.C) == qp::Status::NotSolved;
  if (out.factorized) {
    out.status = solver.solve(p.a, p.l, p.u, p.xl, p.xu, warm);
    out.iterations = solver.info().iterations;
  }
  return out;
}

}  // namespace frugal::control

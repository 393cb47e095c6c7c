#pragma once
// The controller's QP in the solver's canonical form (src/qp/solver.hpp),
//     minimize ½xᵀGx + aᵀx  subject to  l ≤ Cx ≤ u,  xl ≤ x ≤ xu,
// and the one place where the controller calls the solver.
#include <Eigen/Core>
#include <vector>

#include "qp/solver.hpp"

namespace frugal::control {

struct QpProblem {
  Eigen::MatrixXd G, C;
  Eigen::VectorXd a, l, u, xl, xu;
  // Zero matrices and vectors, free variables, for n variables and m rows.
  void resize(int n, int m);
};

struct QpOutcome {
  qp::Status status = qp::Status::NonConvex;
  bool factorized = false;  // the solver holds a factorization of the current G and C
  int iterations = 0;       // active-set changes (0 when nothing was solved)
};

// With refresh, factorizes G and C, then solves with the vectors (warm started from warm when not
// null); without, solves with the factorization the solver holds. No heap allocation.
QpOutcome solve(qp::Solver& solver, const QpProblem& problem, bool refresh,
                const std::vector<qp::ActiveConstraint>* warm);

}  // namespace frugal::control

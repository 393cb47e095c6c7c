#pragma once
// The interface between the driver of the in-process A/B comparison (scripts/solver_ab.sh) and
// the two solver builds it links side by side. Nothing here lives in namespace frugal: the script
// compiles each build with frugal renamed (frugal_A, frugal_B), and these types are what both share.
#include <Eigen/Core>
#include <vector>

struct AbProblem {  // one QP in frugal's canonical form (see src/qp/solver.hpp)
  Eigen::MatrixXd G, C;
  Eigen::VectorXd a, l, u, xl, xu;
};

struct AbStep {
  double total_us = 0;      // factorize (when due) + solve, steady clock
  double factorize_us = 0;  // the factorize part, 0 when the matrices were kept
  int iterations = 0;       // Info::iterations
  bool optimal = false;
};

struct AbVariant {
  // A solver for problems of this size, sized once; the problems must outlive it.
  void* (*open)(const std::vector<AbProblem>* problems);
  // Problem k: factorize when k % update_ratio == 0 (or nothing is factorized yet), then solve,
  // warm-started from the last optimal active set when warm.
  AbStep (*step)(void* state, int k, int update_ratio, bool warm);
};

// The benchmark family (bench/qp_family.hpp) is what it claims: the controller's shape, feasible,
// strictly convex, solved to optimality with 10–30 % of the inequalities active, and drifting slowly.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cstdio>

#include "../../bench/qp_family.hpp"
#include "qp/solver.hpp"

using frugal::bench::QpFamily;
using frugal::qp::Status;

TEST(QpFamily, ShapeAndStructure) {
  const QpFamily family;
  const frugal::qp::Problem p = family.problem(0);
  ASSERT_EQ(p.n(), 72);
  ASSERT_EQ(p.m(), 92);
  int equalities = 0, two_sided = 0, one_sided = 0;
  for (int i = 0; i < p.m(); ++i) {
    if (p.l[i] == p.u[i]) ++equalities;
    else if (std::isfinite(p.l[i]) && std::isfinite(p.u[i])) ++two_sided;
    else ++one_sided;
  }
  EXPECT_EQ(equalities, 18);
  EXPECT_EQ(two_sided, 42);
  EXPECT_EQ(one_sided, 32);
  int bounded = 0;
  for (int j = 0; j < p.n(); ++j) bounded += std::isfinite(p.xl[j]) && std::isfinite(p.xu[j]);
  EXPECT_EQ(bounded, 42);
  EXPECT_TRUE(p.G == p.G.transpose());
  // Strictly convex, with the weights' spread showing in the spectrum (0.01 … several 1000s).
  const Eigen::VectorXd eig = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(p.G).eigenvalues();
  EXPECT_GT(eig.minCoeff(), 0.0);
  EXPECT_LE(eig.minCoeff(), 0.01 + 1e-12);
  EXPECT_GT(eig.maxCoeff(), 5000.0);
  std::printf("G eigenvalues in [%.3g, %.3g]\n", eig.minCoeff(), eig.maxCoeff());
}

TEST(QpFamily, SolvedOptimallyWith10To30PercentActive) {
  const QpFamily family;
  constexpr int kCount = 1000;
  frugal::qp::Solver s;
  s.setup(QpFamily::kN, QpFamily::kM);
  frugal::qp::Problem p, prev;
  double lo = 1, hi = 0, sum = 0, max_step = 0;
  for (int k = 0; k < kCount; ++k) {
    family.fill(k, p);
    ASSERT_EQ(s.factorize(p.G, p.C), Status::NotSolved) << k;
    ASSERT_EQ(s.solve(p.a, p.l, p.u, p.xl, p.xu), Status::Optimal) << "problem " << k;
    const auto& kkt = s.info().kkt;
    EXPECT_LE(kkt.primal, 1e-7) << k;
    EXPECT_LE(kkt.dual_sign, 1e-7) << k;
    EXPECT_LE(kkt.stationarity, 1e-6 * (1 + p.a.lpNorm<Eigen::Infinity>())) << k;
    const double f = family.active_fraction(s.active_set());
    EXPECT_GE(f, 0.10) << "problem " << k;
    EXPECT_LE(f, 0.30) << "problem " << k;
    lo = std::min(lo, f);
    hi = std::max(hi, f);
    sum += f;
    // Slow drift: consecutive problems differ by a small fraction of their size.
    if (k > 0) max_step = std::max(max_step, (p.C - prev.C).norm() / p.C.norm());
    std::swap(p, prev);
  }
  EXPECT_LT(max_step, 0.01);
  EXPECT_GT(max_step, 0.0);
  std::printf("active fraction over %d problems: min %.3f mean %.3f max %.3f; max relative step of C %.2e\n", kCount,
              lo, sum / kCount, hi, max_step);
}

TEST(QpFamily, IsDeterministicForASeed) {
  const QpFamily a(7), b(7), c(8);
  const frugal::qp::Problem pa = a.problem(123), pb = b.problem(123), pc = c.problem(123);
  EXPECT_TRUE(pa.G == pb.G && pa.C == pb.C && pa.a == pb.a && pa.l == pb.l && pa.xu == pb.xu);
  EXPECT_FALSE(pa.G == pc.G);
}

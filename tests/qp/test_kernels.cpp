// The solver's chunked vector kernels against plain loops, at lengths around the chunk size.
#include "qp/kernels.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <limits>
#include <random>

namespace frugal::qp {
namespace {

Eigen::VectorXd random_vector(int n, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1, 1);
  Eigen::VectorXd v(n);
  for (int i = 0; i < n; ++i) v[i] = u(rng);
  return v;
}

TEST(Kernels, TailDotsAndAxpysMatchLoops) {
  std::mt19937 rng(1);
  for (int n : {1, 7, 8, 9, 23, 24, 74}) {
    for (int r0 = 0; r0 < n; r0 += 3) {
      Eigen::VectorXd a = random_vector(n, rng), b = random_vector(n, rng);
      a.head(r0).setZero();  // as the kernels require below r0
      double want = 0;
      for (int i = r0; i < n; ++i) want += a[i] * b[i];
      EXPECT_NEAR(kernels::dot_tail(a.data(), b.data(), r0, n), want, 1e-13);
      Eigen::VectorXd c = b;
      kernels::axpy_tail(0.5, a.data(), c.data(), r0, n);
      EXPECT_LE((c - (b + 0.5 * a)).lpNorm<Eigen::Infinity>(), 1e-15);
      // Four columns at a time and the rest one by one.
      Eigen::MatrixXd M(n, 7);
      for (int j = 0; j < 7; ++j) M.col(j) = random_vector(n, rng);
      double out[7];
      kernels::dots_tail(a.data(), M.data(), M.outerStride(), 1, 6, r0, n, out);
      for (int j = 0; j < 6; ++j) EXPECT_NEAR(out[j], a.dot(M.col(1 + j)), 1e-13);
    }
  }
}

TEST(Kernels, AxpyHeadAndUpperTimes) {
  std::mt19937 rng(2);
  for (int n : {5, 8, 13, 72, 77}) {
    for (int rows : {0, 1, n / 2, n}) {
      Eigen::VectorXd a = random_vector(n, rng), b = random_vector(n, rng);
      a.tail(n - rows).setZero();
      Eigen::VectorXd c = b;
      kernels::axpy_head(-2.0, a.data(), c.data(), rows, n);
      EXPECT_LE((c - (b - 2.0 * a)).lpNorm<Eigen::Infinity>(), 1e-15);
    }
    Eigen::MatrixXd U = Eigen::MatrixXd::Random(n, n);
    U.triangularView<Eigen::StrictlyLower>().setZero();
    for (int q : {0, 1, std::min(8, n), n - 1, n}) {
      const Eigen::VectorXd v = random_vector(n, rng);
      Eigen::VectorXd out = Eigen::VectorXd::Constant(n, 7.0);
      kernels::upper_times(U, q, v.data(), out.data());
      const Eigen::VectorXd want = U.topLeftCorner(q, q) * v.head(q);
      if (q > 0) EXPECT_LE((out.head(q) - want).lpNorm<Eigen::Infinity>(), 1e-13) << "n " << n << " q " << q;
      // Past q: zeros up to the end of q's chunk (U is zero below its diagonal), then untouched.
      const int up = (q + 7) / 8 * 8, chunk_end = up <= n ? up : std::max(q, n / 8 * 8);
      for (int i = q; i < n; ++i) EXPECT_EQ(out[i], i < chunk_end ? 0.0 : 7.0) << "n " << n << " q " << q << " i " << i;
    }
  }
}

TEST(Kernels, AllFiniteFindsEveryNonFiniteEntry) {
  for (int n : {1, 8, 31, 32, 33, 100}) {
    Eigen::VectorXd v = Eigen::VectorXd::LinSpaced(n, -1e300, 1e300);
    EXPECT_TRUE(kernels::all_finite(v.data(), n));
    for (double bad : {std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(),
                       std::numeric_limits<double>::quiet_NaN()})
      for (int i : {0, n / 2, n - 1}) {
        Eigen::VectorXd w = v;
        w[i] = bad;
        EXPECT_FALSE(kernels::all_finite(w.data(), n)) << n << " " << i;
      }
  }
  Eigen::MatrixXd M = Eigen::MatrixXd::Ones(10, 4);
  EXPECT_TRUE(kernels::all_finite(M.topRows(7)));  // a block with gaps between its columns
  M(8, 2) = std::numeric_limits<double>::infinity();
  EXPECT_TRUE(kernels::all_finite(M.topRows(7)));
  EXPECT_FALSE(kernels::all_finite(M));
}

}  // namespace
}  // namespace frugal::qp

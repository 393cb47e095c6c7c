// C's tiled copy: C·x, the row norms and the weighted row squares against dense Eigen, including a
// pattern that changes, a partial last row block and huge or tiny rows.
#include "qp/tiled_rows.hpp"

#include <gtest/gtest.h>

#include <random>

namespace frugal::qp {
namespace {

Eigen::MatrixXd sparse_rows(int m, int n, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1, 1);
  Eigen::MatrixXd C = Eigen::MatrixXd::Zero(m, n);
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < n; ++j)
      if ((i / 8 + j) % 3 != 0) C(i, j) = u(rng);
  return C;
}

TEST(TiledRows, ProductsAndNormsMatchTheDenseMatrix) {
  std::mt19937 rng(3);
  for (auto [m, n] : {std::pair{1, 3}, {8, 8}, {13, 10}, {92, 72}, {37, 74}}) {
    TiledRows rows;
    rows.setup(n, m, (n + 7) / 8 * 8);
    Eigen::MatrixXd C = sparse_rows(m, n, rng);
    rows.assign(C, 0.0);
    const Eigen::VectorXd x = Eigen::VectorXd::Random(n);
    Eigen::VectorXd Cx(m);
    rows.times(x.data(), Cx.data());
    EXPECT_LE((Cx - C * x).lpNorm<Eigen::Infinity>(), 1e-13);
    EXPECT_LE((rows.row_norms() - C.rowwise().norm()).lpNorm<Eigen::Infinity>(), 1e-14);
    const Eigen::VectorXd w = Eigen::VectorXd::Random(n).cwiseAbs();
    Eigen::VectorXd sq(m);
    rows.row_squares(w.data(), sq.data());
    EXPECT_LE((sq - C.cwiseAbs2() * w).lpNorm<Eigen::Infinity>(), 1e-13);
    for (int i = 0; i < m; ++i) EXPECT_EQ(rows.row_vector(i), C.row(i).transpose());
    // The same pattern with new values (only the listed tiles are copied), then a new pattern.
    C = C * 2.0;
    rows.assign(C, 0.0);
    rows.times(x.data(), Cx.data());
    EXPECT_LE((Cx - C * x).lpNorm<Eigen::Infinity>(), 1e-13);
    C.setRandom();
    rows.assign(C, 0.0);
    rows.times(x.data(), Cx.data());
    EXPECT_LE((Cx - C * x).lpNorm<Eigen::Infinity>(), 1e-13);
    for (int i = 0; i < m; ++i) EXPECT_EQ(rows.row_vector(i), C.row(i).transpose());
    for (int j = 0; j < n; ++j) EXPECT_TRUE(rows.column_used(j));
  }
}

TEST(TiledRows, LiveBlocksOnlyAndTheirComplement) {
  std::mt19937 rng(4);
  const int m = 30, n = 9;
  TiledRows rows;
  rows.setup(n, m, 16);
  const Eigen::MatrixXd C = sparse_rows(m, n, rng);
  rows.assign(C, 0.0);
  const Eigen::VectorXd x = Eigen::VectorXd::Random(n), want = C * x;
  std::vector<unsigned char> live = {1, 0, 0, 1};
  Eigen::VectorXd Cx = Eigen::VectorXd::Constant(m, 7.0);
  rows.times(x.data(), Cx.data(), TiledRows::Blocks::Live, live.data());
  for (int i = 0; i < m; ++i) {
    if (live[i / 8]) EXPECT_NEAR(Cx[i], want[i], 1e-14);
    else EXPECT_EQ(Cx[i], 7.0);
  }
  rows.times(x.data(), Cx.data(), TiledRows::Blocks::Dead, live.data());
  EXPECT_LE((Cx - want).lpNorm<Eigen::Infinity>(), 1e-14);
}

TEST(TiledRows, NormsOfHugeTinyAndZeroRows) {
  const int n = 4;
  Eigen::MatrixXd C(4, n);
  C << 1e200, 1e200, 0, 0,  //
      1e-170, 0, 1e-170, 0,  //
      0, 0, 0, 0,            //
      0, 1e-15, 0, 0;
  TiledRows rows;
  rows.setup(n, 4, 8);
  rows.assign(C, 0.0);  // (the sums of squares overflow and underflow: computed again scaled)
  EXPECT_NEAR(rows.row_norm(0) / (std::sqrt(2.0) * 1e200), 1.0, 1e-15);
  EXPECT_NEAR(rows.row_norm(1) / (std::sqrt(2.0) * 1e-170), 1.0, 1e-15);
  EXPECT_EQ(rows.row_norm(2), 0.0);
  EXPECT_EQ(rows.row_norm(3), 1e-15);
  EXPECT_TRUE(rows.column_used(0));
  EXPECT_FALSE(rows.column_used(3));  // an all-zero column
  rows.assign(C, 1e-14);  // rows below zero_row_tol count as all-zero
  EXPECT_EQ(rows.row_norm(1), 0.0);
  EXPECT_EQ(rows.row_norm(3), 0.0);
  EXPECT_GT(rows.row_norm(0), 0.0);
}

}  // namespace
}  // namespace frugal::qp

// Panel products against Eigen, for B and Bᵀ, the trapezoidal ranges, with and without init.
#include "qp/panel.hpp"

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <random>

namespace frugal::qp {
namespace {

Eigen::MatrixXd random(int r, int c, std::mt19937& rng) {
  std::normal_distribution<double> N(0, 1);
  Eigen::MatrixXd M(r, c);
  for (int i = 0; i < r * c; ++i) M.data()[i] = N(rng);
  return M;
}

TEST(Panel, MatchesEigenForEveryRangeAndLayout) {
  std::mt19937 rng(11);
  // Every row count: whole 8-row blocks and tails of 1 to 7 rows (n not a multiple of 8).
  for (int rows = 1; rows <= kMaxPanelRows; ++rows)
    for (int depth : {1, 7, 18})
      for (int cols : {1, 5, 18}) {
        const Eigen::MatrixXd A = random(rows, depth, rng), init = random(rows, cols, rng);
        Eigen::MatrixXd B = random(depth, cols, rng);
        for (const KRange range : {KRange::All, KRange::UpTo, KRange::From}) {
          Eigen::MatrixXd Bm = B;  // B with the entries the range excludes zeroed: the reference
          for (int c = 0; c < cols; ++c)
            for (int k = 0; k < depth; ++k)
              if ((range == KRange::UpTo && k > c) || (range == KRange::From && k < c)) Bm(k, c) = 0.0;
          const Eigen::MatrixXd want = init - 2.0 * A * Bm;
          // B as given (stride_k 1), then the same coefficients read from Bᵀ (stride_c 1).
          Eigen::MatrixXd out(rows, cols);
          panel_product(rows, depth, cols, A.data(), rows, {Bm.data(), 1, depth}, range, -2.0, init.data(), rows,
                        out.data(), rows);
          EXPECT_LE((out - want).norm(), 1e-12 * (1 + want.norm())) << rows << " " << depth << " " << cols;
          const Eigen::MatrixXd Bt = Bm.transpose();
          Eigen::MatrixXd out2 = init;  // init and out the same storage
          panel_product(rows, depth, cols, A.data(), rows, {Bt.data(), cols, 1}, range, -2.0, out2.data(), rows,
                        out2.data(), rows);
          EXPECT_LE((out2 - want).norm(), 1e-12 * (1 + want.norm())) << rows << " " << depth << " " << cols;
          // The excluded entries are really not read: put garbage there.
          Eigen::MatrixXd Bg = Bm;
          for (int c = 0; c < cols; ++c)
            for (int k = 0; k < depth; ++k)
              if ((range == KRange::UpTo && k > c) || (range == KRange::From && k < c)) Bg(k, c) = 1e300;
          Eigen::MatrixXd out3(rows, cols);
          panel_product(rows, depth, cols, A.data(), rows, {Bg.data(), 1, depth}, range, 1.0, nullptr, 0,
                        out3.data(), rows);
          EXPECT_LE((out3 - A * Bm).norm(), 1e-12 * (1 + (A * Bm).norm()));
        }
      }
}

// A tail writes its rows and nothing past them: out's rows beyond `rows` (here the next column's
// storage, ld = rows + 3) keep their values.
TEST(Panel, TailWritesOnlyItsRows) {
  std::mt19937 rng(12);
  for (int rows : {1, 3, 74, 77, 95}) {
    const int ld = rows + 3, depth = 9, cols = 4;
    Eigen::MatrixXd A = random(ld, depth, rng), B = random(depth, cols, rng);
    Eigen::MatrixXd out = Eigen::MatrixXd::Constant(ld, cols, 7.0);
    panel_product(rows, depth, cols, A.data(), ld, {B.data(), 1, depth}, KRange::All, 1.0, nullptr, 0, out.data(), ld);
    const Eigen::MatrixXd want = A.topRows(rows) * B;
    EXPECT_LE((out.topRows(rows) - want).norm(), 1e-12 * (1 + want.norm())) << rows;
    EXPECT_TRUE((out.bottomRows(3).array() == 7.0).all()) << rows;
  }
}

TEST(Panel, RejectsRowsOutOfRange) {
  Eigen::MatrixXd B = Eigen::MatrixXd::Ones(2, 2);
  Eigen::MatrixXd A2 = Eigen::MatrixXd::Ones(104, 2), out2(104, 2);
  EXPECT_THROW(
      panel_product(104, 2, 2, A2.data(), 104, {B.data(), 1, 2}, KRange::All, 1.0, nullptr, 0, out2.data(), 104),
      std::invalid_argument);
  EXPECT_THROW(panel_product(0, 2, 2, A2.data(), 104, {B.data(), 1, 2}, KRange::All, 1.0, nullptr, 0, out2.data(), 104),
               std::invalid_argument);
}

}  // namespace
}  // namespace frugal::qp

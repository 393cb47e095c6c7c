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
  for (int rows : {8, 48, 72, 96})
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

TEST(Panel, RejectsRowsThatAreNotWholeBlocks) {
  Eigen::MatrixXd A = Eigen::MatrixXd::Ones(12, 2), B = Eigen::MatrixXd::Ones(2, 2), out(12, 2);
  EXPECT_THROW(panel_product(12, 2, 2, A.data(), 12, {B.data(), 1, 2}, KRange::All, 1.0, nullptr, 0, out.data(), 12),
               std::invalid_argument);
  Eigen::MatrixXd A2 = Eigen::MatrixXd::Ones(104, 2), out2(104, 2);
  EXPECT_THROW(
      panel_product(104, 2, 2, A2.data(), 104, {B.data(), 1, 2}, KRange::All, 1.0, nullptr, 0, out2.data(), 104),
      std::invalid_argument);
}

}  // namespace
}  // namespace frugal::qp

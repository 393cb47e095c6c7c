// The factor of G: J0 = L⁻ᵀ with J0ᵀ(G + εI)J0 = I, the decoupled split, the products with J0 and
// J0ᵀ, G·x, and the rejection of indefinite and numerically singular matrices.
#include "qp/g_factor.hpp"

#include <gtest/gtest.h>

#include <random>

namespace frugal::qp {
namespace {

// A dense leading block of size k and a positive diagonal after it.
Eigen::MatrixXd block_spd(int n, int k, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1, 1);
  Eigen::MatrixXd B(k, k);
  for (int i = 0; i < k * k; ++i) B.data()[i] = u(rng);
  Eigen::MatrixXd G = Eigen::MatrixXd::Zero(n, n);
  G.topLeftCorner(k, k) = B * B.transpose() + Eigen::MatrixXd::Identity(k, k);
  for (int j = k; j < n; ++j) G(j, j) = 0.5 + j;
  return G;
}

TEST(GFactor, InverseFactorOfDenseAndDecoupledParts) {
  std::mt19937 rng(5);
  for (auto [n, k] : {std::pair{9, 9}, {72, 24}, {74, 50}, {77, 77}, {12, 0}}) {
    const Eigen::MatrixXd G = block_spd(n, k, rng);
    GFactor f;
    f.setup(n);
    f.allocate();
    f.split(G);
    EXPECT_EQ(f.dense(), k) << n;
    for (double eps : {0.0, 1e-3}) {
      ASSERT_TRUE(f.factorize(G, eps));
      const Eigen::MatrixXd J0 = f.inverse_transpose().topLeftCorner(n, n);
      const Eigen::MatrixXd Gs = G + eps * Eigen::MatrixXd::Identity(n, n);
      EXPECT_LE((J0.transpose() * Gs * J0 - Eigen::MatrixXd::Identity(n, n)).lpNorm<Eigen::Infinity>(), 1e-12);
      EXPECT_LE(J0.triangularView<Eigen::StrictlyLower>().toDenseMatrix().lpNorm<Eigen::Infinity>(), 0.0);
      const Eigen::MatrixXd M = Eigen::MatrixXd::Random(n, 5);
      Eigen::MatrixXd out(n + 8, 5);  // room for the padded panel
      f.inverse_transpose_t_times(M, out.topRows(n));
      EXPECT_LE((out.topRows(n) - J0.transpose() * M).lpNorm<Eigen::Infinity>(), 1e-12);
      Eigen::MatrixXd V = M;  // lower trapezoidal, as Householder vectors
      for (int c = 0; c < 5; ++c) V.col(c).head(c).setZero();
      f.inverse_transpose_times(V, out.topRows(n));
      EXPECT_LE((out.topRows(n) - J0 * V).lpNorm<Eigen::Infinity>(), 1e-12);
      const Eigen::VectorXd x = Eigen::VectorXd::Random(n);
      Eigen::VectorXd Gx(n);
      f.times(x, Gx);  // the user's G, without ε
      EXPECT_LE((Gx - G * x).lpNorm<Eigen::Infinity>(), 1e-12);
      EXPECT_EQ(f.matrix(), G);
    }
  }
}

TEST(GFactor, RejectsIndefiniteAndSingular) {
  GFactor f;
  f.setup(3);
  f.allocate();
  Eigen::MatrixXd G = Eigen::MatrixXd::Identity(3, 3);
  G(2, 2) = -1;
  f.split(G);
  EXPECT_FALSE(f.factorize(G, 0.0));
  G(2, 2) = 1e-30;  // positive, but 1e-15 of the others in L's diagonal
  f.split(G);
  EXPECT_FALSE(f.factorize(G, 0.0));
  EXPECT_TRUE(f.factorize(G, 1e-6));  // the proximal ε makes it definite
  Eigen::MatrixXd D = Eigen::MatrixXd::Zero(3, 3);
  D(0, 1) = D(1, 0) = 0.5;
  D.diagonal().setOnes();
  f.split(D);
  EXPECT_EQ(f.dense(), 2);
  EXPECT_TRUE(f.factorize(D, 0.0));
}

}  // namespace
}  // namespace frugal::qp

// Ruiz equilibration: exact power-of-two scalings that bring rows and columns to unit magnitude.
#include "qp/equilibration.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace frugal::qp {
namespace {

bool power_of_two(double v) {
  int e;
  return v > 0 && std::frexp(v, &e) == 0.5;
}

TEST(Equilibration, PowersOfTwoThatBalanceTheMatrix) {
  const int n = 4, m = 3;
  Eigen::MatrixXd G = Eigen::MatrixXd::Identity(n, n), C = Eigen::MatrixXd::Ones(m, n);
  G.diagonal() << 1e-30, 1, 1e20, 3;
  C.row(1) *= 1e40;
  C(2, 0) = 1e-25;
  const Eigen::MatrixXd G0 = G, C0 = C;
  Eigen::VectorXd D, E;
  double sigma;
  ruiz_equilibrate(G, C, D, E, sigma);
  for (int j = 0; j < n; ++j) EXPECT_TRUE(power_of_two(D[j])) << D[j];
  for (int i = 0; i < m; ++i) EXPECT_TRUE(power_of_two(E[i])) << E[i];
  EXPECT_TRUE(power_of_two(sigma));
  // Exactly σDGD and ECD.
  EXPECT_EQ(G, (sigma * (D.asDiagonal() * G0 * D.asDiagonal())).eval());
  EXPECT_EQ(C, (E.asDiagonal() * C0 * D.asDiagonal()).eval());
  const double gmax = G.diagonal().cwiseAbs().maxCoeff();
  EXPECT_GE(gmax, 1.0);
  EXPECT_LT(gmax, 2.0);
  // Every row of C has its largest entry near 1 (before σ, within a factor 4 per the halving).
  for (int i = 0; i < m; ++i) {
    const double most = C.row(i).cwiseAbs().maxCoeff();
    EXPECT_GT(most, 0.2);
    EXPECT_LT(most, 5.0);
  }
  EXPECT_EQ(inverse_sqrt_pow2(16.0), 0.25);
  EXPECT_EQ(inverse_sqrt_pow2(0.0), 1.0);
  EXPECT_EQ(inverse_sqrt_pow2(std::numeric_limits<double>::infinity()), 1.0);
}

}  // namespace
}  // namespace frugal::qp

// The blocked Cholesky-with-inverse kernel against Eigen's LLT and the definition of the inverse.
#include "qp/cholesky.hpp"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/QR>
#include <random>

namespace frugal::qp {
namespace {

Eigen::MatrixXd random_spd(int k, double spread, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1, 1);
  Eigen::MatrixXd B(k, k);
  for (int i = 0; i < k * k; ++i) B.data()[i] = u(rng);
  // Eigenvalues spread over `spread` decades, as in a weighted whole-body cost.
  Eigen::VectorXd w(k);
  for (int i = 0; i < k; ++i) w[i] = std::pow(10.0, spread * i / std::max(1, k - 1));
  Eigen::HouseholderQR<Eigen::MatrixXd> qr(B);
  const Eigen::MatrixXd Q = qr.householderQ();
  return Q * w.asDiagonal() * Q.transpose();
}

TEST(Cholesky, MatchesEigenAndInvertsTheFactor) {
  std::mt19937 rng(5);
  for (int k : {8, 16, 24, 48, 64}) {
    const Eigen::MatrixXd G = random_spd(k, 4.0, rng);
    Eigen::MatrixXd A = G, U = Eigen::MatrixXd::Constant(k, k, 7.0);  // 7: the kernel must not need zeros
    Eigen::MatrixXd X = Eigen::MatrixXd::Constant(k, k, 7.0);
    ASSERT_TRUE(cholesky_with_inverse(A, U, X)) << k;
    const Eigen::MatrixXd L = A.triangularView<Eigen::Lower>();
    const Eigen::MatrixXd Ueig = Eigen::LLT<Eigen::MatrixXd>(G).matrixL().toDenseMatrix();
    EXPECT_LE((L - Ueig).norm(), 1e-12 * Ueig.norm()) << k;
    const Eigen::MatrixXd Ut = U.triangularView<Eigen::Upper>();
    EXPECT_LE((Ut.transpose() * L - Eigen::MatrixXd::Identity(k, k)).norm(), 1e-10) << k;
    // Strictly lower blocks of U (upper of X) are left alone; the rest of a diagonal block is zero.
    for (int j = 0; j < k; ++j)
      for (int i = j + 1; i < k; ++i) {
        EXPECT_EQ(U(i, j), i / kCholeskyBlock == j / kCholeskyBlock ? 0.0 : 7.0) << k << " " << i << " " << j;
        EXPECT_EQ(X(j, i), i / kCholeskyBlock == j / kCholeskyBlock ? 0.0 : 7.0) << k << " " << i << " " << j;
      }
    const Eigen::MatrixXd Xl = X.triangularView<Eigen::Lower>();
    EXPECT_EQ((Xl - Ut.transpose()).norm(), 0.0) << k;
  }
}

TEST(Cholesky, IdentityPadGivesExactZeros) {
  std::mt19937 rng(6);
  const int k = 45, kp = cholesky_padded(k);
  ASSERT_EQ(kp, 48);
  const Eigen::MatrixXd G = random_spd(k, 3.0, rng);
  Eigen::MatrixXd A = Eigen::MatrixXd::Identity(kp, kp), U = Eigen::MatrixXd::Zero(kp, kp), none;
  A.topLeftCorner(k, k) = G;
  ASSERT_TRUE(cholesky_with_inverse(A, U, none));  // no X wanted
  const Eigen::MatrixXd L = A.topLeftCorner(k, k).triangularView<Eigen::Lower>();
  EXPECT_LE((L * L.transpose() - G).norm(), 1e-12 * G.norm());
  EXPECT_TRUE((U.rightCols(kp - k).topRows(k).array() == 0.0).all());
  EXPECT_TRUE((A.bottomRows(kp - k).leftCols(k).array() == 0.0).all());
  EXPECT_TRUE((U.bottomRightCorner(kp - k, kp - k).array() ==
               Eigen::MatrixXd::Identity(kp - k, kp - k).array()).all());
}

// Every size, padded as the solver pads it, the kernel told the real size (a partial last block for
// sizes that are not multiples of 8): L against Eigen's LLT, U = L⁻ᵀ against the inverse of Eigen's
// factor, X = Uᵀ, and the pad exactly the identity's, whatever the pad's storage held before in the
// entries the kernel is not to read.
TEST(Cholesky, EverySizeMatchesEigenWithAnExactPad) {
  std::mt19937 rng(8);
  for (int k = 1; k <= 96; ++k) {
    const int kp = cholesky_padded(k);
    const Eigen::MatrixXd G = random_spd(k, 4.0, rng);
    Eigen::MatrixXd A = Eigen::MatrixXd::Constant(kp, kp, 7.0);  // 7: entries the kernel must not need
    A.topLeftCorner(k, k) = G;
    A.bottomLeftCorner(kp - k, k).setZero();  // (the pad rows in M's columns, which it reads)
    Eigen::MatrixXd U = Eigen::MatrixXd::Constant(kp, kp, 7.0), X = U;
    ASSERT_TRUE(cholesky_with_inverse(A, U, X, k)) << k;
    const Eigen::MatrixXd Leig = Eigen::LLT<Eigen::MatrixXd>(G).matrixL().toDenseMatrix();
    const Eigen::MatrixXd L = A.topLeftCorner(k, k).triangularView<Eigen::Lower>();
    EXPECT_LE((L - Leig).norm(), 1e-12 * Leig.norm()) << k;
    const Eigen::MatrixXd Linv = Leig.triangularView<Eigen::Lower>().solve(Eigen::MatrixXd::Identity(k, k));
    const Eigen::MatrixXd Ut = U.topLeftCorner(k, k).triangularView<Eigen::Upper>();
    EXPECT_LE((Ut - Linv.transpose()).norm(), 1e-10 * Linv.norm()) << k;
    EXPECT_LE((Ut.transpose() * L - Eigen::MatrixXd::Identity(k, k)).norm(), 1e-10) << k;
    // The pad: A's rows and U's columns past k zero in M's part, the identity in the corner.
    EXPECT_TRUE((A.bottomLeftCorner(kp - k, k).array() == 0.0).all()) << k;
    EXPECT_TRUE((U.topRightCorner(k, kp - k).array() == 0.0).all()) << k;
    const Eigen::MatrixXd corner = Eigen::MatrixXd::Identity(kp - k, kp - k);
    EXPECT_TRUE((A.bottomRightCorner(kp - k, kp - k).triangularView<Eigen::Lower>().toDenseMatrix().array() ==
                 corner.array()).all()) << k;
    EXPECT_TRUE((U.bottomRightCorner(kp - k, kp - k).triangularView<Eigen::Upper>().toDenseMatrix().array() ==
                 corner.array()).all()) << k;
    // U's upper triangle and X's lower one are each other's transposes, the pad included; the rest of a
    // diagonal block is zero, the strictly lower blocks of U (upper of X) untouched.
    const Eigen::MatrixXd Uu = U.triangularView<Eigen::Upper>(), Xl = X.triangularView<Eigen::Lower>();
    EXPECT_EQ((Xl - Uu.transpose()).norm(), 0.0) << k;
    for (int j = 0; j < kp; ++j)
      for (int i = j + 1; i < kp; ++i) {
        const double expected = i / kCholeskyBlock == j / kCholeskyBlock ? 0.0 : 7.0;
        ASSERT_EQ(U(i, j), expected) << k << " " << i << " " << j;
        ASSERT_EQ(X(j, i), expected) << k << " " << i << " " << j;
      }
  }
}

TEST(Cholesky, PartialLastBlockRejectsIndefinite) {
  std::mt19937 rng(9);
  for (int bad_at : {48, 49, 52}) {  // in the partial last block of a 53-variable matrix
    Eigen::MatrixXd G = random_spd(53, 2.0, rng);
    G(bad_at, bad_at) = -50.0;
    Eigen::MatrixXd A = Eigen::MatrixXd::Identity(56, 56), U = Eigen::MatrixXd::Zero(56, 56), X = U;
    A.topLeftCorner(53, 53) = G;
    EXPECT_FALSE(cholesky_with_inverse(A, U, X, 53)) << bad_at;
  }
  Eigen::MatrixXd A = Eigen::MatrixXd::Identity(16, 16), U = A, X = A;
  EXPECT_THROW(cholesky_with_inverse(A, U, X, 8), std::invalid_argument);   // pads to 8, not 16
  EXPECT_THROW(cholesky_with_inverse(A, U, X, 17), std::invalid_argument);
  EXPECT_NO_THROW(cholesky_with_inverse(A, U, X, 9));
}

TEST(Cholesky, RejectsIndefiniteAndBadSizes) {
  std::mt19937 rng(7);
  for (int bad_at : {0, 5, 13, 30}) {  // a negative eigen-direction, found in whichever block it hits
    Eigen::MatrixXd G = random_spd(32, 2.0, rng);
    G(bad_at, bad_at) = -50.0;
    Eigen::MatrixXd A = G, U = Eigen::MatrixXd::Zero(32, 32), X = U;
    EXPECT_FALSE(cholesky_with_inverse(A, U, X)) << bad_at;
  }
  Eigen::MatrixXd A = Eigen::MatrixXd::Identity(12, 12), U = A, X = A;
  EXPECT_THROW(cholesky_with_inverse(A, U, X), std::invalid_argument);
  Eigen::MatrixXd A2 = Eigen::MatrixXd::Identity(16, 16), U2 = Eigen::MatrixXd::Identity(8, 8), X2 = A2;
  EXPECT_THROW(cholesky_with_inverse(A2, U2, X2), std::invalid_argument);
  Eigen::MatrixXd U3 = A2, X3 = Eigen::MatrixXd::Identity(8, 8);
  EXPECT_THROW(cholesky_with_inverse(A2, U3, X3), std::invalid_argument);
}

}  // namespace
}  // namespace frugal::qp

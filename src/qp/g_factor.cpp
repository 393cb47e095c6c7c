#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"  // (GCC 12's false positives in Eigen's AVX-512 code)
#include "qp/g_factor.hpp"

#include "qp/cholesky.hpp"
#include "qp/kernels.hpp"
#include "qp/panel.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace frugal::qp {

void GFactor::setup(int n) {
  n_ = n;
  diag_.setZero(n);
  max_diag_ = 0;
  dense_ = 0;
  eps_ = 0;
  release();
}

double GFactor::bytes(int n) {
  const double np = cholesky_padded(n);
  return 8.0 * (double(n) * n + 3.0 * np * np);
}

void GFactor::allocate() {
  const int np = cholesky_padded(n_);
  L_.setZero(np, np);
  dense_G_.setZero(n_, n_);
  J0_.setZero(np, np);
  L_inverse_.setZero(np, np);
  cleared_for_dense_ = -1;
  allocated_ = true;
}

void GFactor::release() {
  for (Eigen::MatrixXd* M : {&L_, &dense_G_, &J0_, &L_inverse_}) M->resize(0, 0);
  allocated_ = false;
}

void GFactor::split(const Eigen::Ref<const Eigen::MatrixXd>& G) {
  const int n = n_;
  diag_ = G.diagonal();
  max_diag_ = diag_.cwiseAbs().maxCoeff();
  // Trailing variables whose rows of G (lower triangle, the part the Cholesky reads) are zero off
  // the diagonal are decoupled. k is one past the last row with a nonzero in the strict lower
  // triangle, found column by column from the bottom (contiguous reads). Each column is first tested
  // whole below the current k by a vectorized max (the common case: nothing there); only a column
  // with a nonzero is scanned.
  int k = 0;
  for (int j = 0; j + 1 < n; ++j) {
    const double* col = G.col(j).data();
    const int stop = std::max(j, k - 1);
    if (stop + 1 >= n) break;  // k = n: nothing left to find
    if (Eigen::Map<const Eigen::VectorXd>(col + stop + 1, n - stop - 1).cwiseAbs().maxCoeff() == 0.0) continue;
    int i = n - 1;
    while (col[i] == 0.0) --i;
    k = i + 1;
  }
  // A leading block of size 1 is diagonal too; treat it so (k = 0: G diagonal).
  if (k == 1) k = 0;
  dense_ = k;
}

void GFactor::keep_dense_block(const Eigen::Ref<const Eigen::MatrixXd>& G) {
  const int k = dense_;
  if (dense_G_.rows() < k) dense_G_.resize(k, k);
  dense_G_.topLeftCorner(k, k) = G.topLeftCorner(k, k);
}

bool GFactor::factorize(const Eigen::Ref<const Eigen::MatrixXd>& G, double epsilon) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  const int n = n_, k = dense_;
  eps_ = epsilon;
  // J0 = [U 0; 0 D]: the kernel writes U's upper triangle (and the pad), the loop below D; the
  // zeros elsewhere stay from the last clear, which is needed only when the layout changes.
  if (k != cleared_for_dense_) {
    J0_.setZero();
    L_inverse_.setZero();
    cleared_for_dense_ = k;
  }
  double dmin = kInf, dmax = 0;  // of L's diagonal: a numerically singular G is rejected below
  if (k > 0) {
    // The dense block in one pass over G's columns: whole into dense_G_ (without ε, for G·x), its
    // lower triangle into the kernel's padded input A, whose strict upper triangle within the
    // diagonal blocks is read too and gets zeros. (Mirroring the lower triangle into the upper one,
    // a strided transpose, cost more than the rest of the copy.)
    const int kp = cholesky_padded(k);
    auto A = L_.topLeftCorner(kp, kp);
    for (int j = 0; j < k; ++j) {
      const double* g = G.col(j).data();
      double* gk = dense_G_.col(j).data();
      double* aj = A.col(j).data();
      Eigen::Map<Eigen::VectorXd>(gk, k) = Eigen::Map<const Eigen::VectorXd>(g, k);
      for (int i = j & ~7; i < j; ++i) aj[i] = 0.0;
      for (int i = j; i < k; ++i) aj[i] = g[i];
      for (int i = k; i < kp; ++i) aj[i] = 0.0;
    }
    if (eps_ > 0) A.diagonal().head(k).array() += eps_;
    if (kp > k) {
      A.rightCols(kp - k).setZero();
      A.diagonal().tail(kp - k).setOnes();
    }
    // In place on preallocated storage: no allocation after setup.
    if (!cholesky_with_inverse(A, J0_.topLeftCorner(kp, kp), L_inverse_.topLeftCorner(kp, kp), k)) return false;
    dmin = A.diagonal().head(k).minCoeff();
    dmax = A.diagonal().head(k).maxCoeff();
    if (!kernels::all_finite(J0_.topLeftCorner(k, k))) return false;
  }
  for (int j = k; j < n; ++j) {  // after the kernel, which wrote the pad's ones over this diagonal
    const double djj = G(j, j) + eps_;
    if (!(djj > 0)) return false;
    const double ljj = std::sqrt(djj);
    dmin = std::min(dmin, ljj);
    dmax = std::max(dmax, ljj);
    J0_(j, j) = 1.0 / ljj;
  }
  // A Cholesky that "succeeds" on a numerically singular G gives a useless J; reject it.
  return dmin > 0 && dmin >= 1e-12 * dmax && std::isfinite(dmax);
}

void GFactor::times(const Eigen::VectorXd& x, Eigen::VectorXd& out) const {
  const int k = dense_, rest = n_ - dense_;
  if (k > 0) out.head(k).noalias() = dense_G_.topLeftCorner(k, k) * x.head(k);
  if (rest > 0) out.tail(rest) = diag_.tail(rest).cwiseProduct(x.tail(rest));
}

Eigen::MatrixXd GFactor::matrix() const {
  Eigen::MatrixXd G = Eigen::MatrixXd::Zero(n_, n_);
  G.topLeftCorner(dense_, dense_) = dense_G_.topLeftCorner(dense_, dense_);
  G.diagonal().tail(n_ - dense_) = diag_.tail(n_ - dense_);
  return G;
}

// By panel products on the dense block of the factorization (J0_ and L_inverse_ = J0ᵀ's block), over
// its k rows and k columns only: the pad of the padded storage is zero off its diagonal, so it
// adds nothing to the first k rows (a partial last register block of rows is the panel's tail).
void GFactor::inverse_transpose_t_times(const Eigen::Ref<const Eigen::MatrixXd>& M, Eigen::Ref<Eigen::MatrixXd> out) const {
  const int k = dense_, rest = n_ - dense_;
  if (k > 0 && k <= kMaxPanelRows) {
    panel_product(k, k, static_cast<int>(M.cols()), L_inverse_.data(), L_inverse_.outerStride(),
                  {M.data(), 1, M.outerStride()}, KRange::All, 1.0, nullptr, 0, out.data(), out.outerStride());
  } else if (k > 0) {
    out.topRows(k).noalias() = J0_.topLeftCorner(k, k).transpose() * M.topRows(k);
  }
  if (rest > 0) out.bottomRows(rest) = J0_.diagonal().segment(k, rest).asDiagonal() * M.bottomRows(rest);
}

void GFactor::inverse_transpose_times(const Eigen::Ref<const Eigen::MatrixXd>& M, Eigen::Ref<Eigen::MatrixXd> out) const {
  const int k = dense_, rest = n_ - dense_;
  if (k > 0 && k <= kMaxPanelRows) {
    // M = V (Householder vectors): column c has entries in rows j ≥ c only.
    panel_product(k, k, static_cast<int>(M.cols()), J0_.data(), J0_.outerStride(),
                  {M.data(), 1, M.outerStride()}, KRange::From, 1.0, nullptr, 0, out.data(), out.outerStride());
  } else if (k > 0) {
    out.topRows(k).noalias() = J0_.topLeftCorner(k, k) * M.topRows(k);
  }
  if (rest > 0) out.bottomRows(rest) = J0_.diagonal().segment(k, rest).asDiagonal() * M.bottomRows(rest);
}

}  // namespace frugal::qp

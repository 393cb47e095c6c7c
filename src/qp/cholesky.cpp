#include "qp/cholesky.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace frugal::qp {
namespace {

constexpr int kB = kCholeskyBlock;
using Block = Eigen::Matrix<double, kB, kB>;
using Column = Eigen::Matrix<double, kB, 1>;

// acc −= X·Yᵀ for the kB×kB blocks at X and Y (column-major, leading dimensions ldx, ldy):
// acc.col(c) −= Σ_k X.col(k)·Y(c, k), one column load and kB broadcasts per k.
inline void subtract_abt(Block& acc, const double* X, Eigen::Index ldx, const double* Y, Eigen::Index ldy) {
  for (int k = 0; k < kB; ++k) {
    const Column x = Eigen::Map<const Column>(X + k * ldx);
    const double* y = Y + k * ldy;
    for (int c = 0; c < kB; ++c) acc.col(c) -= x * y[c];
  }
}

// out = X·Y for blocks held in registers.
inline void store_product(double* out, Eigen::Index ldo, const Block& X, const Block& Y) {
  Block r = Block::Zero();
  for (int k = 0; k < kB; ++k)
    for (int c = 0; c < kB; ++c) r.col(c) += X.col(k) * Y(k, c);
  for (int c = 0; c < kB; ++c) Eigen::Map<Column>(out + c * ldo) = r.col(c);
}

// X = T·L⁻ᵀ by substitution (X Lᵀ = T, one column at a time), stored at out. Substitution rather
// than a product with the inverse U = L⁻ᵀ: on ill-conditioned blocks the product loses accuracy
// that the proximal mode's outer iterations then cannot recover (Maros–Meszaros QCAPRI).
inline void store_solve_lt(double* out, Eigen::Index ldo, Block T, const Block& L) {
  for (int c = 0; c < kB; ++c) {
    const Column x = T.col(c) * (1.0 / L(c, c));
    Eigen::Map<Column>(out + c * ldo) = x;
    for (int cc = c + 1; cc < kB; ++cc) T.col(cc) -= x * L(cc, c);
  }
}

// The diagonal block: S = L·Lᵀ (right-looking, one column at a time) and Y = L⁻ᵀ. Only S's lower
// triangle matters; the upper one is carried along in the column operations and masked at the end.
inline bool factor_diagonal_block(Block S, Block& L, Block& Y) {
  for (int c = 0; c < kB; ++c) {
    const double p = S(c, c);
    if (!(p > 0)) return false;
    L.col(c) = S.col(c) * (1.0 / std::sqrt(p));
    for (int cc = c + 1; cc < kB; ++cc) S.col(cc) -= L(cc, c) * L.col(c);
  }
  L = L.triangularView<Eigen::Lower>();
  // Y = L⁻ᵀ column by column: Y.col(i) = (e_i − Σ_{k<i} L(i,k) Y.col(k)) / L(i,i), with the sums
  // accumulated as soon as Y.col(k) is known (a dependency chain of one FMA per column).
  Y.setIdentity();
  for (int k = 0; k < kB; ++k) {
    Y.col(k) *= 1.0 / L(k, k);
    for (int i = k + 1; i < kB; ++i) Y.col(i) -= L(i, k) * Y.col(k);
  }
  return true;
}

}  // namespace

bool cholesky_with_inverse(Eigen::Ref<Eigen::MatrixXd> A, Eigen::Ref<Eigen::MatrixXd> U, Eigen::Ref<Eigen::MatrixXd> X) {
  const Eigen::Index k = A.rows();
  const bool want_x = X.size() > 0;
  if (want_x && (X.rows() != k || X.cols() != k))
    throw std::invalid_argument("frugal::qp::cholesky_with_inverse: X must be empty or of A's size");
  if (A.cols() != k || U.rows() != k || U.cols() != k || k % kB != 0)
    throw std::invalid_argument("frugal::qp::cholesky_with_inverse: A and U must be square, of the same size, "
                                "a multiple of " + std::to_string(kB) + "; got " + std::to_string(A.rows()) + "×" +
                                std::to_string(A.cols()) + " and " + std::to_string(U.rows()) + "×" +
                                std::to_string(U.cols()));
  const Eigen::Index nb = k / kB, lda = A.outerStride(), ldu = U.outerStride();
  auto a = [&](Eigen::Index i, Eigen::Index j) { return A.data() + kB * (i + j * lda); };  // block (i, j)
  auto u = [&](Eigen::Index i, Eigen::Index j) { return U.data() + kB * (i + j * ldu); };
    // Left-looking by block columns: S_ij = A_ij − Σ_{c<j} L_ic L_jcᵀ, then L_jj from S_jj and
  // L_ij = S_ij L_jj⁻ᵀ.
  for (Eigen::Index j = 0; j < nb; ++j) {
    Block S = Eigen::Map<const Block, 0, Eigen::OuterStride<>>(a(j, j), Eigen::OuterStride<>(lda));
    for (Eigen::Index c = 0; c < j; ++c) subtract_abt(S, a(j, c), lda, a(j, c), lda);
    Block Ljj, Ujj;
    if (!factor_diagonal_block(S, Ljj, Ujj)) return false;
    Eigen::Map<Block, 0, Eigen::OuterStride<>>(a(j, j), Eigen::OuterStride<>(lda)) = Ljj;
    Eigen::Map<Block, 0, Eigen::OuterStride<>>(u(j, j), Eigen::OuterStride<>(ldu)) = Ujj;
    for (Eigen::Index i = j + 1; i < nb; ++i) {
      Block T = Eigen::Map<const Block, 0, Eigen::OuterStride<>>(a(i, j), Eigen::OuterStride<>(lda));
      for (Eigen::Index c = 0; c < j; ++c) subtract_abt(T, a(i, c), lda, a(j, c), lda);
      store_solve_lt(a(i, j), lda, T, Ljj);
    }
  }
  // L⁻¹ = X with X_ij = −X_ii Σ_{c=j}^{i−1} L_ic X_cj (i > j); transposed, for U = Xᵀ:
  // U_ji = −(Σ_{c=j}^{i−1} U_jc L_icᵀ) U_ii.
  for (Eigen::Index i = 1; i < nb; ++i) {
    const Block Uii = Eigen::Map<const Block, 0, Eigen::OuterStride<>>(u(i, i), Eigen::OuterStride<>(ldu));
    for (Eigen::Index j = 0; j < i; ++j) {
      Block acc = Block::Zero();
      for (Eigen::Index c = j; c < i; ++c) subtract_abt(acc, u(j, c), ldu, a(i, c), lda);
      store_product(u(j, i), ldu, acc, Uii);  // acc holds −Σ already
    }
  }
  if (want_x) {  // X = Uᵀ block by block (register transposes)
    const Eigen::Index ldx = X.outerStride();
    for (Eigen::Index i = 0; i < nb; ++i)
      for (Eigen::Index j = 0; j <= i; ++j) {
        const Block Uji = Eigen::Map<const Block, 0, Eigen::OuterStride<>>(u(j, i), Eigen::OuterStride<>(ldu));
        Eigen::Map<Block, 0, Eigen::OuterStride<>>(X.data() + kB * (i + j * ldx), Eigen::OuterStride<>(ldx)) =
            Uji.transpose();
      }
  }
  return true;
}

}  // namespace frugal::qp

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

// The same for columns c < cols of acc only (the real rows of a partial last block): one column
// in a register at a time, two partial sums breaking the FMA chain, the k terms in the same order.
inline void subtract_abt_cols(Block& acc, const double* X, Eigen::Index ldx, const double* Y, Eigen::Index ldy,
                              int cols) {
  for (int c = 0; c < cols; ++c) {
    Column s0 = acc.col(c), s1 = Column::Zero();
    for (int k = 0; k < kB; k += 2) {
      s0 -= Eigen::Map<const Column>(X + k * ldx) * Y[c + k * ldy];
      s1 -= Eigen::Map<const Column>(X + (k + 1) * ldx) * Y[c + (k + 1) * ldy];
    }
    acc.col(c) = s0 + s1;
  }
}

// out = X·Y for blocks held in registers.
inline void store_product(double* out, Eigen::Index ldo, const Block& X, const Block& Y) {
  Block r = Block::Zero();
  for (int k = 0; k < kB; ++k)
    for (int c = 0; c < kB; ++c) r.col(c) += X.col(k) * Y(k, c);
  for (int c = 0; c < kB; ++c) Eigen::Map<Column>(out + c * ldo) = r.col(c);
}

// out = X·Y where only the leading cols×cols corner of Y is not the identity's and X's columns from
// cols on are zero (a partial last block): out's columns from cols on are zero.
inline void store_product_cols(double* out, Eigen::Index ldo, const Block& X, const Block& Y, int cols) {
  for (int c = 0; c < cols; ++c) {
    Column r = Column::Zero();
    for (int k = 0; k < cols; ++k) r += X.col(k) * Y(k, c);
    Eigen::Map<Column>(out + c * ldo) = r;
  }
  for (int c = cols; c < kB; ++c) Eigen::Map<Column>(out + c * ldo).setZero();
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

// The same for a partial last block: only the leading cols×cols corner is factorized (S's rows from
// cols on must be zero in its first cols columns, the pad's), and L and Y get the identity's pad.
inline bool factor_partial_diagonal_block(Block S, Block& L, Block& Y, int cols) {
  L.setIdentity();
  for (int c = 0; c < cols; ++c) {
    const double p = S(c, c);
    if (!(p > 0)) return false;
    L.col(c) = S.col(c) * (1.0 / std::sqrt(p));
    for (int cc = c + 1; cc < cols; ++cc) S.col(cc) -= L(cc, c) * L.col(c);
  }
  L = L.triangularView<Eigen::Lower>();
  Y.setIdentity();
  for (int k = 0; k < cols; ++k) {
    Y.col(k) *= 1.0 / L(k, k);
    for (int i = k + 1; i < cols; ++i) Y.col(i) -= L(i, k) * Y.col(k);
  }
  return true;
}

// The kernel after validation; Partial: the last block has only tail real rows and columns (the
// whole-block instance is the plain blocked algorithm, fixed-size throughout).
template <bool Partial>
bool factor_and_invert(Eigen::Ref<Eigen::MatrixXd>& A, Eigen::Ref<Eigen::MatrixXd>& U, Eigen::Ref<Eigen::MatrixXd>& X,
                       bool want_x, int tail) {
  const Eigen::Index k = A.rows();
  const Eigen::Index nb = k / kB, lda = A.outerStride(), ldu = U.outerStride();
  auto a = [&](Eigen::Index i, Eigen::Index j) { return A.data() + kB * (i + j * lda); };  // block (i, j)
  auto u = [&](Eigen::Index i, Eigen::Index j) { return U.data() + kB * (i + j * ldu); };
  using BlockMap = Eigen::Map<Block, 0, Eigen::OuterStride<>>;
  using ConstBlockMap = Eigen::Map<const Block, 0, Eigen::OuterStride<>>;
  // Left-looking by block columns: S_ij = A_ij − Σ_{c<j} L_ic L_jcᵀ, then L_jj from S_jj and
  // L_ij = S_ij L_jj⁻ᵀ. A partial last block row is accumulated transposed, (S_ij)ᵀ = A_ijᵀ −
  // Σ_c L_jc L_icᵀ, whose columns are its real rows: only those get the O(k³) work (the pad rows of
  // L are zero and stay so).
  for (Eigen::Index j = 0; j < nb; ++j) {
    const int cols = Partial && j == nb - 1 ? tail : kB;
    Block S = ConstBlockMap(a(j, j), Eigen::OuterStride<>(lda));
    if (cols == kB)
      for (Eigen::Index c = 0; c < j; ++c) subtract_abt(S, a(j, c), lda, a(j, c), lda);
    else
      for (Eigen::Index c = 0; c < j; ++c) subtract_abt_cols(S, a(j, c), lda, a(j, c), lda, cols);
    Block Ljj, Ujj;
    if (!(cols == kB ? factor_diagonal_block(S, Ljj, Ujj) : factor_partial_diagonal_block(S, Ljj, Ujj, cols)))
      return false;
    BlockMap(a(j, j), Eigen::OuterStride<>(lda)) = Ljj;
    BlockMap(u(j, j), Eigen::OuterStride<>(ldu)) = Ujj;
    for (Eigen::Index i = j + 1; i < nb; ++i) {
      Block T = ConstBlockMap(a(i, j), Eigen::OuterStride<>(lda));
      if (!Partial || i < nb - 1) {
        for (Eigen::Index c = 0; c < j; ++c) subtract_abt(T, a(i, c), lda, a(j, c), lda);
      } else if (j > 0) {
        Block Tt = T.transpose();
        for (Eigen::Index c = 0; c < j; ++c) subtract_abt_cols(Tt, a(j, c), lda, a(i, c), lda, tail);
        T = Tt.transpose();
      }
      store_solve_lt(a(i, j), lda, T, Ljj);
    }
  }
  // L⁻¹ = X with X_ij = −X_ii Σ_{c=j}^{i−1} L_ic X_cj (i > j); transposed, for U = Xᵀ:
  // U_ji = −(Σ_{c=j}^{i−1} U_jc L_icᵀ) U_ii. For a partial last block (i = nb − 1) only U_ji's real
  // columns are accumulated; its pad columns are zero.
  for (Eigen::Index i = 1; i < nb; ++i) {
    const Block Uii = ConstBlockMap(u(i, i), Eigen::OuterStride<>(ldu));
    const int cols = Partial && i == nb - 1 ? tail : kB;
    for (Eigen::Index j = 0; j < i; ++j) {
      Block acc = Block::Zero();
      if (cols == kB) {
        for (Eigen::Index c = j; c < i; ++c) subtract_abt(acc, u(j, c), ldu, a(i, c), lda);
        store_product(u(j, i), ldu, acc, Uii);  // acc holds −Σ already
      } else {
        for (Eigen::Index c = j; c < i; ++c) subtract_abt_cols(acc, u(j, c), ldu, a(i, c), lda, cols);
        store_product_cols(u(j, i), ldu, acc, Uii, cols);
      }
    }
  }
  if (want_x) {  // X = Uᵀ block by block (register transposes)
    const Eigen::Index ldx = X.outerStride();
    for (Eigen::Index i = 0; i < nb; ++i)
      for (Eigen::Index j = 0; j <= i; ++j) {
        const Block Uji = ConstBlockMap(u(j, i), Eigen::OuterStride<>(ldu));
        BlockMap(X.data() + kB * (i + j * ldx), Eigen::OuterStride<>(ldx)) = Uji.transpose();
      }
  }
  return true;
}

}  // namespace

bool cholesky_with_inverse(Eigen::Ref<Eigen::MatrixXd> A, Eigen::Ref<Eigen::MatrixXd> U, Eigen::Ref<Eigen::MatrixXd> X,
                           int size) {
  const Eigen::Index k = A.rows();
  const bool want_x = X.size() > 0;
  if (want_x && (X.rows() != k || X.cols() != k))
    throw std::invalid_argument("frugal::qp::cholesky_with_inverse: X must be empty or of A's size");
  if (A.cols() != k || U.rows() != k || U.cols() != k || k % kB != 0)
    throw std::invalid_argument("frugal::qp::cholesky_with_inverse: A and U must be square, of the same size, "
                                "a multiple of " + std::to_string(kB) + "; got " + std::to_string(A.rows()) + "×" +
                                std::to_string(A.cols()) + " and " + std::to_string(U.rows()) + "×" +
                                std::to_string(U.cols()));
  if (size < 0) size = static_cast<int>(k);
  if (cholesky_padded(size) != k)
    throw std::invalid_argument("frugal::qp::cholesky_with_inverse: size " + std::to_string(size) +
                                " does not pad to the matrices' " + std::to_string(k));
  const int tail = size - kB * static_cast<int>(k / kB - 1);  // the last block's real rows and columns
  // A last block with more than kMaxTrimmedTail real rows runs as a whole one (the trimmed loops'
  // savings then no longer pay for their shorter vectorized runs; docs/benchmarks.md), on the pad
  // made the identity's in the last diagonal block's pad columns, the only ones of the pad it reads.
  constexpr int kMaxTrimmedTail = 3;
  if (tail > kMaxTrimmedTail) {
    A.bottomRightCorner(kB, k - size).setZero();
    A.bottomRightCorner(k - size, k - size).diagonal().setOnes();
    return factor_and_invert<false>(A, U, X, want_x, tail);
  }
  return factor_and_invert<true>(A, U, X, want_x, tail);
}

}  // namespace frugal::qp

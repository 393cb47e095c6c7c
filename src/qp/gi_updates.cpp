#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"  // (GCC 12's false positives in Eigen's AVX-512 code)
#include "qp/gi_updates.hpp"

#include "qp/cholesky.hpp"
#include "qp/kernels.hpp"
#include "qp/panel.hpp"

#include <cmath>

namespace frugal::qp {
namespace {

using kernels::Chunk;

// Rows [i0, …) of step_and_reflect by whole blocks of B rows: z = J₂d₂ on the block, x += t·z,
// J₂ −= (β(z − αJ₂e₁))vᵀ on the block (none when β = 0). Returns the first row left over. J's
// entries (double or float, column stride ld) are read as doubles; the update is rounded to T.
template <int B, class T>
int step_rows(T* J, Eigen::Index ld, int n, int q, int nq, const double* d2, const double* v, double t, double alpha,
              double beta, double* x, int i0) {
  using Block = Eigen::Matrix<double, B, 1>;
  using Stored = Eigen::Matrix<T, B, 1>;
  auto column = [&](int j) { return Eigen::Map<Stored>(J + (q + j) * ld + i0); };
  for (; i0 + B <= n; i0 += B) {
    Block zb = Block::Zero();
    for (int j = 0; j < nq; ++j) zb += d2[j] * column(j).template cast<double>();
    Eigen::Map<Block>(x + i0) += t * zb;
    if (beta == 0.0) continue;
    const Block wb = beta * (zb - alpha * column(0).template cast<double>());
    for (int j = 0; j < nq; ++j) {
      auto c = column(j);
      c = (c.template cast<double>() - v[j] * wb).template cast<T>();
    }
  }
  return i0;
}

// The Givens rotation (c, s) of columns a and b over their first rows entries.
template <class T>
void rotate_columns(T* __restrict a, T* __restrict b, int rows, double c, double s) {
  for (int i = 0; i < rows; ++i) {
    const double v0 = a[i], v1 = b[i];
    a[i] = static_cast<T>(c * v0 + s * v1);
    b[i] = static_cast<T>(-s * v0 + c * v1);
  }
}

// The rows [i0, n) left over (fewer than 8, i0 a multiple of 8) as one 8-row block that runs into
// J's pad rows: J is zero there, so z is and the reflection leaves them as they are, and only x's
// real rows are written. (Row by row, each row's z was a chain of nq dependent FMAs.)
template <class T>
void step_tail(T* J, Eigen::Index ld, int n, int q, int nq, const double* d2, const double* v, double t, double alpha,
               double beta, double* x, int i0) {
  using Block = Eigen::Matrix<double, 8, 1>;
  using Stored = Eigen::Matrix<T, 8, 1>;
  if (i0 >= n) return;
  auto column = [&](int j) { return Eigen::Map<Stored>(J + (q + j) * ld + i0); };
  Block zb = Block::Zero();
  for (int j = 0; j < nq; ++j) zb += d2[j] * column(j).template cast<double>();
  for (int i = i0; i < n; ++i) x[i] += t * zb[i - i0];
  if (beta == 0.0) return;
  const Block wb = beta * (zb - alpha * column(0).template cast<double>());
  for (int j = 0; j < nq; ++j) {
    auto c = column(j);
    c = (c.template cast<double>() - v[j] * wb).template cast<T>();
  }
}

}  // namespace

double GIUpdates::bytes(int n, bool single) {
  const double np = cholesky_padded(n);
  return 8.0 * (4.0 * np * n + 3.0 * double(n) * n) + (single ? 4.0 * np * n : 0.0);  // (+ J in float)
}

void GIUpdates::setup(int n) {
  n_ = n;
  for (Eigen::VectorXd* v : {&d_, &r_, &reflector_, &step_, &jt_a_, &y_, &scratch_}) v->setZero(n);
  j_pending_ = false;
  changes_ = 0;
  release();
}

void GIUpdates::allocate(bool single) {
  single_ = single;
  // J's columns start on whole 8-double blocks (rows padded to a multiple of 8, the pad rows zero):
  // for n not a multiple of 8 its chunked loads would otherwise straddle cache lines.
  const int np = cholesky_padded(n_);
  J_.setZero(np, n_);
  R_.setZero(n_, n_);
  R_inverse_.setZero(n_, n_);
  normals_.setZero(np, n_);
  reflected_.setZero(np, n_);
  householder_.setZero(np, n_);
  wy_T_.setZero(n_, n_);
  if (single_) Jf_.setZero(np, n_);
  else Jf_.resize(0, 0);
}

void GIUpdates::release() {
  for (Eigen::MatrixXd* M : {&J_, &R_, &R_inverse_, &normals_, &reflected_, &householder_, &wy_T_}) M->resize(0, 0);
  Jf_.resize(0, 0);
}

void GIUpdates::materialize(const GFactor& factor) {
  if (!j_pending_) return;
  if (single_) Jf_.topRows(n_) = factor.inverse_transpose().topLeftCorner(n_, n_).cast<float>();
  else J_.topRows(n_) = factor.inverse_transpose().topLeftCorner(n_, n_);
  j_pending_ = false;
}

// By four interleaved dots (no set-up cost of Eigen's product at these sizes).
void GIUpdates::jt_times(const double* v, double* out) const {
  if (single_) kernels::dots_tail(v, Jf_.data(), Jf_.outerStride(), 0, n_, 0, n_, out);
  else kernels::dots_tail(v, J_.data(), J_.outerStride(), 0, n_, 0, n_, out);
}

void GIUpdates::j_times(const double* y, double* out) const {
  if (single_) kernels::combine(Jf_.data(), Jf_.outerStride(), n_, n_, y, out);
  else if (n_ <= kMaxPanelRows)  // register-blocked (no set-up cost)
    panel_product(n_, n_, 1, J_.data(), J_.outerStride(), {y, 1, 0}, KRange::All, 1.0, nullptr, 0, out, n_);
  else
    Eigen::Map<Eigen::VectorXd>(out, n_).noalias() = J_.topRows(n_) * Eigen::Map<const Eigen::VectorXd>(y, n_);
}

void GIUpdates::project_row(const double* row, int sign) {
  jt_times(row, d_.data());
  if (sign < 0) d_ = -d_;
}

void GIUpdates::project_bound(int j, int sign) {
  if (single_) d_ = Jf_.row(j).transpose().cast<double>();  // Jᵀe_j is row j of J
  else d_ = J_.row(j).transpose();
  if (sign < 0) d_ = -d_;
}

void GIUpdates::compute_rates(int q) { kernels::upper_times(R_inverse_, q, d_.data(), r_.data()); }

// α = −sign(d₂[0])‖d₂‖, v = d₂ − αe₁; with n − q = 1 there is nothing to reflect (β = 0, α = d₂[0]).
void GIUpdates::reflector(int q, double d2n, double& alpha, double& beta) {
  const int nq = n_ - q;
  const auto d2 = d_.tail(nq);
  if (nq == 1) {
    alpha = d2[0];
    beta = 0.0;
    return;
  }
  alpha = d2[0] >= 0 ? -d2n : d2n;
  beta = 1.0 / (d2n * (d2n + std::abs(d2[0])));
  auto v = reflector_.head(nq);
  v = d2;
  v[0] -= alpha;
}

bool GIUpdates::add(int q, double dependency_tol) {
  const int nq = n_ - q;
  if (nq <= 0) return false;
  const double d2n = d_.tail(nq).norm();
  if (dependent(d2n, dependency_tol)) return false;
  double alpha, beta;
  reflector(q, d2n, alpha, beta);
  if (beta != 0.0 && single_) {
    // The reflection alone: step_and_reflect's pass with t = 0 (step_ takes the unused x).
    step_rows_all(Jf_.data(), Jf_.outerStride(), q, 0.0, alpha, beta, step_.data());
  } else if (beta != 0.0) {
    auto J2 = J_.topRows(n_).rightCols(nq);
    const auto v = reflector_.head(nq);
    step_.noalias() = J2 * v;
    J2.noalias() -= (beta * step_) * v.transpose();
  }
  append_column(q, alpha, false);
  return true;
}

// J₂v = z − αJ₂e₁, so the reflection J₂ −= β(J₂v)vᵀ needs only the rows of z in the same block: J₂
// is read once instead of three times (two products and the rank-1 update).
void GIUpdates::step_and_reflect(int q, double t, double alpha, double beta, double* x) {
  if (single_) step_rows_all(Jf_.data(), Jf_.outerStride(), q, t, alpha, beta, x);
  else step_rows_all(J_.data(), J_.outerStride(), q, t, alpha, beta, x);
}

// 24 rows (three AVX-512 registers) per block: enough independent sums to hide the FMA latency
// of the z accumulation, few enough to stay in registers; the rows left over by blocks of 8,
// then a last block over the pad rows (n not a multiple of 8), so that every n stays on fixed-size code.
template <class T>
void GIUpdates::step_rows_all(T* J, Eigen::Index ld, int q, double t, double alpha, double beta, double* x) {
  const int nq = n_ - q;
  const double* d2 = d_.data() + q;
  const double* v = reflector_.data();
  int i0 = step_rows<24>(J, ld, n_, q, nq, d2, v, t, alpha, beta, x, 0);
  i0 = step_rows<8>(J, ld, n_, q, nq, d2, v, t, alpha, beta, x, i0);
  step_tail(J, ld, n_, q, nq, d2, v, t, alpha, beta, x, i0);
}

void GIUpdates::step(int q, double t, Eigen::VectorXd& x) {
  if (single_) {  // (β = 0: the step without a reflection)
    step_rows_all(Jf_.data(), Jf_.outerStride(), q, t, 0.0, 0.0, x.data());
    return;
  }
  const int nq = n_ - q;
  step_.noalias() = J_.topRows(n_).rightCols(nq) * d_.tail(nq);
  x.noalias() += t * step_;
}

// Column q of R⁻¹ for a new last column [d₁; α] of R: [−R⁻¹d₁/α; 1/α]. The rest of column q is
// cleared, whatever was stored there before: every column is then zero below its diagonal from its
// creation on, and drops keep it so, so the leading block is exactly upper triangular.
void GIUpdates::extend_inverse(int q, bool rates_valid) {
  if (!rates_valid) kernels::upper_times(R_inverse_, q, R_.col(q).data(), r_.data());
  const double inv = 1.0 / R_(q, q);
  R_inverse_.col(q).head(q) = -inv * r_.head(q);
  R_inverse_(q, q) = inv;
  R_inverse_.col(q).tail(n_ - q - 1).setZero();
}

void GIUpdates::append_column(int q, double alpha, bool rates_valid) {
  R_.col(q).head(q) = d_.head(q);
  R_(q, q) = alpha;
  extend_inverse(q, rates_valid);
  ++changes_;
}

void GIUpdates::drop(int k, int q, bool rotate_d) {
  for (int j = k; j + 1 < q; ++j) R_.col(j).head(j + 2) = R_.col(j + 1).head(j + 2);
  // R is now upper Hessenberg in columns k..q-2: rotate rows (j, j+1) to clear R(j+1, j).
  for (int j = k; j + 1 < q; ++j) {
    const double a = R_(j, j), b = R_(j + 1, j);
    const double h = std::hypot(a, b);
    if (h == 0.0) continue;
    const double c = a / h, s = b / h;
    R_(j, j) = h;
    R_(j + 1, j) = 0.0;
    for (int col = j + 1; col + 1 < q; ++col) {
      const double r0 = R_(j, col), r1 = R_(j + 1, col);
      R_(j, col) = c * r0 + s * r1;
      R_(j + 1, col) = -s * r0 + c * r1;
    }
    if (rotate_d) {
      const double d0 = d_[j], d1 = d_[j + 1];
      d_[j] = c * d0 + s * d1;
      d_[j + 1] = -s * d0 + c * d1;
    }
    if (single_) rotate_columns(Jf_.col(j).data(), Jf_.col(j + 1).data(), n_, c, s);
    else rotate_columns(J_.col(j).data(), J_.col(j + 1).data(), n_, c, s);
    // The same rotation on R⁻¹'s column pair: (GR)⁻¹ = R⁻¹Gᵀ. Rows past j+1 are zero in both.
    double* __restrict t0 = R_inverse_.col(j).data();
    double* __restrict t1 = R_inverse_.col(j + 1).data();
    for (int i = 0; i <= j + 1; ++i) {
      const double v0 = t0[i], v1 = t1[i];
      t0[i] = c * v0 + s * v1;
      t1[i] = -s * v0 + c * v1;
    }
  }
  // R⁻¹(rotations)ᵀ is the inverse of the rotated q columns; the inverse of the q−1 kept ones is
  // that matrix without row k (the dropped column's row) and without its last column.
  for (int col = k; col < q; ++col) {
    double* __restrict t = R_inverse_.col(col).data();
    for (int i = k; i + 1 < q; ++i) t[i] = t[i + 1];
    t[q - 1] = 0.0;
  }
  R_inverse_.col(q - 1).head(q).setZero();
  R_.col(q - 1).head(q).setZero();
  ++changes_;
}

// B = J0ᵀN in one product, Householder QR of B (skipping columns that depend on the previous ones),
// then J = J0·Q with Q = I − V T Vᵀ in the compact WY form, so that the O(n²k) work runs as
// matrix–matrix products.
int GIUpdates::add_block(const GFactor& factor, int k, double dependency_tol, int* taken) {
  const int n = n_;
  Eigen::MatrixXd& B = reflected_;
  Eigen::MatrixXd& V = householder_;
  Eigen::MatrixXd& T = wy_T_;
  double* dots = scratch_.data();
  factor.inverse_transpose_t_times(normals_.topRows(n).leftCols(k), B.topRows(n).leftCols(k));
  int p = 0;
  for (int c = 0; c < k && p < n; ++c) {
    const int nq = n - p;
    // v = [0; x] with x = B(p:n, c), the part to reflect (written at V's column p, which the next
    // column reuses when this one is skipped). Raw loops and chunks: at these lengths the set-up
    // of Eigen's dynamic-size operations cost more than their arithmetic.
    const double* bc = B.col(c).data();
    double* v = V.col(p).data();
    double head2 = 0.0;
    for (int i = 0; i < p; ++i) head2 += bc[i] * bc[i], v[i] = 0.0;
    for (int i = p; i < n; ++i) v[i] = bc[i];
    const double xn2 = kernels::dot_tail(v, v, p, n), x0 = v[p];
    const double xn = std::sqrt(xn2);
    if (!(xn > dependency_tol * std::max(1.0, std::sqrt(xn2 + head2)))) continue;
    double alpha = x0, beta = 0.0;
    if (nq > 1) {
      alpha = x0 >= 0 ? -xn : xn;
      beta = 1.0 / (xn * (xn + std::abs(x0)));
      v[p] -= alpha;
      // The reflection on the remaining columns, column by column over whole 8-row chunks (v is
      // zero above row p, so the chunk that straddles p changes nothing above it).
      const int rest = k - c - 1;
      kernels::dots_tail(v, B.data(), B.outerStride(), c + 1, rest, p, n, dots);
      for (int j = 0; j < rest; ++j) kernels::axpy_tail(-beta * dots[j], v, B.col(c + 1 + j).data(), p, n);
    } else {
      v[p] = 0.0;
    }
    // Column p of T (compact WY, Q = I − V T Vᵀ), by the recurrence of LAPACK's dlarft:
    // T(0:p, p) = −β T(0:p, 0:p) Vᵀv_p, T(p, p) = β. v_p is zero above row p, so the products
    // Vᵀv_p run over rows ≥ p only; T's columns are zero below their diagonal, so whole chunks past
    // it add nothing.
    double* tp = T.col(p).data();
    Eigen::Map<Eigen::VectorXd>(tp, p).setZero();
    kernels::dots_tail(v, V.data(), V.outerStride(), 0, p, p, n, dots);
    for (int j = 0; j < p; ++j) kernels::axpy_head(-beta * dots[j], T.col(j).data(), tp, j + 1, p);
    T(p, p) = beta;
    R_.col(p).head(p) = B.col(c).head(p);
    R_(p, p) = alpha;
    taken[p] = c;
    ++p;
  }
  if (p == 0) return 0;
  for (int c = 0; c < p; ++c) extend_inverse(c, false);
  // Q = H₀H₁…H_{p−1} = I − V T Vᵀ, so J = J0 Q = J0 − (J0 V T) Vᵀ: two panel products and
  // one with the small triangular T (a skipped reflector has β = 0, v = 0: a zero column of T).
  const Eigen::MatrixXd& J0 = factor.inverse_transpose();
  factor.inverse_transpose_times(V.topRows(n).leftCols(p), normals_.topRows(n).leftCols(p));
  if (n <= kMaxPanelRows) {
    // B = (J0 V) T, then J = J0 − B Vᵀ; Vᵀ's column c has entries in rows k ≤ c only.
    panel_product(n, p, p, normals_.data(), normals_.outerStride(), {T.data(), 1, T.outerStride()}, KRange::UpTo, 1.0,
                  nullptr, 0, B.data(), B.outerStride());
    panel_product(n, p, n, B.data(), B.outerStride(), {V.data(), V.outerStride(), 1}, KRange::UpTo, -1.0, J0.data(),
                  J0.outerStride(), J_.data(), J_.outerStride());
  } else {
    // T's strict lower triangle is zero (only columns' heads are ever written).
    B.topRows(n).leftCols(p).noalias() = normals_.topRows(n).leftCols(p) * T.topLeftCorner(p, p);
    J_.topRows(n) = J0.topLeftCorner(n, n);
    J_.topRows(n).noalias() -= B.topRows(n).leftCols(p) * V.topRows(n).leftCols(p).transpose();
  }
  if (single_) Jf_.topRows(n) = J_.topRows(n).cast<float>();  // (J_ computed in double, then stored)
  j_pending_ = false;
  changes_ += p;
  return p;
}

// Products with the maintained R⁻¹ instead of substitutions (whose sequential chains cost more).
// R's strict lower triangle is exactly zero (see drop), so plain products apply.
void GIUpdates::solve_on_active_set(int q, const double* b, const Eigen::VectorXd& a, bool refine, Eigen::VectorXd& x,
                                    Eigen::VectorXd& multipliers) {
  const int nq = n_ - q;
  const Eigen::Map<const Eigen::VectorXd> bq(b, q);
  jt_times(a.data(), jt_a_.data());
  const auto Ri = R_inverse_.topLeftCorner(q, q);
  y_.head(q).noalias() = Ri.transpose() * bq;
  if (refine) {
    scratch_.head(q) = bq;
    scratch_.head(q).noalias() -= R_.topLeftCorner(q, q).transpose() * y_.head(q);
    y_.head(q).noalias() += Ri.transpose() * scratch_.head(q);
  }
  y_.tail(nq) = -jt_a_.tail(nq);
  j_times(y_.data(), x.data());
  scratch_.head(q) = y_.head(q) + jt_a_.head(q);
  kernels::upper_times(R_inverse_, q, scratch_.data(), multipliers.data());
}

void GIUpdates::null_space_diagonal(int q, Eigen::VectorXd& P) const {
  P.setZero();
  if (single_)
    for (int c = q; c < n_; ++c) P += Jf_.col(c).head(n_).cast<double>().cwiseAbs2();
  else
    for (int c = q; c < n_; ++c) P += J_.col(c).head(n_).cwiseAbs2();
}

}  // namespace frugal::qp

// Goldfarb–Idnani dual active-set method in its numerically stable form (Goldfarb & Idnani 1983,
// "A numerically stable dual method for solving strictly convex quadratic programs").
//
// Notation. Every constraint is written as  nᵀx ≥ b  (inequality) or  nᵀx = b  (equality): row i of
// C from below is (cᵢ, lᵢ), from above (−cᵢ, −uᵢ); bound j from below (e_j, xl_j), from above
// (−e_j, −xu_j). With G = LLᵀ the solver keeps J = L⁻ᵀQ (Q orthogonal) and an upper-triangular R
// such that JᵀN_A = [R; 0] for the q active normals N_A. Then, with d = Jᵀn = [d₁; d₂]:
//   z = J₂d₂    the primal step direction (it keeps the active constraints tight),
//   r = R⁻¹d₁   the rate at which the active multipliers decrease.
// Adding a constraint reflects d₂ onto its first axis (one Householder reflection applied to the
// columns of J₂: it does the work of the n−q−1 Givens rotations of the original paper with 2/3 of the
// flops and as a BLAS-2 rank-1 update); dropping one restores R's triangular form with Givens
// rotations applied to R's rows and J's columns. Both are O(n²). R⁻¹ is kept explicitly next to R
// (a new column costs O(q) from the r at hand; a drop applies the same rotations to R⁻¹'s columns
// and deletes one row, O(q²)), so every solve with R or Rᵀ is a product without a sequential chain.
//
// Warm start. The state (J, R, active set) survives a solve. A warm solve first turns the stored
// active set into the requested one (drops and adds, O(n²) each, nothing when they agree), then
// solves the equality-constrained QP on that set in closed form (y₁ = R⁻ᵀb, y₂ = −J₂ᵀa, x = Jy,
// u = R⁻¹(y₁ + J₁ᵀa)), drops the inequalities whose multiplier came out negative until the pair
// (x, A) is dual feasible — the invariant of the dual method — and continues with the normal
// iterations. A warm list that names exactly the stored set (a controller passing back
// active_set() under frozen matrices) skips the target marking and the change pass. A cold solve
// starts from the unconstrained minimum with the equalities added.

// GCC 12 reports false -Wmaybe-uninitialized positives inside Eigen's AVX-512 packet code.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include "qp/solver.hpp"

// Infinite bounds, the finiteness checks of the input and the ±inf objective need IEEE semantics,
// which -ffinite-math-only (part of -ffast-math) removes; -fassociative-math would also make the
// statuses depend on the compiler's reordering. Other flags change rounding only, which the
// margins of the final check absorb (tests/qp/test_scaling.cpp).
#if defined(__FAST_MATH__) || defined(__FINITE_MATH_ONLY__) && __FINITE_MATH_ONLY__
#error "frugal::qp needs IEEE floating point: build without -ffast-math / -ffinite-math-only"
#endif

#include "qp/cholesky.hpp"
#include "qp/panel.hpp"

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <string>

namespace frugal::qp {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr signed char kEq = 2;
constexpr signed char kIgnored = 3;  // a redundant (dependent, satisfied to rounding) constraint, for one run
constexpr double kRoundingResidual = 1e-12;  // relative to a row's terms: a violation this small is rounding
constexpr double kTiny = std::numeric_limits<double>::min();  // guards a ratio whose numerator is 0
constexpr double kRoundingUlps = 64;  // kkt_check: the rounding of x, in units of ε·‖x‖∞

using Clock = std::chrono::steady_clock;
double micros_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::micro>(Clock::now() - t0).count();
}

[[noreturn]] void fail(const std::string& what) { throw std::invalid_argument("frugal::qp::Solver: " + what); }

// The shortest decimal that reads back to x (std::to_string's %f shows 1e-9 as 0.000000).
std::string shortest(double x) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, x);
  return std::string(buf, r.ptr);
}


// Σᵢ a[i]b[i] and b += s·a over rows [r0, n), by whole 8-row chunks from r0 rounded down to a
// multiple of 8: a must be zero in the rows between (a Householder vector is zero above its row).
// Fixed-size chunks instead of Eigen's dynamic segments, whose set-up cost dominated at these lengths.
using Chunk = Eigen::Matrix<double, 8, 1>;
double dot_tail(const double* a, const double* b, int r0, int n) {
  int i = r0 & ~7;
  Chunk acc = Chunk::Zero();
  for (; i + 8 <= n; i += 8) acc += Eigen::Map<const Chunk>(a + i).cwiseProduct(Eigen::Map<const Chunk>(b + i));
  double sum = acc.sum();
  for (; i < n; ++i) sum += a[i] * b[i];
  return sum;
}
void axpy_tail(double s, const double* a, double* b, int r0, int n) {
  int i = r0 & ~7;
  for (; i + 8 <= n; i += 8) Eigen::Map<Chunk>(b + i) += s * Eigen::Map<const Chunk>(a + i);
  for (; i < n; ++i) b[i] += s * a[i];
}
// out[j] = vᵀ(column first + j of the matrix at base, leading dimension ld) over rows [r0, n) for
// j < count, v zero in the rows between r0 rounded down and r0 as for dot_tail. Four columns at a
// time: one dot product alone is a chain of dependent FMAs, four interleave (a quarter less time
// for the reflections of a 72×18 QR; docs/benchmarks.md).
void dots_tail(const double* v, const double* base, Eigen::Index ld, int first, int count, int r0, int n,
               double* out) {
  const int i0 = r0 & ~7, n8 = i0 + (n - i0) / 8 * 8;
  int j = 0;
  for (; j + 4 <= count; j += 4) {
    const double* a = base + (first + j) * ld;
    const double* b = a + ld;
    const double* c = b + ld;
    const double* d = c + ld;
    Chunk sa = Chunk::Zero(), sb = Chunk::Zero(), sc = Chunk::Zero(), sd = Chunk::Zero();
    for (int i = i0; i < n8; i += 8) {
      const Chunk vi = Eigen::Map<const Chunk>(v + i);
      sa += vi.cwiseProduct(Eigen::Map<const Chunk>(a + i));
      sb += vi.cwiseProduct(Eigen::Map<const Chunk>(b + i));
      sc += vi.cwiseProduct(Eigen::Map<const Chunk>(c + i));
      sd += vi.cwiseProduct(Eigen::Map<const Chunk>(d + i));
    }
    double ra = sa.sum(), rb = sb.sum(), rc = sc.sum(), rd = sd.sum();
    for (int i = n8; i < n; ++i) ra += v[i] * a[i], rb += v[i] * b[i], rc += v[i] * c[i], rd += v[i] * d[i];
    out[j] = ra, out[j + 1] = rb, out[j + 2] = rc, out[j + 3] = rd;
  }
  for (; j < count; ++j) out[j] = dot_tail(v, base + (first + j) * ld, r0, n);
}

// Rows [i0, …) of step_and_reflect by whole blocks of B rows: z = J₂d₂ on the block, x += t·z,
// J₂ −= (β(z − αJ₂e₁))vᵀ on the block. Returns the first row left over.
template <int B>
int step_rows(Eigen::MatrixXd& J, int n, int q, int nq, const double* d2, const double* v, double t, double alpha,
              double beta, double* x, int i0) {
  using Block = Eigen::Matrix<double, B, 1>;
  for (; i0 + B <= n; i0 += B) {
    Block zb = Block::Zero();
    for (int j = 0; j < nq; ++j) zb += d2[j] * J.col(q + j).template segment<B>(i0);
    Eigen::Map<Block>(x + i0) += t * zb;
    if (beta == 0.0) continue;
    const Block wb = beta * (zb - alpha * J.col(q).template segment<B>(i0));
    for (int j = 0; j < nq; ++j) J.col(q + j).template segment<B>(i0) -= v[j] * wb;
  }
  return i0;
}

// b += s·a over rows [0, rows), by whole chunks up to rows rounded up (at most n): a must be zero
// in the rows between.
void axpy_head(double s, const double* a, double* b, int rows, int n) {
  const int end = std::min((rows + 7) & ~7, n);
  int i = 0;
  for (; i + 8 <= end; i += 8) Eigen::Map<Chunk>(b + i) += s * Eigen::Map<const Chunk>(a + i);
  for (; i < end; ++i) b[i] += s * a[i];
}

// out[0, q) = U·v for the leading q×q block of U, upper triangular with exact zeros below its
// diagonal: by 8-row chunks, each summing only the columns from its first row on (half the flops of
// the dense product, none of the set-up cost of Eigen's), with two accumulators to halve the chain
// of dependent adds.
void upper_times(const Eigen::MatrixXd& U, int q, const double* v, double* out) {
  const int n = static_cast<int>(U.rows());
  const Eigen::Index ld = U.outerStride();
  const double* u = U.data();
  int i0 = 0;
  for (; i0 < q && i0 + 8 <= n; i0 += 8) {
    Chunk a0 = Chunk::Zero(), a1 = Chunk::Zero();
    int j = i0;
    for (; j + 2 <= q; j += 2) {
      a0 += v[j] * Eigen::Map<const Chunk>(u + j * ld + i0);
      a1 += v[j + 1] * Eigen::Map<const Chunk>(u + (j + 1) * ld + i0);
    }
    if (j < q) a0 += v[j] * Eigen::Map<const Chunk>(u + j * ld + i0);
    Eigen::Map<Chunk>(out + i0) = a0 + a1;
  }
  for (int i = i0; i < q; ++i) {  // rows past the last whole chunk
    double sum = 0.0;
    for (int j = i; j < q; ++j) sum += u[j * ld + i] * v[j];
    out[i] = sum;
  }
}

// Whether every entry is finite: x − x is 0 for a finite x and NaN for ±∞ or NaN, and NaN survives
// the sums. Four independent sums, so that loads rather than the latency of dependent adds bound it
// (a single sum, as in M.sum(), took a sixth of a factorization); a matrix without gaps
// between its columns is scanned as one array.
bool all_finite(const double* p, Eigen::Index len) {
  Chunk s0 = Chunk::Zero(), s1 = Chunk::Zero(), s2 = Chunk::Zero(), s3 = Chunk::Zero();
  Eigen::Index i = 0;
  for (; i + 32 <= len; i += 32) {
    const Chunk c0 = Eigen::Map<const Chunk>(p + i), c1 = Eigen::Map<const Chunk>(p + i + 8);
    const Chunk c2 = Eigen::Map<const Chunk>(p + i + 16), c3 = Eigen::Map<const Chunk>(p + i + 24);
    s0 += c0 - c0, s1 += c1 - c1, s2 += c2 - c2, s3 += c3 - c3;
  }
  for (; i + 8 <= len; i += 8) {
    const Chunk c0 = Eigen::Map<const Chunk>(p + i);
    s1 += c0 - c0;
  }
  double tail = 0.0;
  for (; i < len; ++i) tail += p[i] - p[i];
  return ((s0 + s1) + (s2 + s3)).sum() + tail == 0.0;
}
bool all_finite(const Eigen::Ref<const Eigen::MatrixXd>& M) {
  if (M.outerStride() == M.rows()) return all_finite(M.data(), M.size());
  for (Eigen::Index j = 0; j < M.cols(); ++j)
    if (!all_finite(M.col(j).data(), M.rows())) return false;
  return true;
}

// Validation of a problem vector without a branch per element in the common case.
void check_vector(const Eigen::Ref<const Eigen::VectorXd>& v, int size, const char* name, bool allow_inf) {
  if (v.size() != size)
    fail(std::string(name) + " has size " + std::to_string(v.size()) + ", expected " + std::to_string(size));
  // Vectorized: with ±inf allowed, one sum, which NaN makes NaN (the exact scan below runs only
  // then, and on the harmless false alarm of +inf and −inf together); else all_finite.
  const bool ok = allow_inf ? !std::isnan(v.sum()) : all_finite(v.data(), size);
  if (ok) return;
  for (int i = 0; i < size; ++i) {
    const double e = v[i];
    if (std::isnan(e) || (!allow_inf && !std::isfinite(e)))
      fail(std::string(name) + "[" + std::to_string(i) + "] is " + shortest(e) +
           (allow_inf ? " (NaN is not allowed)" : " (must be finite)"));
  }
}

// lo ≤ hi elementwise, and neither lo = +inf nor hi = −inf (NaN was rejected before).
void check_bounds(const Eigen::Ref<const Eigen::VectorXd>& lo, const Eigen::Ref<const Eigen::VectorXd>& hi,
                  const char* lo_name, const char* hi_name, const char* what) {
  // Three vectorized reductions. lo − hi is NaN only when lo = +inf or hi = −inf, which the other
  // two catch.
  if (lo.size() == 0 ||
      (!((lo - hi).maxCoeff() > 0) && lo.maxCoeff() < kInf && hi.minCoeff() > -kInf))
    return;
  for (Eigen::Index i = 0; i < lo.size(); ++i) {
    const std::string at = "[" + std::to_string(i) + "] = ";
    if (lo[i] > hi[i])
      fail(lo_name + at + shortest(lo[i]) + " > " + hi_name + at + shortest(hi[i]));
    if (lo[i] == kInf || hi[i] == -kInf)
      fail(std::string(what) + " " + std::to_string(i) + " has an infinite bound on the wrong side");
  }
}

}  // namespace

std::string_view to_string(Status s) {
  switch (s) {
    case Status::Optimal: return "optimal";
    case Status::Infeasible: return "infeasible";
    case Status::MaxIterations: return "max_iterations";
    case Status::NonConvex: return "non_convex";
    case Status::NumericalFailure: return "numerical_failure";
    case Status::NotSolved: return "not_solved";
  }
  return "unknown";
}

// ---------------------------------------------------------------------------------------------
// Lifecycle

namespace {

// The valid ranges of Settings (solver.hpp), with a message naming the field, its value and the range.
void validate(const Settings& s) {
  auto bad = [](const char* field, const std::string& value, const char* range) {
    throw std::invalid_argument(std::string("frugal::qp::Settings: ") + field + " = " + value + " is out of range (valid: " +
                                range + ")");
  };
  auto number = [](double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%g", v);
    return std::string(buf);
  };
  auto at_least_zero = [&](const char* field, double v) {
    if (!(v >= 0 && v < kInf)) bad(field, number(v), "a finite number ≥ 0");
  };
  auto positive = [&](const char* field, double v) {
    if (!(v > 0 && v < kInf)) bad(field, number(v), "a finite number > 0");
  };
  if (s.max_iterations < 1) bad("max_iterations", std::to_string(s.max_iterations), "an integer ≥ 1");
  at_least_zero("feasibility_tol", s.feasibility_tol);
  at_least_zero("zero_row_tol", s.zero_row_tol);
  at_least_zero("dependency_tol", s.dependency_tol);
  at_least_zero("dependent_residual_tol", s.dependent_residual_tol);
  positive("stationarity_check_tol", s.stationarity_check_tol);
  positive("primal_check_tol", s.primal_check_tol);
  positive("proximal_epsilon", s.proximal_epsilon);
  if (s.proximal_max_outer < 1) bad("proximal_max_outer", std::to_string(s.proximal_max_outer), "an integer ≥ 1");
  at_least_zero("proximal_tol", s.proximal_tol);
  at_least_zero("proximal_stationarity_tol", s.proximal_stationarity_tol);
}

}  // namespace

void Solver::update_settings(const Settings& settings) {
  validate(settings);
  settings_ = settings;
  if (inner_.solver) inner_.solver->update_settings(settings);
}

void Solver::setup(int n, int m, const Settings& settings) {
  if (n <= 0) fail("setup: n must be positive, got " + std::to_string(n));
  if (m < 0) fail("setup: m must be non-negative, got " + std::to_string(m));
  validate(settings);
  {
    // The copies of C (Cᵀ and the tiles) are of the size of C itself; beyond the budget, a clear error.
    const double blocks = double((m + kTile - 1) / kTile);
    const double bytes = 8.0 * (2.0 * double(m) * n) + 2.0 * sizeof(int) * blocks * n;
    if (bytes > double(kMaxDenseBytes))
      fail("setup: n = " + std::to_string(n) + ", m = " + std::to_string(m) + " needs " +
           std::to_string(static_cast<long long>(bytes / (1 << 20))) + " MiB for the copies of C, above the limit of " +
           std::to_string(kMaxDenseBytes >> 20) + " MiB");
  }
  settings_ = settings;
  n_ = n;
  m_ = m;
  factorized_ = false;
  matrices_changed();
  state_valid_ = false;
  q_ = 0;
  x_.setZero(n);
  info_ = Info{};
  active_out_.clear();
  active_out_.reserve(n);
  // What every mode needs, O(n + m) or of the size of C itself: the copies of C and of G's
  // diagonal that Cx, Cᵀy and the final check read, the problem vectors, the active set.
  g_diag_.setZero(n);
  Ct_.setZero(cholesky_padded(n), m);  // columns on whole 8-double blocks, as J's (the pad rows zero)
  tile_start_.assign(row_blocks() + 1, 0);
  zero_start_.assign(row_blocks() + 1, 0);
  cx_live_.assign(row_blocks(), 1);
  tile_col_.assign(static_cast<std::size_t>(row_blocks()) * n, 0);
  zero_col_.assign(static_cast<std::size_t>(row_blocks()) * n, 0);
  col_used_.assign(n, 1);
  tiles_packed_ = false;
  tile_val_.setZero(static_cast<Eigen::Index>(row_blocks()) * n * kTile);
  row_norm_.setZero(m);
  pick_scale_.setZero(m + n);
  pick_reduced_.setZero(m + n);
  elig_.setZero(m + n);
  score_.setZero(m + n);
  a_.setZero(n);
  l_.setZero(m);
  u_.setZero(m);
  xl_.setZero(n);
  xu_.setZero(n);
  a_eff_.setZero(n);
  xk_.setZero(n);
  mult_.setZero(n);
  act_id_.assign(n, -1);
  act_sign_.assign(n, 0);
  act_eq_.assign(n, 0);
  active_pos_.assign(n + m, -1);
  target_.assign(n + m, 0);
  ignored_marks_ = false;
  d_.setZero(n);
  z_.setZero(n);
  r_.setZero(n);
  w_.setZero(n);
  y_.setZero(n);
  xprev_.setZero(n);
  Cx_.setZero(m);
  Gx_.setZero(n);
  bA_.setZero(n);
  tmp_.setZero(n);
  eq_pick_.setZero(m + n);
  eq_ids_.assign(n + m, -1);
  eq_act_.assign(n, -1);
  rowbuf_.setZero(n);
  cand_.assign(n + m, 0);
  transformed_ = false;
  // The n×n work matrices of the dual method: now when they are small (the controller's QPs: no
  // allocation in factorize or solve after setup), else when a factorization needs them (a problem
  // whose variables are mostly separable never does).
  release_engine();
  if (engine_bytes(n) <= kEagerEngineBytes) allocate_engine();
}

double Solver::engine_bytes(int n) {
  const double np = cholesky_padded(n);
  return 8.0 * (6.0 * double(n) * n + 5.0 * np * n + 3.0 * np * np);  // (see allocate_engine)
}

void Solver::release_engine() {
  for (Eigen::MatrixXd* M : {&Lp_, &Gk_, &J0_, &Linv_, &J_, &R_, &Ri_, &Nb_, &Bb_, &V_, &T_, &eq_J_, &eq_R_, &eq_Ri_})
    M->resize(0, 0);
  engine_allocated_ = false;
}

void Solver::allocate_engine() {
  const int n = n_;
  if (engine_bytes(n) > double(kMaxDenseBytes)) {
    // The largest n within the budget, for the message.
    int fit = 1;
    while (engine_bytes(2 * fit) <= double(kMaxDenseBytes)) fit *= 2;
    for (int step = fit / 2; step > 0; step /= 2)
      if (engine_bytes(fit + step) <= double(kMaxDenseBytes)) fit += step;
    fail("factorize: " + std::to_string(n) + " coupled variables need " +
         std::to_string(static_cast<long long>(engine_bytes(n) / (1 << 20))) +
         " MiB of dense work storage (fourteen n×n matrices), above the limit of " + std::to_string(kMaxDenseBytes >> 20) +
         " MiB (n ≤ " + std::to_string(fit) + "; variables with a diagonal row of G that appear in no row of C do not count)");
  }
  // The dense block is factorized padded to a multiple of the kernel's block (cholesky.hpp).
  const int np = cholesky_padded(n);
  Lp_.setZero(np, np);
  Gk_.setZero(n, n);
  J0_.setZero(np, np);
  Linv_.setZero(np, np);
  j0_dense_ = -1;
  // J's columns start on whole 8-double blocks (rows padded to a multiple of 8, the pad rows zero):
  // for n not a multiple of 8 its chunked loads would otherwise straddle cache lines.
  J_.setZero(np, n);
  R_.setZero(n, n);
  Ri_.setZero(n, n);
  Nb_.setZero(np, n);  // (padded rows as J's)
  Bb_.setZero(np, n);
  V_.setZero(np, n);
  T_.setZero(n, n);
  eq_J_.setZero(np, n);
  eq_R_.setZero(n, n);
  eq_Ri_.setZero(n, n);
  engine_allocated_ = true;
}

void Solver::check_matrix(const Eigen::Ref<const Eigen::MatrixXd>& M, int rows, int cols, const char* name) const {
  if (n_ == 0) fail("factorize called before setup");
  if (M.rows() != rows || M.cols() != cols)
    fail(std::string(name) + " is " + std::to_string(M.rows()) + "×" + std::to_string(M.cols()) + ", expected " +
         std::to_string(rows) + "×" + std::to_string(cols));
  if (all_finite(M)) return;  // the exact scan below only runs on failure
  for (Eigen::Index j = 0; j < M.cols(); ++j)
    for (Eigen::Index i = 0; i < M.rows(); ++i)
      if (!std::isfinite(M(i, j)))
        fail(std::string(name) + "(" + std::to_string(i) + "," + std::to_string(j) + ") is not finite");
}

void Solver::decoupled_split(const Eigen::Ref<const Eigen::MatrixXd>& G) {
  const int n = n_;
  g_diag_ = G.diagonal();
  g_max_ = g_diag_.cwiseAbs().maxCoeff();  // bounds every |G_jk| of a positive semidefinite G
  // Trailing variables whose rows of G (lower triangle, the part the Cholesky reads) are zero off
  // the diagonal are decoupled: their block of L is diagonal, so only the leading block needs the
  // O(k³) work. In a whole-body controller these are the contact forces with their ε‖f‖² cost
  // (k = 48 of n = 72: 0.3 of the dense flops). k is one past the last row with a nonzero in the
  // strict lower triangle, found column by column from the bottom (contiguous reads).
  // Each column is first tested whole below the current k by a vectorized max (the common case:
  // nothing there); only a column with a nonzero is scanned.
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

bool Solver::factorize_G(const Eigen::Ref<const Eigen::MatrixXd>& G) {
  const int n = n_, k = dense_;
  eps_factorized_ = settings_.proximal ? settings_.proximal_epsilon : 0.0;
  // J0 = [U 0; 0 D]: the kernel writes U's upper triangle (and the pad), the loop below D; the
  // zeros elsewhere stay from the last clear, which is needed only when the layout changes.
  if (k != j0_dense_) {
    J0_.setZero();
    Linv_.setZero();
    j0_dense_ = k;
  }
  double dmin = kInf, dmax = 0;  // of L's diagonal: a numerically singular G is rejected below
  if (k > 0) {
    // The dense block in one pass over G's columns: whole into Gk_ (without ε, for Gx in the KKT
    // check), its lower triangle into the kernel's padded input A, whose strict upper triangle
    // within the diagonal blocks is read too and gets zeros. (Mirroring the lower triangle into
    // the upper one, a strided transpose, cost more than the rest of the copy.)
    const int kp = cholesky_padded(k);
    auto A = Lp_.topLeftCorner(kp, kp);
    for (int j = 0; j < k; ++j) {
      const double* g = G.col(j).data();
      double* gk = Gk_.col(j).data();
      double* aj = A.col(j).data();
      Eigen::Map<Eigen::VectorXd>(gk, k) = Eigen::Map<const Eigen::VectorXd>(g, k);
      for (int i = j & ~7; i < j; ++i) aj[i] = 0.0;
      for (int i = j; i < k; ++i) aj[i] = g[i];
      for (int i = k; i < kp; ++i) aj[i] = 0.0;
    }
    if (eps_factorized_ > 0) A.diagonal().head(k).array() += eps_factorized_;
    if (kp > k) {
      A.rightCols(kp - k).setZero();
      A.diagonal().tail(kp - k).setOnes();
    }
    // In place on preallocated storage: no allocation after setup.
    if (!cholesky_with_inverse(A, J0_.topLeftCorner(kp, kp), Linv_.topLeftCorner(kp, kp))) return false;
    dmin = A.diagonal().head(k).minCoeff();
    dmax = A.diagonal().head(k).maxCoeff();
    if (!all_finite(J0_.topLeftCorner(k, k))) return false;
  }
  for (int j = k; j < n; ++j) {  // after the kernel, which wrote the pad's ones over this diagonal
    const double djj = G(j, j) + eps_factorized_;
    if (!(djj > 0)) return false;
    const double ljj = std::sqrt(djj);
    dmin = std::min(dmin, ljj);
    dmax = std::max(dmax, ljj);
    J0_(j, j) = 1.0 / ljj;
  }
  // A Cholesky that "succeeds" on a numerically singular G gives a useless J; reject it.
  return dmin > 0 && dmin >= 1e-12 * dmax && std::isfinite(dmax);
}

// The row norms from the tiles (pack_tiles also writes Cᵀ).
void Solver::products_C(const Eigen::Ref<const Eigen::MatrixXd>& C) {
  pack_tiles(C);
  row_squares(nullptr, row_norm_.data());
  // A sum of squares beyond 2^±1000 may have overflowed (a row of 1e155 would get an infinite norm
  // and be ignored) or underflowed (a row of 1e-170 would look empty): those rows, and the empty
  // ones, get their norm again scaled by their largest entry.
  constexpr double kSquaresLow = 0x1p-1000, kSquaresHigh = 0x1p1000;
  const bool redo = m_ > 0 && !(row_norm_.minCoeff() >= kSquaresLow && row_norm_.maxCoeff() <= kSquaresHigh);
  const double* val = tile_val_.data();
  for (int i = 0; i < m_; ++i) {
    double nrm = std::sqrt(row_norm_[i]);
    if (redo && !(row_norm_[i] >= kSquaresLow && row_norm_[i] <= kSquaresHigh)) {
      const int b = i / kTile, r = i % kTile;
      double most = 0.0, sum = 0.0;
      for (int t = tile_start_[b]; t < tile_start_[b + 1]; ++t) most = std::max(most, std::abs(val[kTile * t + r]));
      if (most > 0)
        for (int t = tile_start_[b]; t < tile_start_[b + 1]; ++t) {
          const double v = val[kTile * t + r] / most;
          sum += v * v;
        }
      nrm = most * std::sqrt(sum);  // (inf only when the norm itself exceeds the double range)
    }
    row_norm_[i] = nrm > settings_.zero_row_tol ? nrm : 0.0;
  }
}

// out[i] = Σ_j C(i, j)² w_j (w_j = 1 without w) from the tiles, eight rows at a time.
void Solver::row_squares(const double* w, double* out) const {
  const double* val = tile_val_.data();
  for (int b = 0; b < row_blocks(); ++b) {
    Tile sum = Tile::Zero();
    for (int t = tile_start_[b]; t < tile_start_[b + 1]; ++t) {
      const Tile sq = Eigen::Map<const Tile>(val + kTile * t).cwiseAbs2();
      sum += w ? Tile(sq * w[tile_col_[t]]) : sq;
    }
    const int r0 = kTile * b, h = std::min(kTile, m_ - r0);
    Eigen::Map<Eigen::VectorXd>(out + r0, h) = sum.head(h);
  }
}

// C by tiles of kTile rows × 1 column, for Cx: the nonzero tiles of each block of rows, packed.
// C's zero pattern rarely changes from one factorization to the next (a controller's structure is
// fixed), so the pattern of the last packing is reused when C's tiles outside it are still zero:
// then only the listed tiles are copied, into the packing and into Cᵀ (whose other entries stay
// zero from the last rebuild, which writes all of it: a whole strided transpose costs far more).
// Otherwise the pattern is rebuilt. (A listed tile that has become zero is harmless.) The loops
// are branch-free over the tiles: branches on an irregular pattern mispredict, and a write
// position that depends on the previous test chains them all.
void Solver::pack_tiles(const Eigen::Ref<const Eigen::MatrixXd>& C) {
  const int blocks = row_blocks(), full = m_ / kTile;
  const double* c = C.data();
  const Eigen::Index ld = C.outerStride();
  // Tile (b, j) as a vector; the rows past m of a last partial block read as zero. (Raw maps: the
  // same through Ref::segment with a runtime branch was several times slower.)
  auto tile = [&](int b, int j) -> Tile {
    const double* p = c + j * ld + kTile * b;
    if (b < full) return Eigen::Map<const Tile>(p);
    Tile v = Tile::Zero();
    for (int i = 0; i < m_ - kTile * b; ++i) v[i] = p[i];
    return v;
  };
  if (tiles_packed_) {
    Tile outside = Tile::Zero();
    for (int b = 0; b < blocks; ++b)
      for (int z = zero_start_[b]; z < zero_start_[b + 1]; ++z) outside = outside.cwiseMax(tile(b, zero_col_[z]).cwiseAbs());
    if (outside.maxCoeff() == 0.0) {
      // Cᵀ too, from the listed tiles only: its other entries are zeros written at the last rebuild.
      double* val = tile_val_.data();
      double* ct = Ct_.data();
      const Eigen::Index n = Ct_.outerStride();
      for (int b = 0; b < full; ++b)
        for (int t = tile_start_[b]; t < tile_start_[b + 1]; ++t) {
          const int j = tile_col_[t];
          const Tile v = Eigen::Map<const Tile>(c + j * ld + kTile * b);
          Eigen::Map<Tile>(val + kTile * t) = v;
          for (int r = 0; r < kTile; ++r) ct[j + (kTile * b + r) * n] = v[r];
        }
      for (int b = full; b < blocks; ++b)
        for (int t = tile_start_[b]; t < tile_start_[b + 1]; ++t) {
          const int j = tile_col_[t];
          const Tile v = tile(b, j);
          Eigen::Map<Tile>(val + kTile * t) = v;
          for (int r = 0; r < m_ - kTile * b; ++r) ct[j + (kTile * b + r) * n] = v[r];
        }
      return;
    }
  }
  int t = 0, z = 0;
  for (int b = 0; b < blocks; ++b) {
    tile_start_[b] = t;
    zero_start_[b] = z;
    for (int j = 0; j < n_; ++j) {
      const Tile v = tile(b, j);
      const bool nonzero = v.cwiseAbs().maxCoeff() > 0.0;
      tile_val_.segment<kTile>(kTile * t) = v;  // kept when nonzero, else overwritten by the next
      tile_col_[t] = j;
      zero_col_[z] = j;
      t += nonzero;
      z += !nonzero;
    }
  }
  tile_start_[blocks] = t;
  zero_start_[blocks] = z;
  tiles_packed_ = true;
  // The columns of C with a nonzero tile (a tile listed in the kept pattern that became zero keeps
  // its column marked: harmless).
  std::fill(col_used_.begin(), col_used_.end(), 0);
  for (int k = 0; k < t; ++k) col_used_[tile_col_[k]] = 1;
  Ct_.topRows(n_) = C.transpose();
}

void Solver::selection_scales() {
  // The metric is the diagonal of the factorized matrix (G + εI in proximal mode), positive here.
  Eigen::VectorXd& inv_diag = tmp_;
  for (int j = 0; j < n_; ++j) {
    const double gjj = g_diag_[j] + eps_factorized_;
    pick_scale_[m_ + j] = std::sqrt(gjj);
    inv_diag[j] = 1.0 / gjj;
  }
  row_squares(inv_diag.data(), pick_scale_.data());
  for (int i = 0; i < m_; ++i) pick_scale_[i] = row_norm_[i] == 0 ? 0.0 : 1.0 / std::sqrt(pick_scale_[i]);
}

// The scales of pick_scale_, but in the metric P = J₂J₂ᵀ of the state right after a block add (the
// equalities of a cold start, or those and a warm set), whose diagonal is the squared row norms of J₂: bound j gets
// 1/√P_jj, row i 1/√(Σ_j C(i, j)² P_jj). P is G⁻¹ restricted to the null space of the equalities, so
// it knows what they already fix, which diag(G)⁻¹ does not: on the controller family a cold solve
// takes fewer active-set changes and fewer drops (counts in docs/solver.md). The exact ‖J₂ᵀn‖ of
// every candidate would save more, but costs a product per candidate row. Kept static during the
// loop (updating P after every add picked worse) and for the warm solves until the next
// factorization (warm + frozen solves change as many constraints as with diag(G)'s scales).
void Solver::reduced_selection_scales() {
  Eigen::VectorXd& P = tmp_;
  P.setZero();
  for (int c = q_; c < n_; ++c) P += J_.col(c).head(n_).cwiseAbs2();
  constexpr double kFloor = 1e-300;  // a variable the equalities fix: its bound comes first, and the
                                     // dual loop's dependence test then decides
  for (int j = 0; j < n_; ++j) pick_reduced_[m_ + j] = 1.0 / std::sqrt(std::max(P[j], kFloor));
  row_squares(P.data(), pick_reduced_.data());
  for (int i = 0; i < m_; ++i)
    pick_reduced_[i] = row_norm_[i] == 0 ? 0.0 : 1.0 / std::sqrt(std::max(pick_reduced_[i], kFloor));
}

// Whether the magnitudes of G and C call for equilibration: a nonzero diagonal entry of G or row
// norm of C outside [2^-64, 2^64] (an infinite norm included). Inside, the dual method's
// products stay far from overflow and underflow and the scaling is the identity.
bool Solver::matrices_out_of_band() const {
  constexpr double kLow = 0x1p-64, kHigh = 0x1p64;
  auto out = [&](const Eigen::VectorXd& v) {
    const auto mag = v.array().abs();
    return ((mag > 0.0) && (mag < kLow)).any() || (mag > kHigh).any();
  };
  return out(g_diag_) || (m_ > 0 && out(row_norm_));
}

// Separable variables: decoupled (a diagonal row of G) with G_jj > 0 and in no row of C. Each is
// min ½G_jj x_j² + a_j x_j over [xl_j, xu_j], solved in closed form.
int Solver::count_separable() const {
  int count = 0;
  for (int j = dense_; j < n_; ++j) count += (g_diag_[j] > 0) & (col_used_[j] == 0);
  return count;
}

bool Solver::transform_needed() const {
  return allow_transform_ && ((settings_.equilibrate && matrices_out_of_band()) || count_separable() > 0);
}

Status Solver::factorize(const Eigen::Ref<const Eigen::MatrixXd>& G, const Eigen::Ref<const Eigen::MatrixXd>& C) {
  check_matrix(G, n_, n_, "G");
  check_matrix(C, m_, n_, "C");
  const auto t0 = Clock::now();
  state_valid_ = false;
  products_C(C);
  decoupled_split(G);
  if (transform_needed()) {
    factorized_ = factorize_transformed(G, C);
  } else {
    transformed_ = false;
    if (!engine_allocated_) allocate_engine();
    factorized_ = factorize_G(G);
  }
  matrices_changed();
  info_.factorize_time_us = micros_since(t0);
  info_.status = factorized_ ? Status::NotSolved : Status::NonConvex;
  return info_.status;
}

Status Solver::update_G(const Eigen::Ref<const Eigen::MatrixXd>& G) {
  check_matrix(G, n_, n_, "G");
  const auto t0 = Clock::now();
  state_valid_ = false;
  decoupled_split(G);
  if (transformed_ || transform_needed()) {
    const Eigen::MatrixXd C = Ct_.topRows(n_).transpose();  // (the transformed path is allowed to allocate)
    return factorize(G, C);
  }
  factorized_ = factorize_G(G);
  matrices_changed();
  info_.factorize_time_us = micros_since(t0);
  info_.status = factorized_ ? Status::NotSolved : Status::NonConvex;
  return info_.status;
}

Status Solver::update_C(const Eigen::Ref<const Eigen::MatrixXd>& C) {
  check_matrix(C, m_, n_, "C");
  const auto t0 = Clock::now();
  state_valid_ = false;
  products_C(C);
  if (transformed_ || transform_needed()) {
    Eigen::MatrixXd G = Eigen::MatrixXd::Zero(n_, n_);  // the user's G again: its dense block and diagonal
    G.topLeftCorner(dense_, dense_) = Gk_.topLeftCorner(dense_, dense_);
    G.diagonal().tail(n_ - dense_) = g_diag_.tail(n_ - dense_);
    return factorize(G, C);
  }
  matrices_changed();
  info_.factorize_time_us = micros_since(t0);
  info_.status = factorized_ ? Status::NotSolved : Status::NonConvex;
  return info_.status;
}

namespace {

// 2^-⌊log2(v)/2⌋: about 1/√v, a power of two so that scaling by it is exact.
double inverse_sqrt_pow2(double v) {
  if (!(v > 0) || !(v < kInf)) return 1.0;
  const int e = std::ilogb(v);
  return std::ldexp(1.0, -static_cast<int>(std::floor(e / 2.0)));
}

// Ruiz equilibration of [G Cᵀ; C 0] in place by powers of two: variables by D, rows by E, so that
// every column and row of the scaled matrix has its largest entry near 1 (the iteration halves the
// exponent of each imbalance), then the objective by σ so that max |G_jj| ∈ [1, 2).
void equilibrate(Eigen::MatrixXd& G, Eigen::MatrixXd& C, Eigen::VectorXd& D, Eigen::VectorXd& E, double& sigma) {
  const Eigen::Index n = G.rows(), m = C.rows();
  D.setOnes(n);
  E.setOnes(m);
  Eigen::VectorXd d(n), e(m);
  for (int iteration = 0; iteration < 40; ++iteration) {
    bool changed = false;
    for (Eigen::Index j = 0; j < n; ++j) {
      double most = G.col(j).cwiseAbs().maxCoeff();
      if (m > 0) most = std::max(most, C.col(j).cwiseAbs().maxCoeff());
      d[j] = inverse_sqrt_pow2(most);
      changed |= d[j] != 1.0;
    }
    for (Eigen::Index i = 0; i < m; ++i) {
      e[i] = inverse_sqrt_pow2(C.row(i).cwiseAbs().maxCoeff());
      changed |= e[i] != 1.0;
    }
    if (!changed) break;
    G = d.asDiagonal() * G * d.asDiagonal();
    C = e.asDiagonal() * C * d.asDiagonal();
    D = D.cwiseProduct(d);
    E = E.cwiseProduct(e);
  }
  const double gmax = G.diagonal().cwiseAbs().maxCoeff();
  sigma = gmax > 0 && gmax < kInf ? std::ldexp(1.0, -std::ilogb(gmax)) : 1.0;
  G *= sigma;
}

}  // namespace

// The transformed path: the separable variables are left out (solved in closed form by each
// solve), and the others, the core, form a problem of their own, equilibrated when the magnitudes
// call for it (G̃ = σ D G D, C̃ = E C D, all powers of two), which inner_ factorizes and solves. The
// user's matrices stay in this solver's copies (Gk_'s dense block, the diagonal, Cᵀ and the tiles)
// for the final check in the caller's units. This path allocates what it needs on first use.
bool Solver::factorize_transformed(const Eigen::Ref<const Eigen::MatrixXd>& G, const Eigen::Ref<const Eigen::MatrixXd>& C) {
  transformed_ = true;
  const int k = dense_;
  if (Gk_.rows() < k) Gk_.resize(k, k);
  Gk_.topLeftCorner(k, k) = G.topLeftCorner(k, k);
  core_var_.clear();
  core_index_.assign(n_, -1);
  for (int j = 0; j < n_; ++j)
    if (j < k || !(g_diag_[j] > 0) || col_used_[j]) {
      core_index_[j] = static_cast<int>(core_var_.size());
      core_var_.push_back(j);
    }
  const int nc = static_cast<int>(core_var_.size());
  if (nc == 0) return true;  // every variable separable (then C has no nonzero entry)
  core_G_.resize(nc, nc);
  core_C_.resize(m_, nc);
  for (int b = 0; b < nc; ++b) {
    for (int a = 0; a < nc; ++a) core_G_(a, b) = G(core_var_[a], core_var_[b]);
    core_C_.col(b) = C.col(core_var_[b]);
  }
  // Rows skipped as all-zero here (norm below zero_row_tol) stay zero: equilibration must not
  // bring them back.
  for (int i = 0; i < m_; ++i)
    if (row_norm_[i] == 0.0) core_C_.row(i).setZero();
  col_scale_.setOnes(nc);
  row_scale_.setOnes(m_);
  obj_scale_ = 1.0;
  if (settings_.equilibrate && matrices_out_of_band()) equilibrate(core_G_, core_C_, col_scale_, row_scale_, obj_scale_);
  Solver*& inner = inner_.solver;
  if (!inner) {
    inner = new Solver;
    inner->allow_transform_ = false;
  }
  if (inner->n() != nc || inner->m() != m_) inner->setup(nc, m_, settings_);
  else inner->update_settings(settings_);
  core_a_.resize(nc);
  core_xl_.resize(nc);
  core_xu_.resize(nc);
  core_l_.resize(m_);
  core_u_.resize(m_);
  core_warm_.reserve(static_cast<std::size_t>(nc + m_));
  return inner->factorize(core_G_, core_C_) == Status::NotSolved;
}

// A solve on the transformed path (see factorize_transformed); st is Infeasible when an all-zero
// row already decided it.
Status Solver::solve_transformed(Status st, const std::vector<ActiveConstraint>* warm) {
  q_ = 0;
  iterations_ = 0;
  x_.setZero();
  const int nc = static_cast<int>(core_var_.size());
  if (st == Status::Optimal) {
    // Separable variables: x_j = clamp(−a_j/G_jj, xl_j, xu_j); the gradient there is the multiplier
    // of the bound that holds it.
    for (int j = 0; j < n_; ++j) {
      if (core_index_[j] >= 0) continue;
      const double g = g_diag_[j], lo = xl_[j], hi = xu_[j];
      const double xj = (lo == hi ? lo : std::min(std::max(-a_[j] / g, lo), hi)) + 0.0;  // (+0.0: no −0)
      x_[j] = xj;
      const double z = g * xj + a_[j];
      if (lo == hi) place_active(q_++, m_ + j, 1, true, z);
      else if (xj == lo && z > 0) place_active(q_++, m_ + j, 1, false, z);
      else if (xj == hi && z < 0) place_active(q_++, m_ + j, -1, false, -z);
    }
  }
  if (st == Status::Optimal && nc > 0) {
    // Scaling by powers of two as exponent shifts (ldexp), so that only a result outside the
    // double range, not an intermediate product of scales, can overflow or underflow.
    const int e_sigma = std::ilogb(obj_scale_);
    bool representable = true;  // exact unless a value leaves the double range, which would change the problem
    for (int c = 0; c < nc; ++c) {
      const int j = core_var_[c];
      const int e_d = std::ilogb(col_scale_[c]);
      core_a_[c] = std::ldexp(a_[j], e_sigma + e_d);
      core_xl_[c] = std::ldexp(xl_[j], -e_d);
      core_xu_[c] = std::ldexp(xu_[j], -e_d);
      representable &= std::isfinite(core_a_[c]) && (std::isfinite(core_xl_[c]) || !std::isfinite(xl_[j])) &&
                       (std::isfinite(core_xu_[c]) || !std::isfinite(xu_[j]));
    }
    for (int i = 0; i < m_; ++i) {
      const int e_e = std::ilogb(row_scale_[i]);
      core_l_[i] = std::ldexp(l_[i], e_e);
      core_u_[i] = std::ldexp(u_[i], e_e);
      representable &= (std::isfinite(core_l_[i]) || !std::isfinite(l_[i])) && (std::isfinite(core_u_[i]) || !std::isfinite(u_[i]));
    }
    if (!representable) {
      st = Status::NumericalFailure;
    } else {
      const std::vector<ActiveConstraint>* core_warm = nullptr;
      if (warm) {
        core_warm_.clear();
        for (const ActiveConstraint& c : *warm) {
          if (c.kind == ActiveConstraint::Kind::Row) {
            core_warm_.push_back(c);
            continue;
          }
          if (c.index < 0 || c.index >= n_) fail("warm start: constraint index " + std::to_string(c.index) + " out of range");
          if (core_index_[c.index] >= 0) core_warm_.push_back({c.kind, c.side, core_index_[c.index], c.multiplier});
        }
        core_warm = &core_warm_;
      }
      Solver& inner = *inner_.solver;
      st = inner.solve(core_a_, core_l_, core_u_, core_xl_, core_xu_, core_warm);
      iterations_ = inner.info().iterations;
      for (int c = 0; c < nc; ++c) x_[core_var_[c]] = std::ldexp(inner.x()[c], std::ilogb(col_scale_[c]));
      for (const ActiveConstraint& c : inner.active_set()) {
        const bool row = c.kind == ActiveConstraint::Kind::Row;
        const int id = row ? c.index : m_ + core_var_[c.index];
        // y = E ỹ / σ, z = z̃ / (σ D)
        const int e = row ? std::ilogb(row_scale_[c.index]) - e_sigma : -e_sigma - std::ilogb(col_scale_[c.index]);
        const double mult = std::ldexp(c.multiplier, e);
        if (c.side == ActiveConstraint::Side::Equal) place_active(q_++, id, 1, true, mult);
        else place_active(q_++, id, c.side == ActiveConstraint::Side::Lower ? 1 : -1, false, mult);
      }
    }
  }
  if (!all_finite(x_.data(), n_)) {
    x_.setZero();
    q_ = 0;
    st = Status::NumericalFailure;
  }
  // The check in the caller's units, on the caller's data: the inner solver's own check was in the
  // equilibrated units.
  const bool confirmed = kkt_check(a_);
  if (st == Status::Optimal && !confirmed) st = Status::NumericalFailure;
  return st;
}

// ---------------------------------------------------------------------------------------------
// Constraint helpers

double Solver::normal_dot(int id, int sign, const Eigen::VectorXd& v) const {
  const double dot = id < m_ ? Ct_.col(id).head(n_).dot(v) : v[id - m_];
  return sign > 0 ? dot : -dot;
}

// Cx from the packed tiles: of all row blocks, or only of those whose cx_live_ flag is set (Live)
// or clear (Dead). At n = 72, m = 92 the dense product reads 53 KB from the L2 cache, which bounds
// its speed; the controller family's C has half of its tiles zero (friction rows touch the forces
// only, the feet rows the base and a leg), so this reads half as much and takes about half the
// time (docs/benchmarks.md). Four accumulators per block of rows break the FMA dependency chain.
void Solver::compute_Cx(CxBlocks which) {
  const double* val = tile_val_.data();
  const int* col = tile_col_.data();
  const double* x = x_.data();
  for (int b = 0; b < row_blocks(); ++b) {
    if (which != CxBlocks::All && (cx_live_[b] != 0) != (which == CxBlocks::Live)) continue;
    Tile a0 = Tile::Zero(), a1 = Tile::Zero(), a2 = Tile::Zero(), a3 = Tile::Zero();
    int t = tile_start_[b];
    const int end = tile_start_[b + 1];
    for (; t + 4 <= end; t += 4) {
      a0 += Eigen::Map<const Tile>(val + kTile * t) * x[col[t]];
      a1 += Eigen::Map<const Tile>(val + kTile * (t + 1)) * x[col[t + 1]];
      a2 += Eigen::Map<const Tile>(val + kTile * (t + 2)) * x[col[t + 2]];
      a3 += Eigen::Map<const Tile>(val + kTile * (t + 3)) * x[col[t + 3]];
    }
    for (; t < end; ++t) a0 += Eigen::Map<const Tile>(val + kTile * t) * x[col[t]];
    const Tile sum = (a0 + a1) + (a2 + a3);
    const int r0 = kTile * b, h = std::min(kTile, m_ - r0);
    if (h == kTile) Cx_.segment<kTile>(r0) = sum;
    else Cx_.segment(r0, h) = sum.head(h);
  }
}

double Solver::rhs(int id, int sign, bool eq) const {
  const double lo = lower(id), hi = upper(id);
  if (eq) return sign > 0 ? lo : -lo;
  return sign > 0 ? lo : -hi;
}

void Solver::compute_d(int id, int sign) {
  if (id < m_) {
    jt_times(Ct_.col(id).data(), d_.data());
  } else {
    d_ = J_.row(id - m_).transpose();  // Jᵀe_j is row j of J: O(n)
  }
  if (sign < 0) d_ = -d_;
}

// out = Jᵀv by four interleaved dots (no set-up cost of Eigen's product at these sizes).
void Solver::jt_times(const double* v, double* out) const {
  dots_tail(v, J_.data(), J_.outerStride(), 0, n_, 0, n_, out);
}

void Solver::reset_state() {
  j_is_j0_pending_ = true;  // copied on first use, unless a block add writes all of J first
  for (int k = 0; k < q_; ++k) active_pos_[act_id_[k]] = -1;
  q_ = 0;
  changes_since_reset_ = 0;
  state_valid_ = true;
}

void Solver::materialize_J() {
  if (!j_is_j0_pending_) return;
  J_.topRows(n_) = J0_.topLeftCorner(n_, n_);
  j_is_j0_pending_ = false;
}

// Column q of R⁻¹ for a new last column [d₁; α] of R: [−R⁻¹d₁/α; 1/α]. With r_valid, r_ already
// holds R⁻¹d₁ (the dual step computed it). The rest of column q is cleared, whatever was stored
// there before: every column is then zero below its diagonal from its creation on, and drops keep
// it so (drop_constraint), so the leading block is exactly upper triangular.
void Solver::extend_inverse(int q, bool r_valid) {
  if (!r_valid) upper_times(Ri_, q, R_.col(q).data(), r_.data());
  const double inv = 1.0 / R_(q, q);
  Ri_.col(q).head(q) = -inv * r_.head(q);
  Ri_(q, q) = inv;
  Ri_.col(q).tail(n_ - q - 1).setZero();
}

// The Householder reflection H = I − βvvᵀ with H d₂ = α e₁: v (in tmp_) = d₂ − αe₁ and
// α = −sign(d₂[0])‖d₂‖; with nq = 1 there is nothing to reflect (β = 0, α = d₂[0]).
void Solver::reflector(int nq, double d2n, double& alpha, double& beta) {
  const auto d2 = d_.tail(nq);
  if (nq == 1) {
    alpha = d2[0];
    beta = 0.0;
    return;
  }
  alpha = d2[0] >= 0 ? -d2n : d2n;
  beta = 1.0 / (d2n * (d2n + std::abs(d2[0])));
  auto v = tmp_.head(nq);
  v = d2;
  v[0] -= alpha;
}

// d_ must hold Jᵀn for this constraint. Returns false (and changes nothing) when n depends
// linearly on the active normals.
bool Solver::add_constraint(int id, int sign, bool eq, double multiplier) {
  const int q = q_, nq = n_ - q;
  if (nq <= 0) return false;
  const double d2n = d_.tail(nq).norm();
  if (!(d2n > settings_.dependency_tol * std::max(1.0, d_.norm()))) return false;
  double alpha, beta;
  reflector(nq, d2n, alpha, beta);
  if (beta != 0.0) {
    auto J2 = J_.topRows(n_).rightCols(nq);
    const auto v = tmp_.head(nq);
    w_.noalias() = J2 * v;
    J2.noalias() -= (beta * w_) * v.transpose();
  }
  record_added(id, sign, eq, multiplier, alpha, false);
  return true;
}

// Constraint id (side sign, an equality or not) at position pos of the active set.
void Solver::place_active(int pos, int id, int sign, bool eq, double multiplier) {
  act_id_[pos] = id;
  act_sign_[pos] = static_cast<signed char>(sign);
  act_eq_[pos] = eq ? 1 : 0;
  mult_[pos] = multiplier;
  active_pos_[id] = pos;
}

// Bookkeeping of an add whose reflection has been applied to J: R's new column [d₁; α], R⁻¹'s
// (r_valid: r_ holds R⁻¹d₁), the active-set arrays.
void Solver::record_added(int id, int sign, bool eq, double multiplier, double alpha, bool r_valid) {
  const int q = q_;
  R_.col(q).head(q) = d_.head(q);
  R_(q, q) = alpha;
  extend_inverse(q, r_valid);
  place_active(q, id, sign, eq, multiplier);
  elig_[id] = 0.0;
  ++q_;
  ++changes_since_reset_;
}

// A full dual step that ends with the new constraint added, in one pass over J₂ = J[:, q:] by
// blocks of rows: the primal direction z = J₂d₂, x += t·z, and the reflection
// J₂ −= β(z − αJ₂e₁)vᵀ (J₂v = z − αJ₂e₁), which needs only the rows of z in the same block. J₂ is
// read once instead of three times (two products and the rank-1 update).
void Solver::step_and_reflect(int q, double t, double alpha, double beta) {
  const int nq = n_ - q;
  const double* d2 = d_.data() + q;
  const double* v = tmp_.data();
  // 24 rows (three AVX-512 registers) per block: enough independent sums to hide the FMA latency
  // of the z accumulation, few enough to stay in registers; the rows left over by blocks of 8,
  // then one by one (n not a multiple of 8), so that every n stays on fixed-size code.
  int i0 = step_rows<24>(J_, n_, q, nq, d2, v, t, alpha, beta, x_.data(), 0);
  i0 = step_rows<8>(J_, n_, q, nq, d2, v, t, alpha, beta, x_.data(), i0);
  step_rows<1>(J_, n_, q, nq, d2, v, t, alpha, beta, x_.data(), i0);
}

// With rotate_d, the rotations are applied to d_ too, which keeps d_ = Jᵀn valid for the new J.
void Solver::drop_constraint(int k, bool rotate_d) {
  const int q = q_;
  active_pos_[act_id_[k]] = -1;
  // (Drops before the dual loop, in the warm phase, write values that its start overwrites.)
  elig_[act_id_[k]] = (reduced_valid_ ? pick_reduced_ : pick_scale_)[act_id_[k]];
  if (act_id_[k] < m_) cx_live_[act_id_[k] / kTile] = 1;
  for (int j = k; j + 1 < q; ++j) {
    R_.col(j).head(j + 2) = R_.col(j + 1).head(j + 2);
    act_id_[j] = act_id_[j + 1];
    act_sign_[j] = act_sign_[j + 1];
    act_eq_[j] = act_eq_[j + 1];
    mult_[j] = mult_[j + 1];
    active_pos_[act_id_[j]] = j;
  }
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
    double* __restrict j0 = J_.col(j).data();
    double* __restrict j1 = J_.col(j + 1).data();
    for (int i = 0; i < n_; ++i) {
      const double v0 = j0[i], v1 = j1[i];
      j0[i] = c * v0 + s * v1;
      j1[i] = -s * v0 + c * v1;
    }
    // The same rotation on R⁻¹'s column pair: (GR)⁻¹ = R⁻¹Gᵀ. Rows past j+1 are zero in both.
    double* __restrict t0 = Ri_.col(j).data();
    double* __restrict t1 = Ri_.col(j + 1).data();
    for (int i = 0; i <= j + 1; ++i) {
      const double v0 = t0[i], v1 = t1[i];
      t0[i] = c * v0 + s * v1;
      t1[i] = -s * v0 + c * v1;
    }
  }
  // R⁻¹(rotations)ᵀ is the inverse of the rotated q columns; the inverse of the q−1 kept ones is
  // that matrix without row k (the dropped column's row) and without its last column.
  for (int col = k; col < q; ++col) {
    double* __restrict t = Ri_.col(col).data();
    for (int i = k; i + 1 < q; ++i) t[i] = t[i + 1];
    t[q - 1] = 0.0;
  }
  Ri_.col(q - 1).head(q).setZero();
  R_.col(q - 1).head(q).setZero();
  --q_;
  ++changes_since_reset_;
}

// out = J0ᵀM and out = J0·M with J0 = [U 0; 0 D] (U upper triangular of size dense_, D diagonal),
// by panel products on the padded blocks of the factorization (J0_ and Linv_ = J0ᵀ's block): their
// pad rows come out as the identity's and are then overwritten by D's rows.
// When the padded block does not fit in n rows, the product runs over the k rows themselves (the
// panel's tail serves the rows past the last whole block).
void Solver::j0t_times(const Eigen::Ref<const Eigen::MatrixXd>& M, Eigen::Ref<Eigen::MatrixXd> out) const {
  const int k = dense_, rest = n_ - dense_, kp = cholesky_padded(k) <= n_ ? cholesky_padded(k) : k;
  if (k > 0 && kp <= kMaxPanelRows) {
    panel_product(kp, kp, static_cast<int>(M.cols()), Linv_.data(), Linv_.outerStride(),
                  {M.data(), 1, M.outerStride()}, KRange::All, 1.0, nullptr, 0, out.data(), out.outerStride());
  } else if (k > 0) {
    out.topRows(k).noalias() = J0_.topLeftCorner(k, k).transpose() * M.topRows(k);
  }
  if (rest > 0) out.bottomRows(rest) = J0_.diagonal().segment(k, rest).asDiagonal() * M.bottomRows(rest);
}

void Solver::j0_times(const Eigen::Ref<const Eigen::MatrixXd>& M, Eigen::Ref<Eigen::MatrixXd> out) const {
  const int k = dense_, rest = n_ - dense_, kp = cholesky_padded(k) <= n_ ? cholesky_padded(k) : k;
  if (k > 0 && kp <= kMaxPanelRows) {
    // M = V (Householder vectors): column c has entries in rows j ≥ c only.
    panel_product(kp, kp, static_cast<int>(M.cols()), J0_.data(), J0_.outerStride(),
                  {M.data(), 1, M.outerStride()}, KRange::From, 1.0, nullptr, 0, out.data(), out.outerStride());
  } else if (k > 0) {
    out.topRows(k).noalias() = J0_.topLeftCorner(k, k) * M.topRows(k);
  }
  if (rest > 0) out.bottomRows(rest) = J0_.diagonal().segment(k, rest).asDiagonal() * M.bottomRows(rest);
}

// Adds cand_[0..k) to an empty active set (J = L⁻ᵀ): B = J0ᵀN in one product, Householder QR of B
// (skipping columns that depend on the previous ones), then J = J0·Q with Q = I − V T Vᵀ in the
// compact WY form, so that the O(n²k) work runs as matrix–matrix products. Returns how many were
// added. The result equals k sequential add_constraint calls.
int Solver::add_block(int k) {
  const int n = n_;
  for (int c = 0; c < k; ++c) {
    const int id = cand_[c];
    const double sign = target_[id] == kEq ? 1.0 : target_[id];
    if (id < m_) Nb_.col(c).head(n_) = sign * Ct_.col(id).head(n_);
    else {
      Nb_.col(c).setZero();
      Nb_(id - m_, c) = sign;
    }
  }
  j0t_times(Nb_.topRows(n_).leftCols(k), Bb_.topRows(n_).leftCols(k));
  int p = 0;
  for (int c = 0; c < k && p < n; ++c) {
    const int id = cand_[c];
    const int nq = n - p;
    // v = [0; x] with x = Bb(p:n, c), the part to reflect (written at V_'s column p, which the next
    // column reuses when this one is skipped). Raw loops and chunks: at these lengths the set-up
    // of Eigen's dynamic-size operations cost more than their arithmetic.
    const double* bc = Bb_.col(c).data();
    double* v = V_.col(p).data();
    double head2 = 0.0;
    for (int i = 0; i < p; ++i) head2 += bc[i] * bc[i], v[i] = 0.0;
    for (int i = p; i < n; ++i) v[i] = bc[i];
    const double xn2 = dot_tail(v, v, p, n), x0 = v[p];
    const double xn = std::sqrt(xn2);
    if (!(xn > settings_.dependency_tol * std::max(1.0, std::sqrt(xn2 + head2)))) continue;
    double alpha = x0, beta = 0.0;
    if (nq > 1) {
      alpha = x0 >= 0 ? -xn : xn;
      beta = 1.0 / (xn * (xn + std::abs(x0)));
      v[p] -= alpha;
      // The reflection on the remaining columns, column by column over whole 8-row chunks (v is
      // zero above row p, so the chunk that straddles p changes nothing above it).
      const int rest = k - c - 1;
      dots_tail(v, Bb_.data(), Bb_.outerStride(), c + 1, rest, p, n, rowbuf_.data());
      for (int j = 0; j < rest; ++j) axpy_tail(-beta * rowbuf_[j], v, Bb_.col(c + 1 + j).data(), p, n);
    } else {
      v[p] = 0.0;
    }
    // Column p of T (compact WY, Q = I − V T Vᵀ), by the recurrence of LAPACK's dlarft:
    // T(0:p, p) = −β T(0:p, 0:p) Vᵀv_p, T(p, p) = β. v_p is zero above row p, so the products
    // Vᵀv_p run over rows ≥ p only.
    // T's columns are zero below their diagonal, so whole chunks past it add nothing.
    double* tp = T_.col(p).data();
    Eigen::Map<Eigen::VectorXd>(tp, p).setZero();
    dots_tail(v, V_.data(), V_.outerStride(), 0, p, p, n, rowbuf_.data());
    for (int j = 0; j < p; ++j) axpy_head(-beta * rowbuf_[j], T_.col(j).data(), tp, j + 1, p);
    T_(p, p) = beta;
    R_.col(p).head(p) = Bb_.col(c).head(p);
    R_(p, p) = alpha;
    place_active(p, id, target_[id] == kEq ? 1 : target_[id], target_[id] == kEq, 0.0);
    ++p;
  }
  if (p == 0) return 0;
  for (int c = 0; c < p; ++c) extend_inverse(c, false);
  // Q = H₀H₁…H_{p−1} = I − V T Vᵀ, so J = J0 Q = J0 − (J0 V T) Vᵀ: two panel products and
  // one with the small triangular T (a skipped reflector has β = 0, v = 0: a zero column of T).
  j0_times(V_.topRows(n_).leftCols(p), Nb_.topRows(n_).leftCols(p));
  if (n <= kMaxPanelRows) {
    // Bb = (J0 V) T, then J = J0 − Bb Vᵀ; Vᵀ's column c has entries in rows k ≤ c only.
    panel_product(n, p, p, Nb_.data(), Nb_.outerStride(), {T_.data(), 1, T_.outerStride()}, KRange::UpTo, 1.0,
                  nullptr, 0, Bb_.data(), Bb_.outerStride());
    panel_product(n, p, n, Bb_.data(), Bb_.outerStride(), {V_.data(), V_.outerStride(), 1}, KRange::UpTo, -1.0,
                  J0_.data(), J0_.outerStride(), J_.data(), J_.outerStride());
  } else {
    // T's strict lower triangle is zero (only columns' heads are ever written).
    Bb_.topRows(n).leftCols(p).noalias() = Nb_.topRows(n).leftCols(p) * T_.topLeftCorner(p, p);
    J_.topRows(n) = J0_.topLeftCorner(n, n);
    J_.topRows(n).noalias() -= Bb_.topRows(n).leftCols(p) * V_.topRows(n).leftCols(p).transpose();
  }
  j_is_j0_pending_ = false;
  q_ = p;
  changes_since_reset_ += p;
  return p;
}

// ---------------------------------------------------------------------------------------------
// Solve

void Solver::solve_on_active_set(const Eigen::VectorXd& a_in) {
  materialize_J();
  const int q = q_, nq = n_ - q;
  // In a second look (exact_bounds_), a_j of every active bound j is left out and added to that
  // bound's multiplier afterwards: the same solution in exact arithmetic (e_j is the bound's normal),
  // but J₂'s row j and the combinations behind the other multipliers are ε-small instead of 0 once
  // computed, which matters when |a_j| dwarfs the rest of a (a linear term of 1e308 on a variable
  // held at its bound otherwise swamps every other x_i and multiplier).
  const Eigen::VectorXd* ap = &a_in;
  if (exact_bounds_) {
    r_ = a_in;
    for (int k = 0; k < q; ++k)
      if (act_id_[k] >= m_) r_[act_id_[k] - m_] = 0.0;
    ap = &r_;
  }
  const Eigen::VectorXd& a = *ap;
  for (int k = 0; k < q; ++k) bA_[k] = rhs(act_id_[k], act_sign_[k], act_eq_[k] != 0);
  jt_times(a.data(), w_.data());
  // Products with the maintained R⁻¹ instead of substitutions (whose sequential chains cost more).
  // In proximal mode, whose outer loop needs x to settle to proximal_tol, y₁ (hence x) gets one step
  // of iterative refinement against R, which restores the accuracy of a substitution. R's strict
  // lower triangle is exactly zero (see drop_constraint), so plain products apply.
  const auto Ri = Ri_.topLeftCorner(q, q);
  y_.head(q).noalias() = Ri.transpose() * bA_.head(q);
  if (eps_factorized_ > 0) {
    rowbuf_.head(q) = bA_.head(q);
    rowbuf_.head(q).noalias() -= R_.topLeftCorner(q, q).transpose() * y_.head(q);
    y_.head(q).noalias() += Ri.transpose() * rowbuf_.head(q);
  }
  y_.tail(nq) = -w_.tail(nq);
  if (n_ <= kMaxPanelRows)  // x = J y, register-blocked (no set-up cost)
    panel_product(n_, n_, 1, J_.data(), J_.outerStride(), {y_.data(), 1, 0}, KRange::All, 1.0, nullptr, 0, x_.data(),
                  n_);
  else
    x_.noalias() = J_.topRows(n_) * y_;
  tmp_.head(q) = y_.head(q) + w_.head(q);
  upper_times(Ri_, q, tmp_.data(), mult_.data());
  if (exact_bounds_) {
    masked_scale_ = q > 0 ? mult_.head(q).cwiseAbs().maxCoeff() : 0.0;
    for (int k = 0; k < q; ++k) {
      const int id = act_id_[k];
      if (id < m_) continue;
      x_[id - m_] = act_sign_[k] * bA_[k];  // exactly on its bound
      mult_[k] += act_sign_[k] * a_in[id - m_];
    }
  }
}

void Solver::mark_targets(Start start, const std::vector<ActiveConstraint>* warm) {
  ignored_marks_ = false;
  // Equalities and fixed variables are always wanted; all-zero rows never.
  // (Branch-free, so that the loops vectorize.)
  for (int i = 0; i < m_; ++i)
    target_[i] = static_cast<signed char>(kEq * row_is_equality(i));
  for (int j = 0; j < n_; ++j) target_[m_ + j] = static_cast<signed char>(kEq * var_is_fixed(j));
  auto want = [&](int id, int sign) {
    if (target_[id] == kEq) return;
    if (id < m_ && row_norm_[id] == 0) return;
    const double lo = lower(id), hi = upper(id);
    if ((sign > 0 && std::isfinite(lo)) || (sign < 0 && std::isfinite(hi))) target_[id] = static_cast<signed char>(sign);
  };
  if (start == Start::FromList) {
    for (const ActiveConstraint& c : *warm) {
      const bool row = c.kind == ActiveConstraint::Kind::Row;
      if (c.index < 0 || c.index >= (row ? m_ : n_)) fail("warm start: constraint index " + std::to_string(c.index) + " out of range");
      if (c.side == ActiveConstraint::Side::Equal) continue;  // equalities follow l == u, not the list
      want(row ? c.index : m_ + c.index, c.side == ActiveConstraint::Side::Lower ? 1 : -1);
    }
  } else if (start == Start::FromState) {
    for (int k = 0; k < q_; ++k)
      if (!act_eq_[k]) want(act_id_[k], act_sign_[k]);
  }
}

bool Solver::warm_list_is_state(const std::vector<ActiveConstraint>& warm) const {
  if (!state_valid_ || ignored_marks_ || drift_reset_due() || static_cast<int>(warm.size()) != q_)
    return false;
  using Side = ActiveConstraint::Side;
  int eq_active = 0;
  for (int k = 0; k < q_; ++k) {
    const ActiveConstraint& c = warm[k];
    const int id = act_id_[k];
    const bool row = id < m_;
    if ((c.kind == ActiveConstraint::Kind::Row) != row || c.index != (row ? id : id - m_)) return false;
    const double lo = lower(id), hi = upper(id);
    if (act_eq_[k]) {
      if (c.side != Side::Equal || lo != hi) return false;
      ++eq_active;
    } else {
      const bool lower = act_sign_[k] > 0;
      if (c.side != (lower ? Side::Lower : Side::Upper) || lo == hi || !std::isfinite(lower ? lo : hi)) return false;
    }
  }
  // No equality or fixed variable may have appeared elsewhere (branch-free counts).
  int eq_total = 0;
  for (int i = 0; i < m_; ++i) eq_total += row_is_equality(i);
  for (int j = 0; j < n_; ++j) eq_total += var_is_fixed(j);
  return eq_total == eq_active;
}

bool Solver::warm_phase(const Eigen::VectorXd& a, bool change_set) {
  if (change_set && !change_active_set()) return false;
  return restore_dual_feasibility(a);
}

// What was derived from G and C goes: the selection scales (computed again when a solve needs
// them, see dual_loop) and the kept equality block.
void Solver::matrices_changed() {
  scales_valid_ = reduced_valid_ = false;
  eq_blocks_ = 0;
  eq_cached_ = false;
}

// The state a cold start's equality block left (J, R, R⁻¹, the active set, the selection scales),
// for the cold solves that follow under the same factorization.
void Solver::save_eq_block(int next, int added) {
  const int p = added;
  eq_next_ = next;
  eq_added_ = p;
  eq_dependency_tol_ = settings_.dependency_tol;  // (settings() may change between solves)
  std::copy(cand_.begin(), cand_.begin() + next, eq_ids_.begin());
  eq_J_ = J_;
  for (int c = 0; c < p; ++c) {
    eq_R_.col(c).head(c + 1) = R_.col(c).head(c + 1);
    eq_act_[c] = act_id_[c];
  }
  eq_Ri_.leftCols(p) = Ri_.leftCols(p);
  eq_pick_ = pick_reduced_;
  eq_cached_ = true;
}

bool Solver::eq_cache_valid(int next) const {
  return eq_cached_ && next == eq_next_ && settings_.dependency_tol == eq_dependency_tol_ &&
         std::equal(cand_.begin(), cand_.begin() + next, eq_ids_.begin());
}

// What add_block(next) writes for the cached equalities, copied: the same J, R, R⁻¹ and active set.
int Solver::restore_eq_block() {
  const int p = eq_added_;
  J_ = eq_J_;
  for (int c = 0; c < p; ++c) {
    R_.col(c).head(c + 1) = eq_R_.col(c).head(c + 1);
    place_active(c, eq_act_[c], 1, true, 0.0);
  }
  Ri_.leftCols(p) = eq_Ri_.leftCols(p);
  pick_reduced_ = eq_pick_;
  j_is_j0_pending_ = false;
  q_ = p;
  changes_since_reset_ += p;
  return p;
}

bool Solver::change_active_set() {
  // Keep what matches the target, drop the rest (from the end: cheapest), add what is missing.
  for (int k = q_ - 1; k >= 0; --k) {
    const int id = act_id_[k];
    const bool keep = act_eq_[k] ? target_[id] == kEq : target_[id] == act_sign_[k];
    if (!keep) {
      if (iterations_ >= settings_.max_iterations) return false;
      drop_constraint(k, false);
      ++iterations_;
    }
  }
  // The constraints to add, equalities first (they are never dropped).
  // One pass: equalities from the front of cand_, the others from its back, then moved behind.
  int count = 0, others = 0;
  const int total = m_ + n_;
  for (int id = 0; id < total; ++id) {
    const signed char t = target_[id];
    if (t == 0 || active_pos_[id] >= 0) continue;
    if (t == kEq) cand_[count++] = id;
    else cand_[total - 1 - others++] = id;
  }
  // The others sit in cand_[total − others, total) in descending id order: reverse, then move them
  // down behind the equalities (the ranges may overlap; std::copy allows a destination before them).
  const auto first_other = cand_.begin() + (total - others);
  std::reverse(first_other, cand_.end());
  if (count != total - others) std::copy(first_other, cand_.end(), cand_.begin() + count);
  count += others;
  int next = 0;
  if (q_ == 0 && count > 1) {
    // From L⁻ᵀ: all at once with blocked Householder (GEMM speed) instead of one rank-1 at a time.
    next = std::min({count, n_, settings_.max_iterations - iterations_});
    if (next > 1) {
      // A block of equalities only (a cold start's) depends on G, C and which constraints are
      // equalities only: under frozen matrices the next cold solves reuse its result (save_eq_block).
      const bool eq_only = others == 0;
      int added;
      if (eq_only && eq_cache_valid(next)) {
        added = restore_eq_block();
      } else {
        added = add_block(next);
        if (added > 0) reduced_selection_scales();
        // Kept from the second such block under a factorization on: a cold solve after every
        // factorize (the cold benchmark) never pays for the copy. A block that added nothing left
        // J as it was (J0 pending), which a copy would not reproduce: such ones are not kept.
        if (eq_only && added > 0 && ++eq_blocks_ >= 2) save_eq_block(next, added);
      }
      iterations_ += added;
      if (added > 0) reduced_valid_ = true;
    } else {
      next = 0;
    }
  }
  materialize_J();
  for (; next < count; ++next) {
    const int id = cand_[next];
    const signed char t = target_[id];
    if (iterations_ >= settings_.max_iterations) return false;
    const int sign = t == kEq ? 1 : t;
    compute_d(id, sign);
    // A dependent one is skipped; the dual loop revisits it if it turns out violated.
    if (add_constraint(id, sign, t == kEq, 0.0)) ++iterations_;
  }
  return true;
}

bool Solver::restore_dual_feasibility(const Eigen::VectorXd& a) {
  // Drop the inequality with the most negative multiplier until none is left.
  for (;;) {
    solve_on_active_set(a);
    int worst = -1;
    double most = 0;
    double scale = 1.0;
    for (int k = 0; k < q_; ++k) scale = std::max(scale, std::abs(mult_[k]));
    // (In a second look, against the multipliers before the active bounds' a_j came back: those
    // can dwarf the others, whose signs they must not blur.)
    if (exact_bounds_) scale = std::max(1.0, masked_scale_);
    for (int k = 0; k < q_; ++k) {
      if (act_eq_[k]) continue;
      if (mult_[k] < most) {
        most = mult_[k];
        worst = k;
      }
    }
    if (worst < 0 || most > -1e-14 * scale) break;
    if (iterations_ >= settings_.max_iterations) return false;
    drop_constraint(worst, false);
    ++iterations_;
  }
  for (int k = 0; k < q_; ++k)
    if (!act_eq_[k]) mult_[k] = std::max(mult_[k], 0.0);
  return true;
}

Status Solver::dual_loop() {
  const double tol = settings_.feasibility_tol;
  // The metric of the last block add under this factorization, else diag(G)'s (computed once).
  if (!reduced_valid_ && !scales_valid_) {
    selection_scales();
    scales_valid_ = true;
  }
  const Eigen::VectorXd& pick = reduced_valid_ ? pick_reduced_ : pick_scale_;
  for (int id = 0; id < m_ + n_; ++id)  // branch-free, so that it vectorizes
    elig_[id] = pick[id] * static_cast<double>((active_pos_[id] < 0) & (target_[id] != kIgnored));
  // The first Cx is whole (a warm solve often stops right there). Once a constraint is to be added,
  // the loop computes Cx only for the blocks of rows that hold an eligible one (a drop revives its
  // block); the others (e.g. the equality rows, always active) get theirs in finish, once.
  cx_partial_ = false;
  strict_dependent_ = false;
  for (;;) {
    // Step 1: among the violated constraints (beyond tol·‖row‖), the farthest in the diag(G) metric:
    // score = eligible scale · (violation − tolerance)⁺, vectorized (elig_ is 0 for active or
    // skipped constraints; max(·, 0) keeps an infinite bound from meeting a zero scale).
    compute_Cx(cx_partial_ ? CxBlocks::Live : CxBlocks::All);
    score_.head(m_).array() =
        elig_.head(m_).array() *
        ((l_ - Cx_).array().max(Cx_.array() - u_.array()) - tol * row_norm_.array()).max(0.0);
    score_.tail(n_).array() =
        elig_.tail(n_).array() * ((xl_ - x_).array().max(x_.array() - xu_.array()) - tol).max(0.0);
    // The maximum by a vectorized reduction, then its first position (maxCoeff(&index) is scalar).
    const double best = score_.maxCoeff();
    int p = -1, psign = 0;
    if (best > 0) {
      p = 0;
      while (score_[p] != best) ++p;
      psign = p < m_ ? (l_[p] - Cx_[p] > Cx_[p] - u_[p] ? 1 : -1) : (xl_[p - m_] - x_[p - m_] > x_[p - m_] - xu_[p - m_] ? 1 : -1);
    }
    if (p < 0) {
      // The skip's threshold (dependent_residual_tol, for degenerate problems) is far above the
      // violations that count: a skipped inequality may still be violated here, e.g. at a vertex
      // that a violation of 5e-8 should have moved off. Such ones get a second chance, once. (Not
      // in proximal mode: on the degenerate PSD Maros–Meszaros problems the second pass's dual
      // steps ended in a wrong infeasible for QFORPLAN and the iteration cap for QBORE3D.)
      if (!strict_dependent_ && !settings_.proximal && ignored_marks_ && revive_skipped(pick, tol)) {
        strict_dependent_ = true;
        continue;
      }
      return Status::Optimal;
    }
    if (!cx_partial_) {
      // (Fixed-size maps for the whole blocks: a dynamic segment's set-up cost more than its maximum.)
      const int full = m_ / kTile;
      for (int b = 0; b < full; ++b) cx_live_[b] = Eigen::Map<const Tile>(elig_.data() + kTile * b).maxCoeff() > 0.0;
      if (full < row_blocks()) {
        double most = 0.0;
        for (int i = kTile * full; i < m_; ++i) most = std::max(most, elig_[i]);
        cx_live_[full] = most > 0.0;
      }
      cx_partial_ = true;
    }
    const bool peq = p < m_ ? l_[p] == u_[p] : xl_[p - m_] == xu_[p - m_];
    const double bp = rhs(p, psign, peq);
    double up = 0.0;  // multiplier of p while it is being added
    bool d_valid = false;
    // Step 2: move along the primal and dual directions until p is tight (full step) or an active
    // multiplier reaches zero (partial step: drop that constraint, recompute the directions).
    for (;;) {
      const int q = q_, nq = n_ - q;
      if (!d_valid) compute_d(p, psign);
      const double d2n = nq > 0 ? d_.tail(nq).norm() : 0.0;
      const bool dependent = !(d2n > settings_.dependency_tol * std::max(1.0, d_.norm()));
      // The slope of p's slack along z = J₂d₂: n_pᵀJ₂d₂ = ‖d₂‖², since J₂ᵀn_p = d₂.
      const double ztn = d2n * d2n;
      upper_times(Ri_, q, d_.data(), r_.data());
      // Ratio test, branch-free (whether r_j > 0 is unpredictable): the ratios of the inequalities
      // with r_j > 0, +∞ for the others, then the first position of their minimum.
      double* ratio = rowbuf_.data();
      for (int j = 0; j < q; ++j) {
        const double rj = r_[j], quotient = mult_[j] / rj;
        ratio[j] = (act_eq_[j] == 0) & (rj > 0) ? quotient : kInf;
      }
      const double t1 = q > 0 ? rowbuf_.head(q).minCoeff() : kInf;
      int k = -1;
      if (t1 < kInf) {
        k = 0;
        while (ratio[k] != t1) ++k;
      }
      const double sp = normal_dot(p, psign, x_) - bp;
      const double t2 = dependent ? kInf : std::max(0.0, -sp / ztn);
      // A constraint that depends on the active set and is violated only at rounding level
      // (relative to the size of the terms in its row) is redundant, e.g. a consistent dependent
      // equality: skip it for this run instead of taking dual steps of unbounded length. Once an
      // inequality skipped so turned out violated at the end (revive_skipped), inequalities are
      // skipped for rounding only.
      if (dependent && up == 0.0) {
        const double terms = std::max({1.0, std::abs(bp), (p < m_ ? row_norm_[p] : 1.0) * x_.lpNorm<Eigen::Infinity>()});
        const double rel = strict_dependent_ && !peq && t1 < kInf ? kRoundingResidual : settings_.dependent_residual_tol;
        if (std::abs(sp) <= rel * terms) {
          target_[p] = kIgnored;
          ignored_marks_ = true;
          elig_[p] = 0.0;
          break;
        }
      }
      if (t1 == kInf && t2 == kInf) {
        certificate_ok_ = infeasibility_certified(p, psign, peq);
        return Status::Infeasible;
      }
      if (iterations_ >= settings_.max_iterations) return Status::MaxIterations;
      const double t = std::min(t1, t2);
      if (!std::isfinite(t)) return Status::NumericalFailure;
      const bool full = !dependent && t2 <= t1;
      double alpha = 0.0;
      if (!dependent) {
        xprev_ = x_;
        if (full) {
          double beta;
          reflector(nq, d2n, alpha, beta);
          step_and_reflect(q, t, alpha, beta);
        } else {
          z_.noalias() = J_.topRows(n_).rightCols(nq) * d_.tail(nq);
          x_.noalias() += t * z_;
        }
        if (!all_finite(x_.data(), n_)) {  // (Eigen's allFinite is a scalar loop with a branch per entry)
          x_ = xprev_;  // J may be reflected already: the status invalidates the state
          return Status::NumericalFailure;
        }
      }
      mult_.head(q).noalias() -= t * r_.head(q);
      up += t;
      ++iterations_;
      if (full) {
        // d_ = Jᵀn_p and r_ = R⁻¹d₁ still hold for the R before the add.
        record_added(p, psign, peq, up, alpha, true);
        break;
      }
      drop_constraint(k, true);  // O(q) update of d instead of a new O(n²) product
      d_valid = true;
    }
  }
}

// Makes the skipped (kIgnored) inequalities that x violates beyond the tolerance eligible again.
bool Solver::revive_skipped(const Eigen::VectorXd& pick, double tol) {
  bool any = false;
  for (int id = 0; id < m_ + n_; ++id) {
    if (target_[id] != kIgnored) continue;
    const bool row = id < m_;
    const double lo = lower(id), hi = upper(id);
    if (lo == hi) continue;  // equalities keep the rounding threshold
    const double v = normal_dot(id, 1, x_);  // (Cx_ may skip this row's block)
    if (!(std::max(lo - v, v - hi) > tol * (row ? row_norm_[id] : 1.0))) continue;
    target_[id] = 0;
    elig_[id] = pick[id];
    if (row) cx_live_[id / kTile] = 1;
    any = true;
  }
  return any;
}

Status Solver::run(const Eigen::VectorXd& a, Start start, const std::vector<ActiveConstraint>* warm) {
  // A warm list that names exactly the stored state needs no targets and no changes.
  const bool same = start == Start::FromList && warm_list_is_state(*warm);
  if (!same) {
    // The targets are read from the stored active set (FromState) before any reset.
    mark_targets(start, warm);
    if (!state_valid_ || start == Start::Cold || drift_reset_due()) reset_state();
  }
  if (!warm_phase(a, !same)) {
    solve_on_active_set(a);
    for (int k = 0; k < q_; ++k)
      if (!act_eq_[k]) mult_[k] = std::max(mult_[k], 0.0);
    return Status::MaxIterations;
  }
  return dual_loop();
}

Status Solver::solve(const Eigen::Ref<const Eigen::VectorXd>& a, const Eigen::Ref<const Eigen::VectorXd>& l,
                     const Eigen::Ref<const Eigen::VectorXd>& u, const Eigen::Ref<const Eigen::VectorXd>& xl,
                     const Eigen::Ref<const Eigen::VectorXd>& xu, const std::vector<ActiveConstraint>* warm) {
  if (n_ == 0) fail("solve called before setup");
  if (!factorized_) fail("solve called before a successful factorize");
  check_vector(a, n_, "a", false);
  check_vector(l, m_, "l", true);
  check_vector(u, m_, "u", true);
  check_vector(xl, n_, "xl", true);
  check_vector(xu, n_, "xu", true);
  check_bounds(l, u, "l", "u", "row");
  check_bounds(xl, xu, "xl", "xu", "variable");
  const auto t0 = Clock::now();
  a_ = a;
  l_ = l;
  u_ = u;
  xl_ = xl;
  xu_ = xu;
  iterations_ = 0;

  Status st = Status::Optimal;
  certificate_ok_ = false;
  // An all-zero row constrains nothing unless its bounds exclude 0 (then 0ᵀx ≥ l > 0 is the certificate).
  for (int i = 0; i < m_; ++i)
    if (row_norm_[i] == 0 && (l_[i] > settings_.feasibility_tol || u_[i] < -settings_.feasibility_tol)) st = Status::Infeasible;
  if (st == Status::Infeasible) certificate_ok_ = true;
  if (transformed_) {
    finish(solve_transformed(st, warm));
    info_.solve_time_us = micros_since(t0);
    return info_.status;
  }

  if (st == Status::Optimal) {
    const Start first = warm ? Start::FromList : Start::Cold;
    // The ε of the factorization counts (settings may have changed since factorize).
    if (eps_factorized_ == 0.0) {
      st = run(a_, first, warm);
    } else {
      // Proximal point: x_{k+1} = argmin f(x) + ε/2‖x − x_k‖², i.e. G + εI (factorized) and a − εx_k.
      const double eps = eps_factorized_;
      xk_.setZero();
      st = Status::MaxIterations;
      const double a_scale = std::max(1.0, a_.lpNorm<Eigen::Infinity>());
      for (int outer = 0; outer < settings_.proximal_max_outer; ++outer) {
        a_eff_ = a_ - eps * xk_;
        const Status inner = run(a_eff_, outer == 0 ? first : Start::FromState, warm);
        if (inner != Status::Optimal) {
          st = inner;
          break;
        }
        const double step = (x_ - xk_).lpNorm<Eigen::Infinity>();
        xk_ = x_;
        // (G + εI)x_{k+1} + a − εx_k = Nλ, so G x_{k+1} + a − Nλ = −ε(x_{k+1} − x_k): ε·step is exactly
        // the stationarity residual of the original problem at (x_{k+1}, λ), whose other KKT conditions
        // the dual method meets. A small one means converged whether or not the active set changed
        // in this outer iteration: on degenerate PSD problems (Maros–Meszaros QSCTAP1, QSCSD1, QSTAIR)
        // constraints with zero multipliers keep entering while x no longer moves beyond rounding,
        // and waiting for an unchanged set cost more iterations (counts in docs/solver.md), or hit
        // the cap.
        // (Not after the first solve: its x carries the rounding of G + εI's conditioning, ~1/ε; DUALC2
        // then stopped there and came out as NumericalFailure, its objective 3e-4 off.)
        if (outer > 0 && (step <= settings_.proximal_tol * std::max(1.0, x_.lpNorm<Eigen::Infinity>()) ||
                          eps * step <= settings_.proximal_stationarity_tol * a_scale)) {
          st = Status::Optimal;
          break;
        }
      }
    }
  }
  finish(conclude(st, a_));
  info_.solve_time_us = micros_since(t0);
  return info_.status;
}

// What the dual loop's outcome is worth: an Optimal whose KKT residuals are not all small against
// the problem's own scale, or an Infeasible without a certificate that checks out, gets a second
// look (x and the multipliers solved again on the final active set in closed form, then the dual
// loop resumed from there: an iterate that went through huge values, e.g. from an unconstrained
// minimum at 1e150, carries their rounding until it is recomputed); if that does not confirm it
// either, the answer is NumericalFailure, with the residuals in Info.
Status Solver::conclude(Status st, const Eigen::VectorXd& a) {
  constexpr int kSecondLooks = 2;
  for (int look = 0;; ++look) {
    if (!all_finite(x_.data(), n_)) {
      x_.setZero();
      st = Status::NumericalFailure;
    }
    // An active bound holds exactly (the steps of the dual loop leave it off by rounding, which a
    // linear term of 1e308 on that variable would turn into an objective off by 1e292).
    for (int k = 0; k < q_; ++k)
      if (act_id_[k] >= m_) x_[act_id_[k] - m_] = act_sign_[k] * rhs(act_id_[k], act_sign_[k], act_eq_[k] != 0);
    const bool confirmed = kkt_check(a);
    if (st == Status::Optimal && confirmed) return st;
    if (st == Status::Infeasible && certificate_ok_) return st;
    if (st != Status::Optimal && st != Status::Infeasible) return st;
    if (look == kSecondLooks || eps_factorized_ > 0 || !state_valid_) return Status::NumericalFailure;
    exact_bounds_ = true;
    st = run(a, Start::FromState, nullptr);
    exact_bounds_ = false;
  }
}

void Solver::finish(Status st) {
  if (st == Status::NumericalFailure) state_valid_ = false;
  info_.status = st;
  info_.iterations = iterations_;
  info_.active_set_size = q_;
  active_out_.clear();
  for (int k = 0; k < q_; ++k) {
    const int id = act_id_[k];
    ActiveConstraint c;
    c.kind = id < m_ ? ActiveConstraint::Kind::Row : ActiveConstraint::Kind::Bound;
    c.index = id < m_ ? id : id - m_;
    if (act_eq_[k]) {
      c.side = ActiveConstraint::Side::Equal;
      c.multiplier = act_sign_[k] * mult_[k];
    } else {
      c.side = act_sign_[k] > 0 ? ActiveConstraint::Side::Lower : ActiveConstraint::Side::Upper;
      c.multiplier = mult_[k];
    }
    active_out_.push_back(c);
  }
}

// ½xᵀGx + aᵀx = x·(½Gx + a) without overflow in the product: for ‖x‖∞ beyond 2^400 the dot is
// taken with x/2^e and scaled back with ldexp, so the value is finite, or ±inf when it exceeds the
// double range, never NaN (½Gx + a is finite: it is part of the finite stationarity residual).
double Solver::objective_value(const Eigen::VectorXd& a, double x_inf) const {
  constexpr int kBig = 400;
  if (!(x_inf > std::ldexp(1.0, kBig))) return x_.dot(0.5 * Gx_ + a);
  const int e = std::ilogb(x_inf);
  double dot = 0.0;
  for (int j = 0; j < n_; ++j) dot += std::ldexp(x_[j], -e) * (0.5 * Gx_[j] + a[j]);
  return std::ldexp(dot, e);
}

// Objective and KKT residuals of the returned (x, active set), with the user's G (no ε), and
// whether they confirm optimality. Each residual is compared with the problem's own scale for it,
// without an absolute floor (a problem whose data are all 1e-150 is judged as one whose data are
// 1), and constraint by constraint or variable by variable, so that a huge term in one place does
// not hide a wrong answer in another (a linear term of 1.8e308 on x₀ must not excuse a wrong x₁):
//   stationarity  |(Gx + a − Cᵀy − z)_j| ≤ stationarity_check_tol · (|a_j| + |(Gx)_j| + (|C|ᵀ|y|)_j + |z_j| +
//                 gmax·‖x‖∞) for every j (gmax = max |G_jj| ≥ |G_jk|): the size of the terms that cancel
//                 in component j, whose rounding is what it can reach (a componentwise backward error:
//                 multipliers of 1e302 on rows with a coefficient of 0.01 on x₁ leave 1e284 in it)
//   dual sign     max −λ_k·‖n_k‖₂ over the inequalities ≤ stationarity_check_tol · (‖a‖∞ + ‖Gx‖∞ + ‖z‖∞ +
//                 gmax·‖x‖∞)
//   primal        for every constraint, the violation beyond (feasibility_tol + 64ε‖x‖∞)·‖row‖₂ ≤
//                 primal_check_tol · (‖row‖₂·‖x‖∞ + violation) (a bound's row is e_j)
//   complement.   for every active constraint with λ ≠ 0, the |slack| beyond the same allowance ≤
//                 primal_check_tol · (‖row‖₂·‖x‖∞ + |slack|)
// i.e. each constraint's or variable's own data times the solution's size, the scale at which x is
// determined. kkt_relative gets each left-hand side over its right-hand scale (the maximum over j,
// i, k). Cheap next to a solve: the products are those the absolute residuals need anyway, the
// rest is O(m + n) vectorized.
bool Solver::kkt_check(const Eigen::VectorXd& a) {
  compute_Cx();  // (after a cx_partial_ dual loop only the dead blocks would be missing; all is simpler)
  // Gx with the user's G (no ε): one product with the dense block, the diagonal past it.
  {
    const int k = dense_, rest = n_ - dense_;
    if (k > 0) Gx_.head(k).noalias() = Gk_.topLeftCorner(k, k) * x_.head(k);
    if (rest > 0) Gx_.tail(rest) = g_diag_.tail(rest).cwiseProduct(x_.tail(rest));
  }
  const double x_inf = x_.lpNorm<Eigen::Infinity>();
  tmp_ = Gx_ + a;
  // The scale of each component's terms: |z_j| of the active bounds, then (|C|ᵀ|y|)_j of the active
  // rows (their products cancel in stationarity, so their rounding is what component j can reach).
  Eigen::VectorXd& floor_terms = w_;
  floor_terms.setZero();
  KKTResiduals& kkt = info_.kkt;
  KKTResiduals& rel = info_.kkt_relative;
  kkt = KKTResiduals{};
  rel = KKTResiduals{};
  double sign_scaled = 0.0;
  // Stationarity Gx + a − Cᵀy − z. Only the active rows of C count: they are gathered (ids in
  // cand_, multipliers in rowbuf_) and summed by 8-row chunks in registers, reading those columns
  // of Cᵀ only (the full product with Cᵀ read all m of them, a noticeable share of a warm frozen solve).
  int rows = 0;
  // A constraint may be off by feasibility_tol·‖row‖ (the tolerance of the dual loop) and by the
  // rounding of x itself, about ε·‖x‖∞ in every component whatever its size (x = Jy sums n terms).
  const double allowance = settings_.feasibility_tol + kRoundingUlps * std::numeric_limits<double>::epsilon() * x_inf;
  auto slack_of = [&](int k) {
    const int id = act_id_[k];
    const double value = id < m_ ? Cx_[id] : x_[id - m_];
    return (act_sign_[k] > 0 ? value : -value) - rhs(id, act_sign_[k], act_eq_[k] != 0);
  };
  for (int k = 0; k < q_; ++k) {
    const int id = act_id_[k];
    const double lam = act_sign_[k] * mult_[k];
    const double norm = id < m_ ? row_norm_[id] : 1.0;
    if (id >= m_) {
      tmp_[id - m_] -= lam;
      floor_terms[id - m_] += std::abs(lam);
    } else {
      cand_[rows] = id;
      rowbuf_[rows++] = lam;
    }
    const double slack = slack_of(k);
    kkt.complementarity = std::max(kkt.complementarity, std::abs(mult_[k] * slack));
    if (mult_[k] != 0.0)
      rel.complementarity = std::max(rel.complementarity, std::max(0.0, std::abs(slack) - allowance * norm) /
                                                              std::max(norm * x_inf + std::abs(slack), kTiny));
    if (!act_eq_[k]) {
      kkt.dual_sign = std::max(kkt.dual_sign, -mult_[k]);
      sign_scaled = std::max(sign_scaled, -mult_[k] * norm);
    }
  }
  const double z_inf = floor_terms.lpNorm<Eigen::Infinity>();  // (bounds only: the dual sign's scale)
  {
    const double* ct = Ct_.data();
    const Eigen::Index ld = Ct_.outerStride();
    int i = 0;
    for (; i + 8 <= n_; i += 8) {
      Chunk a0 = Chunk::Zero(), a1 = Chunk::Zero(), s0 = Chunk::Zero(), s1 = Chunk::Zero();
      int r = 0;
      for (; r + 2 <= rows; r += 2) {
        const auto c0 = Eigen::Map<const Chunk>(ct + cand_[r] * ld + i);
        const auto c1 = Eigen::Map<const Chunk>(ct + cand_[r + 1] * ld + i);
        a0 += rowbuf_[r] * c0;
        a1 += rowbuf_[r + 1] * c1;
        s0 += std::abs(rowbuf_[r]) * c0.cwiseAbs();
        s1 += std::abs(rowbuf_[r + 1]) * c1.cwiseAbs();
      }
      if (r < rows) {
        const auto c0 = Eigen::Map<const Chunk>(ct + cand_[r] * ld + i);
        a0 += rowbuf_[r] * c0;
        s0 += std::abs(rowbuf_[r]) * c0.cwiseAbs();
      }
      tmp_.segment<8>(i) -= a0 + a1;
      floor_terms.segment<8>(i) += s0 + s1;
    }
    for (; i < n_; ++i)
      for (int r = 0; r < rows; ++r) {
        tmp_[i] -= rowbuf_[r] * ct[cand_[r] * ld + i];
        floor_terms[i] += std::abs(rowbuf_[r] * ct[cand_[r] * ld + i]);
      }
  }
  kkt.stationarity = tmp_.lpNorm<Eigen::Infinity>();
  info_.objective = objective_value(a, x_inf);
  const double g_terms = g_max_ * x_inf;
  rel.stationarity =
      (tmp_.array().abs() / (a.array().abs() + Gx_.array().abs() + floor_terms.array() + g_terms).max(kTiny)).maxCoeff();
  rel.dual_sign = sign_scaled == 0.0 ? 0.0
                                     : sign_scaled / std::max(a.lpNorm<Eigen::Infinity>() + Gx_.lpNorm<Eigen::Infinity>() +
                                                                  z_inf + g_terms, kTiny);
  // Primal, absolute then relative (vectorized: a free side is ∓inf, whose violation −inf gives 0).
  if (m_ > 0) {
    auto viol = (l_ - Cx_).array().max(Cx_.array() - u_.array());
    kkt.primal = std::max(kkt.primal, viol.maxCoeff());
    // (A row skipped as all-zero, norm 0, is held to 0ᵀx within feasibility_tol, as solve does.)
    rel.primal = ((viol - allowance * row_norm_.array() - (row_norm_.array() == 0.0).cast<double>() * settings_.feasibility_tol)
                      .max(0.0) /
                  (row_norm_.array() * x_inf + viol).max(kTiny))
                     .maxCoeff();
  }
  {
    auto viol = (xl_ - x_).array().max(x_.array() - xu_.array());
    kkt.primal = std::max(kkt.primal, viol.maxCoeff());
    rel.primal = std::max(rel.primal, ((viol - allowance).max(0.0) / (x_inf + viol).max(kTiny)).maxCoeff());
  }
  // (Comparisons written so that NaN fails them.)
  return rel.stationarity <= settings_.stationarity_check_tol && rel.dual_sign <= settings_.stationarity_check_tol &&
         rel.primal <= settings_.primal_check_tol && rel.complementarity <= settings_.primal_check_tol;
}

// The dual loop found constraint p (side psign) violated and linearly dependent on the active
// normals with no inequality multiplier to decrease: then y = e_p − Σ r_k e_k (r = R⁻¹d₁, r_k ≤ 0 for
// every active inequality) is a Farkas certificate: y ≥ 0 on inequalities, Σ yᵢnᵢ = 0 and Σ yᵢbᵢ > 0
// (no x can meet nᵢᵀx ≥ bᵢ for all i). It is computed from the stored normals and bounds, not from
// the factorization, and accepted only when the normals cancel to rounding (‖Σ yᵢnᵢ‖∞ ≤ 1e-9·Σ|yᵢ|‖nᵢ‖∞)
// and Σ yᵢbᵢ is clearly positive (> 1e-9·Σ|yᵢbᵢ|); a problem with a feasible point x₀ has
// Σ yᵢbᵢ ≤ (Σ yᵢnᵢ)ᵀx₀ for every such y, so a feasible problem cannot pass with a rounding-level sum.
bool Solver::infeasibility_certified(int p, int psign, bool peq) {
  constexpr double kCertificateTol = 1e-9;
  Eigen::VectorXd& v = z_;  // Σ yᵢnᵢ
  auto add_normal = [&](int id, double coef) {
    if (id < m_) v.noalias() += coef * Ct_.col(id).head(n_);
    else v[id - m_] += coef;
  };
  auto normal_inf = [&](int id) { return id < m_ ? Ct_.col(id).lpNorm<Eigen::Infinity>() : 1.0; };
  v.setZero();
  add_normal(p, psign);
  double weight = normal_inf(p), beta = rhs(p, psign, peq), beta_terms = std::abs(beta);
  for (int k = 0; k < q_; ++k) {
    const double y = -r_[k];
    if (!act_eq_[k] && y < 0) return false;
    const int id = act_id_[k];
    add_normal(id, y * act_sign_[k]);
    weight += std::abs(y) * normal_inf(id);
    const double b = rhs(id, act_sign_[k], act_eq_[k] != 0);
    beta += y * b;
    beta_terms += std::abs(y * b);
  }
  return v.lpNorm<Eigen::Infinity>() <= kCertificateTol * weight && beta > kCertificateTol * beta_terms;
}

// ---------------------------------------------------------------------------------------------

namespace detail {
InnerSolver::InnerSolver() = default;
InnerSolver::~InnerSolver() { delete solver; }
InnerSolver::InnerSolver(const InnerSolver& other) : solver(other.solver ? new Solver(*other.solver) : nullptr) {}
InnerSolver& InnerSolver::operator=(const InnerSolver& other) {
  if (this != &other) {
    Solver* copy = other.solver ? new Solver(*other.solver) : nullptr;
    delete solver;
    solver = copy;
  }
  return *this;
}
InnerSolver::InnerSolver(InnerSolver&& other) noexcept : solver(other.solver) { other.solver = nullptr; }
InnerSolver& InnerSolver::operator=(InnerSolver&& other) noexcept {
  std::swap(solver, other.solver);
  return *this;
}
}  // namespace detail

KKTResiduals kkt_residuals(const Eigen::Ref<const Eigen::MatrixXd>& G, const Eigen::Ref<const Eigen::VectorXd>& a,
                           const Eigen::Ref<const Eigen::MatrixXd>& C, const Eigen::Ref<const Eigen::VectorXd>& l,
                           const Eigen::Ref<const Eigen::VectorXd>& u, const Eigen::Ref<const Eigen::VectorXd>& xl,
                           const Eigen::Ref<const Eigen::VectorXd>& xu, const Eigen::Ref<const Eigen::VectorXd>& x,
                           const std::vector<ActiveConstraint>& active) {
  const Eigen::Index n = x.size(), m = C.rows();
  if (G.rows() != n || G.cols() != n || a.size() != n || C.cols() != n || l.size() != m || u.size() != m ||
      xl.size() != n || xu.size() != n)
    throw std::invalid_argument("frugal::qp::kkt_residuals: inconsistent sizes");
  KKTResiduals r;
  // Signed multipliers: Lower and Equal contribute +λ·n, Upper −λ·n (n = row of C or e_j).
  auto signed_mult = [](const ActiveConstraint& c) {
    return c.side == ActiveConstraint::Side::Upper ? -c.multiplier : c.multiplier;
  };
  for (Eigen::Index j = 0; j < n; ++j) {
    double s = a[j];
    for (Eigen::Index k = 0; k < n; ++k) s += G(j, k) * x[k];
    for (const ActiveConstraint& c : active) {
      if (c.kind == ActiveConstraint::Kind::Row) s -= signed_mult(c) * C(c.index, j);
      else if (c.index == j) s -= signed_mult(c);
    }
    r.stationarity = std::max(r.stationarity, std::abs(s));
  }
  auto row_value = [&](const ActiveConstraint& c) {
    if (c.kind == ActiveConstraint::Kind::Bound) return x[c.index];
    double v = 0;
    for (Eigen::Index j = 0; j < n; ++j) v += C(c.index, j) * x[j];
    return v;
  };
  for (Eigen::Index i = 0; i < m; ++i) {
    double v = 0;
    for (Eigen::Index j = 0; j < n; ++j) v += C(i, j) * x[j];
    r.primal = std::max({r.primal, l[i] - v, v - u[i]});
  }
  for (Eigen::Index j = 0; j < n; ++j) r.primal = std::max({r.primal, xl[j] - x[j], x[j] - xu[j]});
  for (const ActiveConstraint& c : active) {
    const bool row = c.kind == ActiveConstraint::Kind::Row;
    const double lo = row ? l[c.index] : xl[c.index], hi = row ? u[c.index] : xu[c.index];
    const double v = row_value(c);
    const double slack = c.side == ActiveConstraint::Side::Upper ? hi - v : v - lo;
    r.complementarity = std::max(r.complementarity, std::abs(c.multiplier * slack));
    if (c.side != ActiveConstraint::Side::Equal) r.dual_sign = std::max(r.dual_sign, -c.multiplier);
  }
  return r;
}

}  // namespace frugal::qp

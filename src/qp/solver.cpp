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
#include "qp/equilibration.hpp"
#include "qp/kernels.hpp"
#include "qp/solver_detail.hpp"

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <string>

namespace frugal::qp {

namespace detail {
void fail(const std::string& what) { throw std::invalid_argument("frugal::qp::Solver: " + what); }
}  // namespace detail
using detail::fail;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

using Clock = std::chrono::steady_clock;
double micros_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::micro>(Clock::now() - t0).count();
}


// The shortest decimal that reads back to x (std::to_string's %f shows 1e-9 as 0.000000).
std::string shortest(double x) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, x);
  return std::string(buf, r.ptr);
}


// Validation of a problem vector without a branch per element in the common case.
void check_vector(const Eigen::Ref<const Eigen::VectorXd>& v, int size, const char* name, bool allow_inf) {
  if (v.size() != size)
    fail(std::string(name) + " has size " + std::to_string(v.size()) + ", expected " + std::to_string(size));
  // Vectorized: with ±inf allowed, one sum, which NaN makes NaN (the exact scan below runs only
  // then, and on the harmless false alarm of +inf and −inf together); else all_finite.
  const bool ok = allow_inf ? !std::isnan(v.sum()) : kernels::all_finite(v.data(), size);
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

std::string_view to_string(FactorPrecision p) { return p == FactorPrecision::Single ? "single" : "double"; }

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
  if (s.factor_precision != FactorPrecision::Double && s.factor_precision != FactorPrecision::Single)
    bad("factor_precision", std::to_string(static_cast<int>(s.factor_precision)), "FactorPrecision::Double or ::Single");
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
    const double blocks = double((m + TiledRows::kTile - 1) / TiledRows::kTile);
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
  state_valid_ = false;
  x_.setZero(n);
  info_ = Info{};
  active_out_.clear();
  active_out_.reserve(n);
  row_mult_.setZero(m);
  bound_mult_.setZero(n);
  dense_mult_filled_ = true;  // (zeros: nothing solved yet)
  // What every mode needs, O(n + m) or of the size of C itself: the copies of C and of G's
  // diagonal that Cx, Cᵀy and the final check read, the problem vectors, the active set.
  factor_.setup(n);
  rows_.setup(n, m, cholesky_padded(n));  // Cᵀ's columns on whole 8-double blocks, as J's (the pad rows zero)
  bounds_.setup(n, m);
  a_.setZero(n);
  active_.setup(n, m);
  gi_.setup(n);
  eq_block_.setup(n, m);
  kkt_.setup(n, m);
  matrices_changed();
  row_block_live_.assign(rows_.row_blocks(), 1);
  scale_diag_.setZero(m + n);
  scale_reduced_.setZero(m + n);
  metric_diag_.setZero(n);
  eligible_scale_.setZero(m + n);
  violation_score_.setZero(m + n);
  Cx_.setZero(m);
  a_eff_.setZero(n);
  x_prox_.setZero(n);
  target_.assign(n + m, 0);
  ignored_marks_ = false;
  active_rhs_.setZero(n);
  a_masked_.setZero(n);
  x_before_step_.setZero(n);
  ratios_.setZero(n);
  certificate_sum_.setZero(n);
  to_add_.assign(n + m, 0);
  taken_.assign(n, 0);
  for (Eigen::VectorXd* v : {&refine_residual_, &refine_rhs_, &refine_dx_, &refine_dmult_}) v->setZero(n);
  transformed_ = false;
  // The n×n work matrices of the dual method: now when they are small (the controller's QPs: no
  // allocation in factorize or solve after setup), else when a factorization needs them (a problem
  // whose variables are mostly separable never does).
  release_engine();
  if (engine_bytes(n) <= kEagerEngineBytes) allocate_engine();
}

double Solver::engine_bytes(int n) const {
  const double np = cholesky_padded(n);
  const bool single = settings_.factor_precision == FactorPrecision::Single;
  // (+ the equality block, whose copy of J is in float when single)
  return GFactor::bytes(n) + GIUpdates::bytes(n, single) + (single ? 4.0 : 8.0) * np * n + 8.0 * 2.0 * double(n) * n;
}

void Solver::release_engine() {
  factor_.release();
  gi_.release();
  eq_block_.release();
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
  factor_.allocate();
  const bool single = settings_.factor_precision == FactorPrecision::Single;
  gi_.allocate(single);
  eq_block_.allocate(cholesky_padded(n), single);
  engine_allocated_ = true;
}

void Solver::check_matrix(const Eigen::Ref<const Eigen::MatrixXd>& M, int rows, int cols, const char* name) const {
  if (n_ == 0) fail("factorize called before setup");
  if (M.rows() != rows || M.cols() != cols)
    fail(std::string(name) + " is " + std::to_string(M.rows()) + "×" + std::to_string(M.cols()) + ", expected " +
         std::to_string(rows) + "×" + std::to_string(cols));
  if (kernels::all_finite(M)) return;  // the exact scan below only runs on failure
  for (Eigen::Index j = 0; j < M.cols(); ++j)
    for (Eigen::Index i = 0; i < M.rows(); ++i)
      if (!std::isfinite(M(i, j)))
        fail(std::string(name) + "(" + std::to_string(i) + "," + std::to_string(j) + ") is not finite");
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
  return out(factor_.diagonal()) || (m_ > 0 && out(rows_.row_norms()));
}

// Separable variables: decoupled (a diagonal row of G) with G_jj > 0 and in no row of C. Each is
// min ½G_jj x_j² + a_j x_j over [xl_j, xu_j], solved in closed form.
int Solver::count_separable() const {
  int count = 0;
  for (int j = factor_.dense(); j < n_; ++j) count += (factor_.diagonal()[j] > 0) & !rows_.column_used(j);
  return count;
}

bool Solver::transform_needed() const {
  return allow_transform_ && ((settings_.equilibrate && matrices_out_of_band()) || count_separable() > 0);
}

namespace {
double proximal_epsilon_of(const Settings& s) { return s.proximal ? s.proximal_epsilon : 0.0; }
}  // namespace

Status Solver::factorize(const Eigen::Ref<const Eigen::MatrixXd>& G, const Eigen::Ref<const Eigen::MatrixXd>& C) {
  check_matrix(G, n_, n_, "G");
  check_matrix(C, m_, n_, "C");
  const auto t0 = Clock::now();
  state_valid_ = false;
  rows_.assign(C, settings_.zero_row_tol);
  factor_.split(G);
  if (transform_needed()) {
    factorized_ = factorize_transformed(G, C);
  } else {
    transformed_ = false;
    if (!engine_allocated_) allocate_engine();
    factorized_ = factor_.factorize(G, proximal_epsilon_of(settings_));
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
  factor_.split(G);
  if (transformed_ || transform_needed()) {
    const Eigen::MatrixXd C = rows_.transposed().topRows(n_).transpose();  // (the transformed path is allowed to allocate)
    return factorize(G, C);
  }
  factorized_ = factor_.factorize(G, proximal_epsilon_of(settings_));
  matrices_changed();
  info_.factorize_time_us = micros_since(t0);
  info_.status = factorized_ ? Status::NotSolved : Status::NonConvex;
  return info_.status;
}

Status Solver::update_C(const Eigen::Ref<const Eigen::MatrixXd>& C) {
  check_matrix(C, m_, n_, "C");
  const auto t0 = Clock::now();
  state_valid_ = false;
  rows_.assign(C, settings_.zero_row_tol);
  if (transformed_ || transform_needed()) return factorize(factor_.matrix(), C);  // the user's G again
  matrices_changed();
  info_.factorize_time_us = micros_since(t0);
  info_.status = factorized_ ? Status::NotSolved : Status::NonConvex;
  return info_.status;
}

// What was derived from G and C goes: the selection scales (computed again when a solve needs
// them, see dual_loop) and the kept equality block.
// A change of Settings::factor_precision reallocates J and the equality block's copy here (the
// state is rebuilt after a factorization anyway).
void Solver::matrices_changed() {
  scales_valid_ = reduced_valid_ = false;
  eq_block_.invalidate();
  const bool single = settings_.factor_precision == FactorPrecision::Single;
  if (engine_allocated_ && gi_.single() != single) {
    gi_.allocate(single);
    eq_block_.allocate(cholesky_padded(n_), single);
  }
}

// The transformed path: the separable variables are left out (solved in closed form by each
// solve), and the others, the core, form a problem of their own, equilibrated when the magnitudes
// call for it (G̃ = σ D G D, C̃ = E C D, all powers of two), which inner_ factorizes and solves. The
// user's matrices stay in this solver's copies (G's dense block and diagonal in factor_, C in rows_)
// for the final check in the caller's units. This path allocates what it needs on first use.
bool Solver::factorize_transformed(const Eigen::Ref<const Eigen::MatrixXd>& G, const Eigen::Ref<const Eigen::MatrixXd>& C) {
  transformed_ = true;
  const int k = factor_.dense();
  factor_.keep_dense_block(G);
  core_var_.clear();
  core_index_.assign(n_, -1);
  for (int j = 0; j < n_; ++j)
    if (j < k || !(factor_.diagonal()[j] > 0) || rows_.column_used(j)) {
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
    if (rows_.row_norm(i) == 0.0) core_C_.row(i).setZero();
  col_scale_.setOnes(nc);
  row_scale_.setOnes(m_);
  obj_scale_ = 1.0;
  if (settings_.equilibrate && matrices_out_of_band()) ruiz_equilibrate(core_G_, core_C_, col_scale_, row_scale_, obj_scale_);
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
  active_.clear();
  iterations_ = 0;
  x_.setZero();
  const int nc = static_cast<int>(core_var_.size());
  if (st == Status::Optimal) {
    // Separable variables: x_j = clamp(−a_j/G_jj, xl_j, xu_j); the gradient there is the multiplier
    // of the bound that holds it.
    for (int j = 0; j < n_; ++j) {
      if (core_index_[j] >= 0) continue;
      const double g = factor_.diagonal()[j], lo = bounds_.xl[j], hi = bounds_.xu[j];
      const double xj = (lo == hi ? lo : std::min(std::max(-a_[j] / g, lo), hi)) + 0.0;  // (+0.0: no −0)
      x_[j] = xj;
      const double z = g * xj + a_[j];
      if (lo == hi) active_.append(m_ + j, 1, true, z);
      else if (xj == lo && z > 0) active_.append(m_ + j, 1, false, z);
      else if (xj == hi && z < 0) active_.append(m_ + j, -1, false, -z);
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
      core_xl_[c] = std::ldexp(bounds_.xl[j], -e_d);
      core_xu_[c] = std::ldexp(bounds_.xu[j], -e_d);
      representable &= std::isfinite(core_a_[c]) && (std::isfinite(core_xl_[c]) || !std::isfinite(bounds_.xl[j])) &&
                       (std::isfinite(core_xu_[c]) || !std::isfinite(bounds_.xu[j]));
    }
    for (int i = 0; i < m_; ++i) {
      const int e_e = std::ilogb(row_scale_[i]);
      core_l_[i] = std::ldexp(bounds_.l[i], e_e);
      core_u_[i] = std::ldexp(bounds_.u[i], e_e);
      representable &= (std::isfinite(core_l_[i]) || !std::isfinite(bounds_.l[i])) &&
                     (std::isfinite(core_u_[i]) || !std::isfinite(bounds_.u[i]));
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
        if (c.side == ActiveConstraint::Side::Equal) active_.append(id, 1, true, mult);
        else active_.append(id, c.side == ActiveConstraint::Side::Lower ? 1 : -1, false, mult);
      }
    }
  }
  if (!kernels::all_finite(x_.data(), n_)) {
    x_.setZero();
    active_.clear();
    st = Status::NumericalFailure;
  }
  // The check in the caller's units, on the caller's data: the inner solver's own check was in the
  // equilibrated units.
  const bool confirmed = kkt_check(a_);
  if (st == Status::Optimal && !confirmed) st = Status::NumericalFailure;
  return st;
}

// ---------------------------------------------------------------------------------------------
// Solve

void Solver::reset_state() {
  gi_.reset();  // J = J0, copied on first use, unless a block add writes all of J first
  active_.clear();
  state_valid_ = true;
}

Status Solver::run(const Eigen::VectorXd& a, Start start, const std::vector<ActiveConstraint>* warm) {
  cx_current_ = false;
  // A warm list that names exactly the stored state needs no targets and no changes.
  const bool same = start == Start::FromList && warm_list_is_state(*warm);
  if (!same) {
    // The targets are read from the stored active set (FromState) before any reset.
    mark_targets(start, warm);
    if (!state_valid_ || start == Start::Cold || drift_reset_due()) reset_state();
  }
  if (!warm_phase(a, !same)) {
    solve_on_active_set(a);
    active_.clamp_inequality_multipliers();
    if (gi_.single()) refine_on_active_set(a);
    return Status::MaxIterations;
  }
  const Status st = dual_loop();
  // (Proximal mode refines each outer iteration, whose linear term is a − εx_k; otherwise the final
  // check decides whether a float J's solution needs it, see conclude.)
  if (gi_.single() && st == Status::Optimal && factor_.epsilon() > 0) refine_on_active_set(a);
  return st;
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
  cx_current_ = false;
  bounds_.l = l;
  bounds_.u = u;
  bounds_.xl = xl;
  bounds_.xu = xu;
  iterations_ = 0;

  Status st = Status::Optimal;
  certificate_ok_ = false;
  // An all-zero row constrains nothing unless its bounds exclude 0 (then 0ᵀx ≥ l > 0 is the certificate).
  for (int i = 0; i < m_; ++i)
    if (rows_.row_norm(i) == 0 && (bounds_.l[i] > settings_.feasibility_tol || bounds_.u[i] < -settings_.feasibility_tol))
      st = Status::Infeasible;
  if (st == Status::Infeasible) certificate_ok_ = true;
  if (transformed_) {
    finish(solve_transformed(st, warm));
    info_.solve_time_us = micros_since(t0);
    return info_.status;
  }

  if (st == Status::Optimal) {
    const Start first = warm ? Start::FromList : Start::Cold;
    // The ε of the factorization counts (settings may have changed since factorize).
    if (factor_.epsilon() == 0.0) {
      st = run(a_, first, warm);
    } else {
      // Proximal point: x_{k+1} = argmin f(x) + ε/2‖x − x_k‖², i.e. G + εI (factorized) and a − εx_k.
      const double eps = factor_.epsilon();
      x_prox_.setZero();
      st = Status::MaxIterations;
      const double a_scale = std::max(1.0, a_.lpNorm<Eigen::Infinity>());
      for (int outer = 0; outer < settings_.proximal_max_outer; ++outer) {
        a_eff_ = a_ - eps * x_prox_;
        const Status inner = run(a_eff_, outer == 0 ? first : Start::FromState, warm);
        if (inner != Status::Optimal) {
          st = inner;
          break;
        }
        const double step = (x_ - x_prox_).lpNorm<Eigen::Infinity>();
        x_prox_ = x_;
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
    if (!kernels::all_finite(x_.data(), n_)) {
      x_.setZero();
      cx_current_ = false;
      st = Status::NumericalFailure;
    }
    // An active bound holds exactly (the steps of the dual loop leave it off by rounding, which a
    // linear term of 1e308 on that variable would turn into an objective off by 1e292). C·x from
    // the dual loop's last selection still serves when the snap moved no column of C, or one (then
    // updated by that column, exact to rounding); otherwise it is computed again (a C·x left at the
    // point before the snap misreports the primal residual where the snap is more than rounding,
    // and a strided column update per moved bound costs more than the product from the tiles).
    int moved = 0, moved_column = -1;
    double moved_by = 0.0;
    for (int k = 0; k < active_.size(); ++k) {
      if (!active_.is_bound(k)) continue;
      const int j = active_.id(k) - m_;
      const double on_bound = active_.sign(k) * bounds_.rhs(active_.id(k), active_.sign(k), active_.is_equality(k));
      const double delta = on_bound - x_[j];
      if (delta == 0.0) continue;
      x_[j] = on_bound;
      if (!rows_.column_used(j)) continue;
      ++moved;
      moved_column = j;
      moved_by = delta;
    }
    if (cx_current_ && moved == 1) rows_.add_column(moved_column, moved_by, Cx_.data());
    else if (moved > 1) cx_current_ = false;
    bool confirmed = kkt_check(a);
    // With J in float, an optimum the check does not confirm is first refined in double on its
    // active set (refinement.cpp) and checked again: most solves pass without it.
    if (st == Status::Optimal && !confirmed && gi_.single() && factor_.epsilon() == 0) {
      refine_on_active_set(a);
      confirmed = kkt_check(a);
    }
    if (st == Status::Optimal && confirmed) return st;
    if (st == Status::Infeasible && certificate_ok_) return st;
    if (st != Status::Optimal && st != Status::Infeasible) return st;
    if (look == kSecondLooks || factor_.epsilon() > 0 || !state_valid_) return Status::NumericalFailure;
    exact_bounds_ = true;
    st = run(a, Start::FromState, nullptr);
    exact_bounds_ = false;
  }
}

const Eigen::VectorXd& Solver::row_multipliers() const {
  if (!dense_mult_filled_) fill_dense_multipliers();
  return row_mult_;
}

const Eigen::VectorXd& Solver::bound_multipliers() const {
  if (!dense_mult_filled_) fill_dense_multipliers();
  return bound_mult_;
}

// From the active set's public form, whose signs (ActiveConstraint) give Cᵀy + z directly.
void Solver::fill_dense_multipliers() const {
  row_mult_.setZero();
  bound_mult_.setZero();
  for (const ActiveConstraint& c : active_out_) {
    const double signed_mult = c.side == ActiveConstraint::Side::Upper ? -c.multiplier : c.multiplier;
    (c.kind == ActiveConstraint::Kind::Row ? row_mult_ : bound_mult_)[c.index] += signed_mult;
  }
  dense_mult_filled_ = true;
}

void Solver::finish(Status st) {
  dense_mult_filled_ = false;
  if (st == Status::NumericalFailure) state_valid_ = false;
  info_.status = st;
  info_.iterations = iterations_;
  info_.active_set_size = active_.size();
  active_.export_to(active_out_);
}

// The check in the caller's units (kkt_check.hpp), with C·x completed: after the dual loop only the
// blocks it skipped are missing.
bool Solver::kkt_check(const Eigen::VectorXd& a) {
  if (!cx_current_) compute_Cx();
  else if (cx_partial_) compute_Cx(TiledRows::Blocks::Dead);
  cx_current_ = false;
  return kkt_.check({factor_, rows_, bounds_, active_, a, x_, Cx_}, settings_, info_);
}

void Solver::compute_Cx(TiledRows::Blocks which) { rows_.times(x_.data(), Cx_.data(), which, row_block_live_.data()); }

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

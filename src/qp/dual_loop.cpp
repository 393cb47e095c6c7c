// The Goldfarb–Idnani dual loop, from a dual feasible pair (x, A) (warm_start.cpp):
//   select  the violated constraint p farthest away in the selection metric (none: optimal);
//   step    the primal direction z = J₂d₂ and the multipliers' rates r = R⁻¹d₁ for p's normal;
//   ratio   the step t = min(t₁, t₂): t₁ until an active inequality's multiplier reaches 0, t₂
//           until p is tight; both infinite: infeasible (with a Farkas certificate);
//   take    x += t·z, λ −= t·r; a full step (t₂) adds p, a partial one (t₁) drops that inequality
//           and steps again towards p.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"  // (GCC 12's false positives in Eigen's AVX-512 code)
#include "qp/kernels.hpp"
#include "qp/solver.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace frugal::qp {
namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr signed char kIgnored = 3;  // a redundant (dependent, satisfied to rounding) constraint, for one run
constexpr double kRoundingResidual = 1e-12;  // relative to a row's terms: a violation this small is rounding
using Tile = TiledRows::Tile;
constexpr int kTile = TiledRows::kTile;
}  // namespace

double Solver::normal_dot(int id, int sign, const Eigen::VectorXd& v) const {
  const double dot = id < m_ ? rows_.row_vector(id).dot(v) : v[id - m_];
  return sign > 0 ? dot : -dot;
}

void Solver::project(int id, int sign) {
  if (id < m_) gi_.project_row(rows_.row(id), sign);
  else gi_.project_bound(id - m_, sign);
}

// After gi_ took the constraint as column q: the active set's and the selection's bookkeeping.
void Solver::take(int id, int sign, bool eq, double multiplier) {
  active_.append(id, sign, eq, multiplier);
  eligible_scale_[id] = 0.0;
}

// With rotate_d, the rotations are applied to gi_.d() too, which keeps it = Jᵀn valid for the new J.
void Solver::drop_constraint(int k, bool rotate_d) {
  const int q = active_.size(), id = active_.id(k);
  // (Drops before the dual loop, in the warm phase, write values that its start overwrites.)
  eligible_scale_[id] = (reduced_valid_ ? scale_reduced_ : scale_diag_)[id];
  if (id < m_) row_block_live_[id / kTile] = 1;
  active_.erase(k);
  gi_.drop(k, q, rotate_d);
}

void Solver::selection_scales() {
  // The metric is the diagonal of the factorized matrix (G + εI in proximal mode), positive here.
  Eigen::VectorXd& inv_diag = metric_diag_;
  for (int j = 0; j < n_; ++j) {
    const double gjj = factor_.diagonal()[j] + factor_.epsilon();
    scale_diag_[m_ + j] = std::sqrt(gjj);
    inv_diag[j] = 1.0 / gjj;
  }
  rows_.row_squares(inv_diag.data(), scale_diag_.data());
  for (int i = 0; i < m_; ++i) scale_diag_[i] = rows_.row_norm(i) == 0 ? 0.0 : 1.0 / std::sqrt(scale_diag_[i]);
}

// The scales of scale_diag_, but in the metric P = J₂J₂ᵀ of the state right after a block add (the
// equalities of a cold start, or those and a warm set), whose diagonal is the squared row norms of J₂: bound j gets
// 1/√P_jj, row i 1/√(Σ_j C(i, j)² P_jj). P is G⁻¹ restricted to the null space of the equalities, so
// it knows what they already fix, which diag(G)⁻¹ does not: on the controller family a cold solve
// takes fewer active-set changes and fewer drops (counts in docs/solver.md). The exact ‖J₂ᵀn‖ of
// every candidate would save more, but costs a product per candidate row. Kept static during the
// loop (updating P after every add picked worse) and for the warm solves until the next
// factorization (warm + frozen solves change as many constraints as with diag(G)'s scales).
void Solver::reduced_selection_scales() {
  Eigen::VectorXd& P = metric_diag_;
  gi_.null_space_diagonal(active_.size(), P);
  constexpr double kFloor = 1e-300;  // a variable the equalities fix: its bound comes first, and the
                                     // dual loop's dependence test then decides
  for (int j = 0; j < n_; ++j) scale_reduced_[m_ + j] = 1.0 / std::sqrt(std::max(P[j], kFloor));
  rows_.row_squares(P.data(), scale_reduced_.data());
  for (int i = 0; i < m_; ++i)
    scale_reduced_[i] = rows_.row_norm(i) == 0 ? 0.0 : 1.0 / std::sqrt(std::max(scale_reduced_[i], kFloor));
}

// Among the violated constraints (beyond tol·‖row‖), the farthest in the selection metric: score =
// eligible scale · (violation − tolerance)⁺, vectorized (eligible_scale_ is 0 for active or skipped
// constraints; max(·, 0) keeps an infinite bound from meeting a zero scale).
int Solver::select_violated(int& side) {
  const double tol = settings_.feasibility_tol;
  const Eigen::VectorXd &l = bounds_.l, &u = bounds_.u, &xl = bounds_.xl, &xu = bounds_.xu;
  compute_Cx(cx_partial_ ? TiledRows::Blocks::Live : TiledRows::Blocks::All);
  violation_score_.head(m_).array() =
      eligible_scale_.head(m_).array() *
      ((l - Cx_).array().max(Cx_.array() - u.array()) - tol * rows_.row_norms().array()).max(0.0);
  violation_score_.tail(n_).array() =
      eligible_scale_.tail(n_).array() * ((xl - x_).array().max(x_.array() - xu.array()) - tol).max(0.0);
  // The maximum by a vectorized reduction, then its first position (maxCoeff(&index) is scalar).
  const double best = violation_score_.maxCoeff();
  if (!(best > 0)) return -1;
  int p = 0;
  while (violation_score_[p] != best) ++p;
  side = p < m_ ? (l[p] - Cx_[p] > Cx_[p] - u[p] ? 1 : -1) : (xl[p - m_] - x_[p - m_] > x_[p - m_] - xu[p - m_] ? 1 : -1);
  return p;
}

// Once a constraint is to be added, the loop computes Cx only for the blocks of rows that hold an
// eligible one (a drop revives its block); the others (e.g. the equality rows, always active) get
// theirs in the final check, once. (Fixed-size maps for the whole blocks: a dynamic segment's
// set-up cost more than its maximum.)
void Solver::mark_live_blocks() {
  const int full = m_ / kTile;
  for (int b = 0; b < full; ++b)
    row_block_live_[b] = Eigen::Map<const Tile>(eligible_scale_.data() + kTile * b).maxCoeff() > 0.0;
  if (full < rows_.row_blocks()) {
    double most = 0.0;
    for (int i = kTile * full; i < m_; ++i) most = std::max(most, eligible_scale_[i]);
    row_block_live_[full] = most > 0.0;
  }
}

// Branch-free (whether r_j > 0 is unpredictable): the ratios λ_j / r_j of the inequalities with
// r_j > 0, +∞ for the others, then the first position of their minimum (−1 when there is none).
int Solver::ratio_test(int q, double& t_dual) {
  const double* r = gi_.rates().data();
  const double* mult = active_.multipliers().data();
  double* ratio = ratios_.data();
  for (int j = 0; j < q; ++j) {
    const double rj = r[j], quotient = mult[j] / rj;
    ratio[j] = !active_.is_equality(j) & (rj > 0) ? quotient : kInf;
  }
  t_dual = q > 0 ? ratios_.head(q).minCoeff() : kInf;
  if (!(t_dual < kInf)) return -1;
  int k = 0;
  while (ratio[k] != t_dual) ++k;
  return k;
}

Status Solver::dual_loop() {
  const double tol = settings_.feasibility_tol;
  // The metric of the last block add under this factorization, else diag(G)'s (computed once).
  if (!reduced_valid_ && !scales_valid_) {
    selection_scales();
    scales_valid_ = true;
  }
  const Eigen::VectorXd& pick = reduced_valid_ ? scale_reduced_ : scale_diag_;
  for (int id = 0; id < m_ + n_; ++id)  // branch-free, so that it vectorizes
    eligible_scale_[id] = pick[id] * static_cast<double>(!active_.contains(id) & (target_[id] != kIgnored));
  // The first Cx is whole (a warm solve often stops right there).
  cx_partial_ = false;
  strict_dependent_ = false;
  Eigen::VectorXd& mult = active_.multipliers();
  for (;;) {
    int psign = 0;
    const int p = select_violated(psign);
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
      cx_current_ = true;  // (the selection just computed it at this x)
      return Status::Optimal;
    }
    if (!cx_partial_) {
      mark_live_blocks();
      cx_partial_ = true;
    }
    const bool peq = bounds_.lower(p) == bounds_.upper(p);
    const double bp = bounds_.rhs(p, psign, peq);
    double up = 0.0;  // multiplier of p while it is being added
    bool d_valid = false;
    // Move along the primal and dual directions until p is tight (full step) or an active
    // multiplier reaches zero (partial step: drop that constraint, recompute the directions).
    for (;;) {
      const int q = active_.size();
      if (!d_valid) project(p, psign);
      const double d2n = gi_.d2_norm(q);
      const bool dependent = gi_.dependent(d2n, settings_.dependency_tol);
      // The slope of p's slack along z = J₂d₂: n_pᵀJ₂d₂ = ‖d₂‖², since J₂ᵀn_p = d₂.
      const double ztn = d2n * d2n;
      gi_.compute_rates(q);
      double t1;
      const int k = ratio_test(q, t1);
      const double sp = normal_dot(p, psign, x_) - bp;
      const double t2 = dependent ? kInf : std::max(0.0, -sp / ztn);
      // A constraint that depends on the active set and is violated only at rounding level
      // (relative to the size of the terms in its row) is redundant, e.g. a consistent dependent
      // equality: skip it for this run instead of taking dual steps of unbounded length. Once an
      // inequality skipped so turned out violated at the end (revive_skipped), inequalities are
      // skipped for rounding only.
      if (dependent && up == 0.0) {
        const double terms =
            std::max({1.0, std::abs(bp), (p < m_ ? rows_.row_norm(p) : 1.0) * x_.lpNorm<Eigen::Infinity>()});
        const double rel = strict_dependent_ && !peq && t1 < kInf ? kRoundingResidual : settings_.dependent_residual_tol;
        if (std::abs(sp) <= rel * terms) {
          target_[p] = kIgnored;
          ignored_marks_ = true;
          eligible_scale_[p] = 0.0;
          break;
        }
      }
      if (t1 == kInf && t2 == kInf) {
        certificate_ok_ = farkas_certificate_holds(p, psign, peq, gi_.rates(), active_, rows_, bounds_, certificate_sum_);
        return Status::Infeasible;
      }
      if (iterations_ >= settings_.max_iterations) return Status::MaxIterations;
      const double t = std::min(t1, t2);
      if (!std::isfinite(t)) return Status::NumericalFailure;
      const bool full = !dependent && t2 <= t1;
      double alpha = 0.0;
      if (!dependent) {
        x_before_step_ = x_;
        if (full) {
          double beta;
          gi_.reflector(q, d2n, alpha, beta);
          gi_.step_and_reflect(q, t, alpha, beta, x_.data());
        } else {
          gi_.step(q, t, x_);
        }
        if (!kernels::all_finite(x_.data(), n_)) {  // (Eigen's allFinite is a scalar loop with a branch per entry)
          x_ = x_before_step_;  // J may be reflected already: the status invalidates the state
          return Status::NumericalFailure;
        }
      }
      mult.head(q).noalias() -= t * gi_.rates().head(q);
      up += t;
      ++iterations_;
      if (full) {
        // d = Jᵀn_p and r = R⁻¹d₁ still hold for the R before the add.
        gi_.append_column(q, alpha, true);
        take(p, psign, peq, up);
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
    const double lo = bounds_.lower(id), hi = bounds_.upper(id);
    if (lo == hi) continue;  // equalities keep the rounding threshold
    const double v = normal_dot(id, 1, x_);  // (Cx_ may skip this row's block)
    if (!(std::max(lo - v, v - hi) > tol * (row ? rows_.row_norm(id) : 1.0))) continue;
    target_[id] = 0;
    eligible_scale_[id] = pick[id];
    if (row) row_block_live_[id / kTile] = 1;
    any = true;
  }
  return any;
}

}  // namespace frugal::qp

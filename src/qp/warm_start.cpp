// The solver's warm start: from the stored active set to the requested one (drops and adds, a block
// add from an empty set), then the equality-constrained QP on that set in closed form and drops of
// the inequalities whose multiplier came out negative, until (x, A) is dual feasible — the
// invariant of the dual method — for the dual loop (dual_loop.cpp) to continue from.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"  // (GCC 12's false positives in Eigen's AVX-512 code)
#include "qp/solver.hpp"
#include "qp/solver_detail.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace frugal::qp {
namespace {
constexpr signed char kEq = 2;
}  // namespace

void Solver::mark_targets(Start start, const std::vector<ActiveConstraint>* warm) {
  ignored_marks_ = false;
  // Equalities and fixed variables are always wanted; all-zero rows never.
  // (Branch-free, so that the loops vectorize.)
  for (int i = 0; i < m_; ++i) target_[i] = static_cast<signed char>(kEq * row_is_equality(i));
  for (int j = 0; j < n_; ++j) target_[m_ + j] = static_cast<signed char>(kEq * var_is_fixed(j));
  auto want = [&](int id, int sign) {
    if (target_[id] == kEq) return;
    if (id < m_ && rows_.row_norm(id) == 0) return;
    const double lo = bounds_.lower(id), hi = bounds_.upper(id);
    if ((sign > 0 && std::isfinite(lo)) || (sign < 0 && std::isfinite(hi))) target_[id] = static_cast<signed char>(sign);
  };
  if (start == Start::FromList) {
    for (const ActiveConstraint& c : *warm) {
      const bool row = c.kind == ActiveConstraint::Kind::Row;
      if (c.index < 0 || c.index >= (row ? m_ : n_))
        detail::fail("warm start: constraint index " + std::to_string(c.index) + " out of range");
      if (c.side == ActiveConstraint::Side::Equal) continue;  // equalities follow l == u, not the list
      want(row ? c.index : m_ + c.index, c.side == ActiveConstraint::Side::Lower ? 1 : -1);
    }
  } else if (start == Start::FromState) {
    for (int k = 0; k < active_.size(); ++k)
      if (!active_.is_equality(k)) want(active_.id(k), active_.sign(k));
  }
}

bool Solver::warm_list_is_state(const std::vector<ActiveConstraint>& warm) const {
  const int q = active_.size();
  if (!state_valid_ || ignored_marks_ || drift_reset_due() || static_cast<int>(warm.size()) != q) return false;
  using Side = ActiveConstraint::Side;
  int eq_active = 0;
  for (int k = 0; k < q; ++k) {
    const ActiveConstraint& c = warm[k];
    const int id = active_.id(k);
    const bool row = id < m_;
    if ((c.kind == ActiveConstraint::Kind::Row) != row || c.index != (row ? id : id - m_)) return false;
    const double lo = bounds_.lower(id), hi = bounds_.upper(id);
    if (active_.is_equality(k)) {
      if (c.side != Side::Equal || lo != hi) return false;
      ++eq_active;
    } else {
      const bool lower = active_.sign(k) > 0;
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

// The candidates' normals (with their target side) into the block, one blocked add, then the
// active set's bookkeeping of the ones it took.
int Solver::add_block(int k) {
  Eigen::MatrixXd& N = gi_.block_normals();
  for (int c = 0; c < k; ++c) {
    const int id = to_add_[c];
    const double sign = target_[id] == kEq ? 1.0 : target_[id];
    if (id < m_) N.col(c).head(n_) = sign * rows_.row_vector(id);
    else {
      N.col(c).setZero();
      N(id - m_, c) = sign;
    }
  }
  const int p = gi_.add_block(factor_, k, settings_.dependency_tol, taken_.data());
  for (int i = 0; i < p; ++i) {
    const int id = to_add_[taken_[i]];
    active_.place(i, id, target_[id] == kEq ? 1 : target_[id], target_[id] == kEq, 0.0);
  }
  active_.set_size(p);
  return p;
}

bool Solver::change_active_set() {
  // Keep what matches the target, drop the rest (from the end: cheapest), add what is missing.
  for (int k = active_.size() - 1; k >= 0; --k) {
    const int id = active_.id(k);
    const bool keep = active_.is_equality(k) ? target_[id] == kEq : target_[id] == active_.sign(k);
    if (!keep) {
      if (iterations_ >= settings_.max_iterations) return false;
      drop_constraint(k, false);
      ++iterations_;
    }
  }
  // The constraints to add, equalities first (they are never dropped).
  // One pass: equalities from the front of to_add_, the others from its back, then moved behind.
  int count = 0, others = 0;
  const int total = m_ + n_;
  for (int id = 0; id < total; ++id) {
    const signed char t = target_[id];
    if (t == 0 || active_.contains(id)) continue;
    if (t == kEq) to_add_[count++] = id;
    else to_add_[total - 1 - others++] = id;
  }
  // The others sit in to_add_[total − others, total) in descending id order: reverse, then move them
  // down behind the equalities (the ranges may overlap; std::copy allows a destination before them).
  const auto first_other = to_add_.begin() + (total - others);
  std::reverse(first_other, to_add_.end());
  if (count != total - others) std::copy(first_other, to_add_.end(), to_add_.begin() + count);
  count += others;
  int next = 0;
  if (active_.size() == 0 && count > 1) {
    // From L⁻ᵀ: all at once with blocked Householder (GEMM speed) instead of one rank-1 at a time.
    next = std::min({count, n_, settings_.max_iterations - iterations_});
    if (next > 1) {
      // A block of equalities only (a cold start's) depends on G, C and which constraints are
      // equalities only: under frozen matrices the next cold solves reuse its result.
      const bool eq_only = others == 0;
      int added;
      if (eq_only && eq_block_.matches(to_add_.data(), next, settings_.dependency_tol)) {
        added = eq_block_.restore(gi_, active_, scale_reduced_);
      } else {
        added = add_block(next);
        if (added > 0) reduced_selection_scales();
        // Kept from the second such block under a factorization on: a cold solve after every
        // factorize (the cold benchmark) never pays for the copy. A block that added nothing left
        // J as it was (J0 pending), which a copy would not reproduce: such ones are not kept.
        if (eq_only && added > 0 && eq_block_.worth_keeping())
          eq_block_.keep(to_add_.data(), next, added, settings_.dependency_tol, gi_, active_, scale_reduced_);
      }
      iterations_ += added;
      if (added > 0) reduced_valid_ = true;
    } else {
      next = 0;
    }
  }
  gi_.materialize(factor_);
  for (; next < count; ++next) {
    const int id = to_add_[next];
    const signed char t = target_[id];
    if (iterations_ >= settings_.max_iterations) return false;
    const int sign = t == kEq ? 1 : t;
    project(id, sign);
    // A dependent one is skipped; the dual loop revisits it if it turns out violated.
    if (gi_.add(active_.size(), settings_.dependency_tol)) {
      take(id, sign, t == kEq, 0.0);
      ++iterations_;
    }
  }
  return true;
}

bool Solver::restore_dual_feasibility(const Eigen::VectorXd& a) {
  // Drop the inequality with the most negative multiplier until none is left.
  const Eigen::VectorXd& mult = active_.multipliers();
  for (;;) {
    solve_on_active_set(a);
    const int q = active_.size();
    int worst = -1;
    double most = 0;
    double scale = 1.0;
    for (int k = 0; k < q; ++k) scale = std::max(scale, std::abs(mult[k]));
    // (In a second look, against the multipliers before the active bounds' a_j came back: those
    // can dwarf the others, whose signs they must not blur.)
    if (exact_bounds_) scale = std::max(1.0, masked_scale_);
    for (int k = 0; k < q; ++k) {
      if (active_.is_equality(k)) continue;
      if (mult[k] < most) {
        most = mult[k];
        worst = k;
      }
    }
    if (worst < 0 || most > -1e-14 * scale) break;
    if (iterations_ >= settings_.max_iterations) return false;
    drop_constraint(worst, false);
    ++iterations_;
  }
  active_.clamp_inequality_multipliers();
  return true;
}

void Solver::solve_on_active_set(const Eigen::VectorXd& a_in) {
  gi_.materialize(factor_);
  const int q = active_.size();
  // In a second look (exact_bounds_), a_j of every active bound j is left out and added to that
  // bound's multiplier afterwards: the same solution in exact arithmetic (e_j is the bound's normal),
  // but J₂'s row j and the combinations behind the other multipliers are ε-small instead of 0 once
  // computed, which matters when |a_j| dwarfs the rest of a (a linear term of 1e308 on a variable
  // held at its bound otherwise swamps every other x_i and multiplier).
  const Eigen::VectorXd* ap = &a_in;
  if (exact_bounds_) {
    a_masked_ = a_in;
    for (int k = 0; k < q; ++k)
      if (active_.is_bound(k)) a_masked_[active_.id(k) - m_] = 0.0;
    ap = &a_masked_;
  }
  for (int k = 0; k < q; ++k) active_rhs_[k] = bounds_.rhs(active_.id(k), active_.sign(k), active_.is_equality(k));
  // In proximal mode, whose outer loop needs x to settle to proximal_tol, one step of iterative
  // refinement restores the accuracy of a substitution.
  Eigen::VectorXd& mult = active_.multipliers();
  gi_.solve_on_active_set(q, active_rhs_.data(), *ap, factor_.epsilon() > 0, x_, mult);
  if (exact_bounds_) {
    masked_scale_ = q > 0 ? mult.head(q).cwiseAbs().maxCoeff() : 0.0;
    for (int k = 0; k < q; ++k) {
      if (!active_.is_bound(k)) continue;
      const int j = active_.id(k) - m_;
      x_[j] = active_.sign(k) * active_rhs_[k];  // exactly on its bound
      mult[k] += active_.sign(k) * a_in[j];
    }
  }
}

}  // namespace frugal::qp

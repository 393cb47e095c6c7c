#pragma once
// The linear algebra of the Goldfarb–Idnani method: with G = LLᵀ it keeps J = L⁻ᵀQ (Q orthogonal)
// and an upper-triangular R with JᵀN_A = [R; 0] for the q active normals N_A, and R⁻¹ next to R so
// that every solve with R or Rᵀ is a product. For a constraint's normal n, d = Jᵀn = [d₁; d₂]
// gives the primal step direction z = J₂d₂ and the rates r = R⁻¹d₁ at which the active multipliers
// decrease. Adding a constraint reflects d₂ onto its first axis (one Householder reflection of J₂'s
// columns, the work of the n−q−1 Givens rotations of the original method with fewer flops);
// dropping one restores R's triangular form with Givens rotations of R's rows and J's columns.
// From an empty set, several constraints are added in one blocked (compact-WY) step.
//
// The active set's bookkeeping is not here (active_set.hpp): these operations take its size q.
//
// Precision: J, the matrix that every iteration reads (Jᵀn for each constraint taken or tested,
// J₂d₂ for each step, the reflection of J₂, Jy on the active set), is stored in double or, with
// single(), in float: the products convert its entries to double on load and accumulate in double,
// and an update (reflection, rotation, block add) is computed in double and rounded to float as it is
// stored. R, R⁻¹, d, the rates and every vector stay double. With float storage J = L⁻ᵀQ holds to
// about 6e-8 relative (and drifts by that much per change), so the solution on an active set is that
// of a nearby problem: the solver refines it in double against its copies of G and C (solver.cpp).
#include "qp/g_factor.hpp"

#include <Eigen/Core>

namespace frugal::qp {

class GIUpdates {
 public:
  static double bytes(int n, bool single = false);  // what allocate(single) takes
  void setup(int n);           // the O(n) vectors
  void allocate(bool single = false);  // the n×n matrices; single: J in float (the double J stays as a block add's scratch)
  void release();
  bool single() const { return single_; }

  // J = J0 = L⁻ᵀ (an empty active set), copied on first use (materialize) unless a block add
  // writes all of J first.
  void reset() {
    j_pending_ = true;
    changes_ = 0;
  }
  void materialize(const GFactor& factor);
  // Rank-one changes since the last reset: J drifts from orthogonality by rounding, so the
  // solver rebuilds it from L⁻ᵀ after many.
  int changes_since_reset() const { return changes_; }

  // d = sign·Jᵀn for the normal n = row (n doubles) or n = e_j (bound j: row j of J, O(n)).
  void project_row(const double* row, int sign);
  void project_bound(int j, int sign);
  Eigen::VectorXd& d() { return d_; }
  const Eigen::VectorXd& d() const { return d_; }
  // ‖d₂‖ and whether it counts as zero (n depends linearly on the active normals).
  double d2_norm(int q) const { return q < n_ ? d_.tail(n_ - q).norm() : 0.0; }
  bool dependent(double d2n, double dependency_tol) const {
    return !(d2n > dependency_tol * std::max(1.0, d_.norm()));
  }
  // r = R⁻¹d₁ (the rates of the active multipliers along the dual step).
  void compute_rates(int q);
  const Eigen::VectorXd& rates() const { return r_; }

  // Adds the normal whose d() is current as column q (q active before): the reflection of J₂ and
  // R's new column. False, changing nothing, when it depends linearly on the active normals.
  bool add(int q, double dependency_tol);
  // The reflector H = I − βvvᵀ with H d₂ = α e₁ (v kept for the reflection).
  void reflector(int q, double d2n, double& alpha, double& beta);
  // A full dual step in one pass over J₂: z = J₂d₂, x += t·z, then J₂ reflected by the reflector.
  void step_and_reflect(int q, double t, double alpha, double beta, double* x);
  // A partial dual step: x += t·J₂d₂.
  void step(int q, double t, Eigen::VectorXd& x);
  // R's column q = [d₁; α] and R⁻¹'s (with rates_valid, rates() holds R⁻¹d₁ already).
  void append_column(int q, double alpha, bool rates_valid);
  // Drops active column k of q: R shifted and re-triangularized by Givens rotations, applied to J's
  // columns and R⁻¹ too, and to d() with rotate_d (which keeps d() = Jᵀn valid for the new J).
  void drop(int k, int q, bool rotate_d);

  // Block add from an empty set: the caller writes candidate c's normal into block_normals().col(c)
  // (n rows) for c < k; returns p, how many were added (independent ones, in order), with taken[i]
  // the candidate index of the i-th added. Equals p sequential add() calls.
  Eigen::MatrixXd& block_normals() { return normals_; }
  int add_block(const GFactor& factor, int k, double dependency_tol, int* taken);

  // The equality-constrained QP on the active set in closed form: with b the q right-hand sides,
  // y₁ = R⁻ᵀb, y₂ = −J₂ᵀa, x = Jy, multipliers = R⁻¹(y₁ + J₁ᵀa). With refine, y₁ gets one step of
  // iterative refinement against R (the accuracy of a substitution).
  void solve_on_active_set(int q, const double* b, const Eigen::VectorXd& a, bool refine, Eigen::VectorXd& x,
                           Eigen::VectorXd& multipliers);
  // P_jj of P = J₂J₂ᵀ (G⁻¹ on the null space of the active normals), into P (n).
  void null_space_diagonal(int q, Eigen::VectorXd& P) const;

  // The state itself, for the kept equality block (equality_block.hpp): J in double, or in float
  // when single().
  Eigen::MatrixXd& J() { return J_; }
  Eigen::MatrixXf& J_single() { return Jf_; }
  Eigen::MatrixXd& R() { return R_; }
  Eigen::MatrixXd& R_inverse() { return R_inverse_; }
  void count_changes(int k) { changes_ += k; }
  void mark_materialized() { j_pending_ = false; }

 private:
  void jt_times(const double* v, double* out) const;  // out = Jᵀv
  void j_times(const double* y, double* out) const;   // out = Jy (n entries of y)
  template <class T>
  void step_rows_all(T* J, Eigen::Index ld, int q, double t, double alpha, double beta, double* x);
  void extend_inverse(int q, bool rates_valid);        // R⁻¹'s column q after R gained column q

  int n_ = 0;
  Eigen::MatrixXd J_;            // J = L⁻ᵀQ, rows padded to a multiple of 8 (zero pad rows); with
                                 // single_, the block add's scratch only
  Eigen::MatrixXf Jf_;           // with single_: J, padded likewise
  bool single_ = false;
  Eigen::MatrixXd R_;            // leading q×q block upper triangular
  Eigen::MatrixXd R_inverse_;    // R⁻¹ in the leading q×q block, exact zeros below its diagonal
  bool j_pending_ = false;
  int changes_ = 0;
  Eigen::VectorXd d_;            // Jᵀn of the constraint being added
  Eigen::VectorXd r_;            // R⁻¹d₁
  Eigen::VectorXd reflector_;    // v of the last reflector (first n − q entries)
  Eigen::VectorXd step_;         // z = J₂d₂ of a partial step; J₂v of a reflection
  Eigen::VectorXd jt_a_;         // Jᵀa in solve_on_active_set
  Eigen::VectorXd y_;            // Jᵀx's coordinates in solve_on_active_set
  Eigen::VectorXd scratch_;      // R⁻¹'s input (y₁ + J₁ᵀa), a refinement residual, dots of a block step
  // Block adds: the normals N, then J0·V; B = J0ᵀN reflected to [R; 0], then J0VT; the Householder
  // vectors V (lower trapezoidal) and the compact-WY T (Q = I − V T Vᵀ).
  Eigen::MatrixXd normals_, reflected_, householder_, wy_T_;
};

}  // namespace frugal::qp

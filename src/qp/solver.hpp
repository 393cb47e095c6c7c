#pragma once
// frugal::qp — a dense Goldfarb–Idnani dual active-set QP solver whose O(n³)/O(mn²)
// factorizations can be kept over several solves while the vectors change.
//
// Canonical form (the only one in frugal):
//
//     minimize    ½ xᵀ G x + aᵀ x
//     subject to  l  ≤ C x ≤ u          C is m×n; row i is an equality when l[i] == u[i]
//                 xl ≤   x ≤ xu         variable j is fixed when xl[j] == xu[j]
//
// G must be symmetric positive definite (or use Settings::proximal for PSD G).
// Infinite bounds (±inf) are allowed. Two-sided rows are stored once; all-zero rows
// are skipped; consistent linearly dependent equalities are tolerated.
//
// Lifecycle (as in OSQP/DAQP):
//     Solver s;  s.setup(n, m, settings);      // allocates; nothing else does
//     s.factorize(G, C);                        // Cholesky of G (+εI in proximal mode), J0 = L⁻ᵀ, Cᵀ, row norms
//     s.solve(a, l, u, xl, xu);                 // reuses the factorization, no heap allocation
//     s.solve(a, l, u, xl, xu, &warm_set);      // warm start from a given active set
// update_G(G) or update_C(C) refresh one matrix only.
//
// Misuse (sizes that disagree with setup, NaN/Inf in G, C or a, NaN in a bound, l > u,
// xl > xu, a lower bound of +inf or an upper bound of −inf, a warm-start index out of range,
// calling solve before a successful factorize) throws std::invalid_argument with a clear message.
// Outcomes of a well-posed call are Status values. The returned x never contains NaN: on
// Infeasible / MaxIterations / NumericalFailure it is the last finite primal iterate (zeros if
// even that was not finite); it always satisfies the constraints that were active at that point.
//
// Method (see solver.cpp): G = LLᵀ, J = L⁻ᵀQ, JᵀN_A = [R; 0] for the active normals N_A. Adding a
// constraint applies one Householder reflection to J's trailing columns (equivalent to the n−q−1
// Givens rotations of Goldfarb–Idnani, fewer flops); dropping one restores R with Givens rotations.
// R⁻¹ is updated alongside R, so that solves with R are products. Simple bounds use Jᵀe_j = row j
// of J (O(n)). From an empty active set, the equalities (and a warm set) are added in one blocked
// (compact-WY) step. The state J, R, active set survives a solve: a warm start from (nearly) the
// previous active set under the same factorization costs a few O(n²) products. A constraint counts as violated when its violation exceeds
// feasibility_tol·‖row of C‖₂; among the violated ones the dual loop adds the one farthest away in
// the metric of diag(G) (violation / ‖c‖ in diag(G)⁻¹), a cheap stand-in for the G⁻¹ metric of
// the dual step that cuts the active-set changes by about a third on weighted whole-body QPs,
// whose Hessian weights span 1e-2…5e3. Once a solve has added a block from an empty set (the
// equalities of a cold start, or those and a warm set after a refactorization), the metric is
// instead the diagonal of that state's J₂J₂ᵀ, G⁻¹ on the null space of the block, kept until the
// next factorization. Trailing variables of G that are decoupled (diagonal rows,
// e.g. contact forces with an ε‖f‖² cost) are factorized as a diagonal.
//
// No heap allocation after setup() in factorize/update_*/solve (tested at n = 72). Eigen's
// matrix–matrix kernels use stack blocks up to EIGEN_STACK_ALLOCATION_LIMIT (128 KB), so for
// n of several hundred the blocked steps (Cholesky, the first blocked add) may allocate inside
// Eigen; the per-iteration work never does.

#include "qp/active_set.hpp"
#include "qp/equality_block.hpp"
#include "qp/g_factor.hpp"
#include "qp/gi_updates.hpp"
#include "qp/kkt_check.hpp"
#include "qp/solver_types.hpp"
#include "qp/tiled_rows.hpp"

#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace frugal::qp {

class Solver;
namespace detail {
// Owns the solver of a transformed problem (see Solver::factorize); copied deeply.
struct InnerSolver {
  Solver* solver = nullptr;
  InnerSolver();
  ~InnerSolver();
  InnerSolver(const InnerSolver& other);
  InnerSolver& operator=(const InnerSolver& other);
  InnerSolver(InnerSolver&& other) noexcept;
  InnerSolver& operator=(InnerSolver&& other) noexcept;
};
}  // namespace detail

class Solver {
 public:
  // The dense work storage of the dual method (about fourteen n×n matrices of doubles for the n
  // coupled variables, see factorize) and the copies of C (2·m·n doubles) must each fit this
  // budget; beyond it setup or factorize throws std::invalid_argument saying so. For example
  // n ≤ 4376 coupled variables; at m = n, the copies of C alone allow n ≤ 11239.
  static constexpr std::int64_t kMaxDenseBytes = std::int64_t{2} << 30;
  // setup allocates the work storage at once when it needs at most this (n ≤ 544), else the first
  // factorization that uses it does.
  static constexpr std::int64_t kEagerEngineBytes = std::int64_t{32} << 20;
  Solver() = default;
  // Allocates every buffer for n variables and m general rows. May be called again to resize.
  // Throws std::invalid_argument for a setting out of its range (see Settings).
  void setup(int n, int m, const Settings& settings = {});
  const Settings& settings() const { return settings_; }
  // Validates (as setup does) and replaces the settings; they apply from the next solve (zero_row_tol,
  // proximal and proximal_epsilon from the next factorize/update).
  void update_settings(const Settings& settings);

  // O(n³ + mn²): G = LLᵀ, J = L⁻ᵀ and the products with C that the iterations use.
  // Returns NotSolved (ready to solve) or NonConvex when G is not positive definite; info().status
  // is set to the same.
  Status factorize(const Eigen::Ref<const Eigen::MatrixXd>& G, const Eigen::Ref<const Eigen::MatrixXd>& C);
  Status update_G(const Eigen::Ref<const Eigen::MatrixXd>& G);  // keep C, refactor G (and the products)
  Status update_C(const Eigen::Ref<const Eigen::MatrixXd>& C);  // keep the Cholesky of G, redo the products

  // Solves with the current factorization. Pass warm to start from that active set (e.g. a copy of
  // the previous active_set(), or &active_set() itself: it is read before being overwritten).
  // Equalities and fixed variables are always added, whatever warm says; warm entries whose side
  // has an infinite bound, all-zero rows and dependent ones are ignored; those that come out with
  // a negative multiplier are dropped; then the normal dual iterations continue. nullptr is a cold
  // start (from the unconstrained minimum with the equalities added).
  Status solve(const Eigen::Ref<const Eigen::VectorXd>& a, const Eigen::Ref<const Eigen::VectorXd>& l,
               const Eigen::Ref<const Eigen::VectorXd>& u, const Eigen::Ref<const Eigen::VectorXd>& xl,
               const Eigen::Ref<const Eigen::VectorXd>& xu, const std::vector<ActiveConstraint>* warm = nullptr);

  const Eigen::VectorXd& x() const { return x_; }
  const Info& info() const { return info_; }
  // The active set of the last solve, with multipliers; preallocated, valid until the next solve.
  const std::vector<ActiveConstraint>& active_set() const { return active_out_; }
  // The multipliers of the last solve as dense vectors: y (m) for the rows of C and z (n) for the
  // bounds, signed so that  G x + a = Cᵀy + z  at the optimum (as KKTResiduals): y_i ≥ 0 when row i
  // is held at its lower bound l_i, ≤ 0 at its upper bound u_i, either sign for an equality, 0 for an
  // inactive row; z_j likewise for xl_j and xu_j. In the caller's units. Filled from active_set() on
  // the first call after a solve (O(m + n), no allocation; the solve itself does not pay for them);
  // valid until the next solve. Not for concurrent first calls from several threads.
  const Eigen::VectorXd& row_multipliers() const;
  const Eigen::VectorXd& bound_multipliers() const;
  int n() const { return n_; }
  int m() const { return m_; }
  bool factorized() const { return factorized_; }

 private:
  // The parts (one file each): G's factor, C's tiled rows, the problem's bounds, the active set, the
  // GI linear algebra on it, the kept equality block, the final check. Constraint ids: 0..m-1 are
  // the rows of C, m..m+n-1 the bounds of x_0..x_{n-1} (active_set.hpp).
  enum class Start { Cold, FromList, FromState };
  // The solve (solver.cpp).
  Status run(const Eigen::VectorXd& a, Start start, const std::vector<ActiveConstraint>* warm);
  void reset_state();                                 // J = L⁻ᵀ (copied lazily), empty active set
  Status conclude(Status st, const Eigen::VectorXd& a);  // the honest check, with a second look (see solve)
  bool kkt_check(const Eigen::VectorXd& a);            // Info::kkt, kkt_relative, objective; true if optimal
  void finish(Status st);                              // Info and active_out_
  // The warm start (warm_start.cpp): from the requested active set to a dual feasible pair.
  void mark_targets(Start start, const std::vector<ActiveConstraint>* warm);
  // What every solve adds whatever the warm list says (mark_targets and warm_list_is_state must
  // agree): a row whose bounds meet (not an all-zero row), a variable whose bounds meet.
  bool row_is_equality(int i) const { return (rows_.row_norm(i) > 0) & (bounds_.l[i] == bounds_.u[i]); }
  bool var_is_fixed(int j) const { return bounds_.xl[j] == bounds_.xu[j]; }
  // Drift guard: J is rebuilt from L⁻ᵀ after many rank-one changes.
  bool drift_reset_due() const { return gi_.changes_since_reset() > 20 * n_; }
  // True when warm names exactly the stored active set (in its order), which is still valid for the
  // current bounds: the common case of a controller passing back active_set() with frozen matrices.
  // Marking targets and the keep/drop/add pass would then change nothing and are skipped.
  bool warm_list_is_state(const std::vector<ActiveConstraint>& warm) const;
  bool warm_phase(const Eigen::VectorXd& a, bool change_set);  // false when the iteration cap was hit
  bool change_active_set();                           // drops and adds towards target_
  int add_block(int k);                               // adds to_add_[0..k) to an empty active set
  bool restore_dual_feasibility(const Eigen::VectorXd& a);  // solves on the set, drops negative multipliers
  void solve_on_active_set(const Eigen::VectorXd& a); // x, multipliers of the equality-constrained QP on the set
  // With J in float (refinement.cpp): x and the multipliers on the active set refined in double.
  void refine_on_active_set(const Eigen::VectorXd& a);
  // The dual loop (dual_loop.cpp): select a violated constraint, step towards it (ratio test: a
  // partial step drops an active constraint, a full one takes the new one).
  Status dual_loop();
  int select_violated(int& side);                     // the constraint to add next and its side, or −1
  void mark_live_blocks();                            // row_block_live_ from eligible_scale_
  bool revive_skipped(const Eigen::VectorXd& pick, double tol);  // violated skipped inequalities: eligible again
  int ratio_test(int q, double& t_dual);              // the first active inequality to reach λ = 0, and its step
  void project(int id, int sign);                     // gi_.d() = Jᵀn for constraint id's side sign
  void take(int id, int sign, bool eq, double multiplier);  // bookkeeping of a constraint gi_ just added
  void drop_constraint(int k, bool rotate_d);
  void selection_scales();                            // scale_diag_ from diag(G) and C
  void reduced_selection_scales();                    // scale_reduced_ from the rows of J₂ (after a block add)
  double normal_dot(int id, int sign, const Eigen::VectorXd& v) const;
  void compute_Cx(TiledRows::Blocks which = TiledRows::Blocks::All);  // Cx_ = C x_ from the tiles
  // Factorization (solver.cpp).
  void matrices_changed();                            // after factorize, update_G, update_C, setup
  double engine_bytes(int n) const;                  // with the settings' factor_precision
  void allocate_engine();
  void release_engine();
  bool matrices_out_of_band() const;
  int count_separable() const;
  bool transform_needed() const;
  bool factorize_transformed(const Eigen::Ref<const Eigen::MatrixXd>& G, const Eigen::Ref<const Eigen::MatrixXd>& C);
  Status solve_transformed(Status st, const std::vector<ActiveConstraint>* warm);
  void check_matrix(const Eigen::Ref<const Eigen::MatrixXd>& M, int rows, int cols, const char* name) const;

  Settings settings_;
  bool engine_allocated_ = false;  // the n×n storage of the parts (setup when small, else the first factorize)
  // The transformed path (factorize_transformed): separable variables in closed form, the others
  // (core_var_, in order; core_index_ maps back, −1 for a separable one) as a problem of their own,
  // scaled by D = col_scale_ (core variables), E = row_scale_ and σ = obj_scale_, solved by the inner solver.
  bool allow_transform_ = true;  // false for the inner solver itself
  bool transformed_ = false;
  detail::InnerSolver inner_;
  std::vector<int> core_var_, core_index_;
  Eigen::VectorXd col_scale_, row_scale_;
  double obj_scale_ = 1.0;
  Eigen::MatrixXd core_G_, core_C_;
  Eigen::VectorXd core_a_, core_l_, core_u_, core_xl_, core_xu_;
  std::vector<ActiveConstraint> core_warm_;
  int n_ = 0, m_ = 0;
  bool factorized_ = false;
  Eigen::VectorXd x_;
  Info info_;
  std::vector<ActiveConstraint> active_out_;
  void fill_dense_multipliers() const;
  mutable Eigen::VectorXd row_mult_, bound_mult_;  // the dense multipliers (row_multipliers), filled on request
  mutable bool dense_mult_filled_ = false;

  // The parts.
  GFactor factor_;          // G = LLᵀ, J0 = L⁻ᵀ, G's diagonal and dense block (copies: callers may pass temporaries)
  TiledRows rows_;          // C: its transpose, nonzero tiles, row norms
  ProblemBounds bounds_;    // l, u, xl, xu of the current solve
  Eigen::VectorXd a_;       // the linear term of the current solve
  ActiveSet active_;
  GIUpdates gi_;            // J, R, R⁻¹ on the active set; survives a solve
  EqualityBlock eq_block_;
  KktCheck kkt_;

  // Selection of the constraint to add: among the violated ones, the farthest in a metric (solver.hpp).
  Eigen::VectorXd scale_diag_;     // m+n, 1/‖c‖ in the metric diag(G)⁻¹ (1/√G_jj·… for bound j: √G_jj)
  Eigen::VectorXd scale_reduced_;  // m+n, the same in the metric diag(J₂J₂ᵀ) of the state a block add left
  bool scales_valid_ = false;      // scale_diag_ is up to date with the factorization
  bool reduced_valid_ = false;     // scale_reduced_ is, from a block add under this factorization; the dual
                                   // loop (during which it never changes) then ranks by it, else by scale_diag_
  Eigen::VectorXd metric_diag_;    // n, the metric's diagonal while the scales are computed
  Eigen::VectorXd eligible_scale_; // m+n, the scale in use, 0 for an active or skipped constraint (dual loop)
  Eigen::VectorXd violation_score_;  // m+n, eligible scale · violation beyond the tolerance
  std::vector<unsigned char> row_block_live_;  // row block b of C holds a constraint the dual loop may add
  bool cx_partial_ = false;        // the dual loop's last Cx_ skipped the blocks that are not live
  bool cx_current_ = false;        // Cx_ = C·x_ on the blocks of the dual loop's last selection (all unless
                                   // cx_partial_): the final check then completes it instead of redoing it
  Eigen::VectorXd Cx_;             // m, C·x (in the dual loop, only of the live blocks)
  // Warm start and the dual loop's state.
  Eigen::VectorXd a_eff_, x_prox_;   // proximal mode: a − εx_k and x_k
  std::vector<signed char> target_;  // m+n, the warm target side (0 none, ±1, 2 equality, 3 ignored)
  bool ignored_marks_ = false;       // target_ holds marks of redundant constraints from the last run
  bool strict_dependent_ = false;    // this dual loop skips dependent inequalities for rounding only
  bool certificate_ok_ = false;      // the last Infeasible came with a certificate that checks out
  bool exact_bounds_ = false;        // a second look: solve_on_active_set keeps x exactly on active bounds
  double masked_scale_ = 0;          // and the largest multiplier before the active bounds' a_j are added
  bool state_valid_ = false;         // gi_ and active_ match the current factorization
  int iterations_ = 0;
  // Workspace.
  Eigen::VectorXd active_rhs_;       // n, right-hand side of each active constraint (sign·cᵀx ≥ rhs)
  Eigen::VectorXd a_masked_;         // n, a without the active bounds' entries (a second look)
  Eigen::VectorXd x_before_step_;    // n, x before a dual step (restored when the step overflows)
  Eigen::VectorXd ratios_;           // n, the ratio test's λ_k / r_k
  Eigen::VectorXd certificate_sum_;  // n, Σ yᵢnᵢ of a Farkas certificate
  std::vector<int> to_add_;          // m+n, constraints waiting to be added, equalities first
  std::vector<int> taken_;           // n, which of to_add_ a block add took
  Eigen::VectorXd refine_residual_;  // n, (G + εI)x + a − Nλ in a refinement step
  Eigen::VectorXd refine_rhs_;       // n, the active constraints' rhs − normalᵀx
  Eigen::VectorXd refine_dx_;        // n, the correction of x
  Eigen::VectorXd refine_dmult_;     // n, the correction of the multipliers
};

// Convenience: KKT residuals of (x, active set) for the problem, independent of the solver's internals.
KKTResiduals kkt_residuals(const Eigen::Ref<const Eigen::MatrixXd>& G, const Eigen::Ref<const Eigen::VectorXd>& a,
                           const Eigen::Ref<const Eigen::MatrixXd>& C, const Eigen::Ref<const Eigen::VectorXd>& l,
                           const Eigen::Ref<const Eigen::VectorXd>& u, const Eigen::Ref<const Eigen::VectorXd>& xl,
                           const Eigen::Ref<const Eigen::VectorXd>& xu, const Eigen::Ref<const Eigen::VectorXd>& x,
                           const std::vector<ActiveConstraint>& active);

}  // namespace frugal::qp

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

#include <Eigen/Core>
#include <cstdint>
#include <string_view>
#include <vector>

namespace frugal::qp {

enum class Status {
  Optimal,           // every KKT residual is small against the problem's scale (Info::kkt_relative)
  Infeasible,        // the constraints admit no point: a Farkas certificate from the dual ray, checked
  MaxIterations,     // Settings::max_iterations reached; x is the last primal iterate
  NonConvex,         // G not positive definite (Cholesky failed)
  NumericalFailure,  // lost precision: an outcome the residuals or the certificate did not confirm,
                     // even after a second look; x is the last finite iterate, Info has the residuals
  NotSolved,         // nothing solved yet: after setup, and after a successful factorize/update
};
inline constexpr int kStatusCount = 6;  // the number of Status values
// "optimal", "infeasible", "max_iterations", "non_convex", "numerical_failure", "not_solved"
std::string_view to_string(Status s);

// Every field has a valid range, checked by Solver::setup and Solver::update_settings
// (std::invalid_argument naming the field, its value and the range).
struct Settings {
  int max_iterations = 1000;        // ≥ 1        // active-set changes (adds + drops) per solve, see Info::iterations
  double feasibility_tol = 1e-9;    // ≥ 0: a constraint counts as violated above this (scaled by row norm):
                                    // looser values accept small violations and stop earlier
  double zero_row_tol = 1e-14;      // ≥ 0: rows of C with a smaller norm (in the caller's units) are skipped
                                    // as all-zero; 0 keeps every nonzero row (tiny ones are equilibrated)
  double dependency_tol = 1e-12;    // ≥ 0: ‖d₂‖ ≤ this·max(1, ‖d‖) in the add step counts as linear dependence
  double dependent_residual_tol = 1e-7;  // ≥ 0: a constraint dependent on the active set and violated by ≤ this·(size
                                         // of its terms: max(1, |bound|, ‖row‖·‖x‖∞)) is redundant (rounding);
                                         // an inequality skipped so but violated at the end gets a second
                                         // pass, in which inequalities are skipped for ≤ 1e-12·terms only
                                         // (not in proximal mode, where the skip stays as it is)
  // Optimal only when the final KKT residuals confirm it, each against the problem's own scale (see
  // Info::kkt_relative); otherwise NumericalFailure, after a second look (see solve).
  double stationarity_check_tol = 1e-6;  // > 0: for ‖Gx + a − Cᵀy − z‖∞ and the multipliers' signs
  double primal_check_tol = 1e-6;        // > 0: for each constraint's violation beyond feasibility_tol·‖row‖
                                         // and the active constraints' slacks
  // Equilibration: when a nonzero G_jj or a row norm of C leaves [2^-64, 2^64], the problem is
  // solved scaled (Ruiz on [G Cᵀ; C 0] for variables and rows, then the objective, by powers of two),
  // with x, the multipliers, the residuals and the status reported in the caller's units; inside
  // that range the scaling is the identity and costs nothing. Tolerances then apply to the scaled
  // problem (feasibility_tol to the scaled variables), the final check to the caller's.
  bool equilibrate = true;
  // Proximal mode for PSD G: factorizes G + εI and solves by outer iterations
  // x_{k+1} = argmin ½xᵀGx + aᵀx + ε/2‖x − x_k‖² (i.e. a − εx_k with G + εI), x_0 = 0, each warm
  // started from the previous active set. Takes effect at the next factorize/update_G.
  bool proximal = false;
  double proximal_epsilon = 1e-6;   // > 0
  int proximal_max_outer = 200;     // ≥ 1
  double proximal_tol = 1e-10;      // ≥ 0: stop outer iterations (from the second on) when ‖x_{k+1} − x_k‖∞ ≤ this·max(1, ‖x‖∞),
  double proximal_stationarity_tol = 1e-9;  // ≥ 0: or when ε‖x_{k+1} − x_k‖∞, the original problem's stationarity
                                            // residual, is ≤ this·max(1, ‖a‖∞) (whether or not the active set changed)
};

// Identifies one constraint: general row i of C (kind Row) or variable bound j (kind Bound),
// and which side is active (Lower/Upper; equalities and fixed variables use Equal).
struct ActiveConstraint {
  enum class Kind : std::uint8_t { Row, Bound } kind;
  enum class Side : std::uint8_t { Lower, Upper, Equal } side;
  int index;
  double multiplier;  // ≥ 0 for inequalities at the optimum (sign convention: λ ≥ 0 means the bound pushes inward)
  // Signed multipliers as used in KKTResiduals: Lower and Equal contribute +multiplier·c (c = row i
  // of C or e_j), Upper contributes −multiplier·c, so that G x + a = Σ ±multiplier·c at the optimum.
  // For Equal the multiplier has either sign. Complementarity uses the slack of the named side.
};

struct KKTResiduals {
  double stationarity = 0;      // ‖G x + a − Cᵀ y − z‖∞ with y, z the signed multipliers
  double primal = 0;            // max violation of l ≤ Cx ≤ u and xl ≤ x ≤ xu
  double complementarity = 0;   // max |λ_i · slack_i| over active constraints (inf when the product overflows)
  double dual_sign = 0;         // max violation of the sign of the multipliers (0 when all signs are right)
};

struct Info {
  Status status = Status::NotSolved;
  int iterations = 0;           // active-set changes in the last solve: every add and drop, including
                                // the equalities and warm-set constraints (over all outer iterations
                                // in proximal mode). A warm start whose set is already in the stored
                                // state adds nothing.
  int active_set_size = 0;
  double factorize_time_us = 0; // wall time of the last factorize/update
  double solve_time_us = 0;     // wall time of the last solve
  double objective = 0;         // ½xᵀGx + aᵀx (without any constant); ±inf when it exceeds the double
                                // range, never NaN
  KKTResiduals kkt;             // computed by every solve (cheap: O(mn)), in the caller's units
  // The same residuals against the problem's own scale, as compared with the check tolerances of
  // Settings, variable by variable and constraint by constraint (no absolute floor): stationarity
  // max_j |(Gx + a − Cᵀy − z)_j| / (|a_j| + |(Gx)_j| + (|C|ᵀ|y|)_j + |z_j| + max|G_jj|·‖x‖∞), the size
  // of the terms that cancel in component j; dual_sign max −λ_k‖n_k‖₂ over ‖a‖∞ + ‖Gx‖∞ + ‖z‖∞ +
  // max|G_jj|·‖x‖∞; primal max over the constraints of the
  // violation beyond (feasibility_tol + 64ε‖x‖∞)·‖row‖₂ over (‖row‖₂·‖x‖∞ + violation) (a bound's
  // row is e_j); complementarity max over the active constraints with λ ≠ 0 of the |slack| beyond
  // the same allowance over (‖row‖₂·‖x‖∞ + |slack|).
  KKTResiduals kkt_relative;
};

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
  int n() const { return n_; }
  int m() const { return m_; }
  bool factorized() const { return factorized_; }

 private:
  // Internal constraint ids: 0..m-1 are the rows of C, m..m+n-1 the bounds of x_0..x_{n-1}.
  // An active constraint k has id act_id_[k] and orientation act_sign_[k] (+1: normal +c, bound
  // from below; -1: normal -c, bound from above), so that it reads  act_sign·cᵀx ≥ b  (or = b).
  enum class Start { Cold, FromList, FromState };
  Status run(const Eigen::VectorXd& a, Start start, const std::vector<ActiveConstraint>* warm);
  void reset_state();                                 // J = L⁻ᵀ (copied lazily), empty active set
  void materialize_J();                               // the pending copy of J = L⁻ᵀ, if any
  void mark_targets(Start start, const std::vector<ActiveConstraint>* warm);
  // What every solve adds whatever the warm list says (mark_targets and warm_list_is_state must
  // agree): a row whose bounds meet (not an all-zero row), a variable whose bounds meet.
  bool row_is_equality(int i) const { return (row_norm_[i] > 0) & (l_[i] == u_[i]); }
  bool var_is_fixed(int j) const { return xl_[j] == xu_[j]; }
  // Drift guard: J is rebuilt from L⁻ᵀ after many rank-one changes.
  bool drift_reset_due() const { return changes_since_reset_ > 20 * n_; }
  // True when warm names exactly the stored active set (in its order), which is still valid for the
  // current bounds: the common case of a controller passing back active_set() with frozen matrices.
  // Marking targets and the keep/drop/add pass would then change nothing and are skipped.
  bool warm_list_is_state(const std::vector<ActiveConstraint>& warm) const;
  bool warm_phase(const Eigen::VectorXd& a, bool change_set);  // false when the iteration cap was hit
  bool change_active_set();                           // drops and adds towards target_
  bool restore_dual_feasibility(const Eigen::VectorXd& a);  // solves on the set, drops negative multipliers
  void solve_on_active_set(const Eigen::VectorXd& a); // x, u of the equality-constrained QP on the active set
  Status dual_loop();                                 // Goldfarb–Idnani iterations
  bool revive_skipped(const Eigen::VectorXd& pick, double tol);  // violated skipped inequalities: eligible again
  void compute_d(int id, int sign);                   // d = Jᵀ n
  bool add_constraint(int id, int sign, bool eq, double multiplier);  // false when dependent
  void reflector(int nq, double d2n, double& alpha, double& beta);  // v = d₂ − αe₁ into tmp_
  void record_added(int id, int sign, bool eq, double multiplier, double alpha, bool r_valid);
  void step_and_reflect(int q, double t, double alpha, double beta);  // z, x += tz, J₂ reflected: one pass
  void extend_inverse(int q, bool r_valid);           // column q of R⁻¹ after R gained column q
  void drop_constraint(int k, bool rotate_d);
  void place_active(int pos, int id, int sign, bool eq, double multiplier);
  int add_block(int k);                               // adds cand_[0..k) to an empty active set
  void matrices_changed();                            // after factorize, update_G, update_C, setup
  void save_eq_block(int next, int added);
  bool eq_cache_valid(int next) const;
  int restore_eq_block();
  void j0t_times(const Eigen::Ref<const Eigen::MatrixXd>& M, Eigen::Ref<Eigen::MatrixXd> out) const;
  void j0_times(const Eigen::Ref<const Eigen::MatrixXd>& M, Eigen::Ref<Eigen::MatrixXd> out) const;  // M lower trapezoidal
  void selection_scales();                            // pick_scale_ from diag(G) and C
  void reduced_selection_scales();                    // pick_reduced_ from the rows of J₂ (after a block add)
  double normal_dot(int id, int sign, const Eigen::VectorXd& v) const;
  enum class CxBlocks { All, Live, Dead };            // which row blocks compute_Cx covers (see cx_live_)
  void compute_Cx(CxBlocks which = CxBlocks::All);    // Cx_ = C x_ from the tiles
  void pack_tiles(const Eigen::Ref<const Eigen::MatrixXd>& C);
  double rhs(int id, int sign, bool eq) const;
  double lower(int id) const { return id < m_ ? l_[id] : xl_[id - m_]; }  // constraint id's lower bound
  double upper(int id) const { return id < m_ ? u_[id] : xu_[id - m_]; }
  Status conclude(Status st, const Eigen::VectorXd& a);  // the honest check, with a second look (see solve)
  bool kkt_check(const Eigen::VectorXd& a);            // Info::kkt, kkt_relative, objective; true if optimal
  double objective_value(const Eigen::VectorXd& a, double x_inf) const;  // overflow-safe, needs Gx_
  bool infeasibility_certified(int p, int psign, bool peq);  // checks the Farkas certificate of the dual ray
  void finish(Status st);                              // Info and active_out_
  void decoupled_split(const Eigen::Ref<const Eigen::MatrixXd>& G);  // g_diag_, g_max_, dense_
  bool factorize_G(const Eigen::Ref<const Eigen::MatrixXd>& G);        // the Cholesky with inverses, J0
  static double engine_bytes(int n);
  void allocate_engine();
  void release_engine();
  bool matrices_out_of_band() const;
  int count_separable() const;
  bool transform_needed() const;
  bool factorize_transformed(const Eigen::Ref<const Eigen::MatrixXd>& G, const Eigen::Ref<const Eigen::MatrixXd>& C);
  Status solve_transformed(Status st, const std::vector<ActiveConstraint>* warm);
  void products_C(const Eigen::Ref<const Eigen::MatrixXd>& C);  // tiles, Cᵀ, row norms
  void row_squares(const double* w, double* out) const;  // out[i] = Σ_j C(i, j)² w_j, from the tiles
  void jt_times(const double* v, double* out) const;  // out = Jᵀv
  void check_matrix(const Eigen::Ref<const Eigen::MatrixXd>& M, int rows, int cols, const char* name) const;

  // Buffers are sized in setup(); the n×n work matrices of the dual method there too when small
  // (engine_allocated_), else by the first factorize that uses them.
  Settings settings_;
  bool engine_allocated_ = false;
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

  // Data kept from factorize (copies, so that callers may pass temporaries).
  Eigen::VectorXd g_diag_;   // n, diagonal of the user's G (without any proximal ε)
  double g_max_ = 0;         // max |G_jj|: the scale of Gx in kkt_check
  Eigen::MatrixXd Ct_;       // n×m, Cᵀ: column i is row i of C, contiguous (zeros kept, see pack_tiles)
  // C's nonzero tiles of kTile rows × 1 column, block of rows by block of rows: tiles
  // tile_start_[b]..tile_start_[b+1] of row block b, column tile_col_[t], values at kTile·t; the
  // zero tiles likewise in zero_start_, zero_col_ (to check that the pattern still holds).
  static constexpr int kTile = 8;
  using Tile = Eigen::Matrix<double, kTile, 1>;
  int row_blocks() const { return (m_ + kTile - 1) / kTile; }
  std::vector<int> tile_start_, tile_col_, zero_start_, zero_col_;
  std::vector<unsigned char> cx_live_;  // row block b holds a constraint the dual loop may add (see dual_loop)
  std::vector<unsigned char> col_used_; // column j of C has a nonzero tile (in the last pattern)
  bool cx_partial_ = false;             // the dual loop's last Cx_ skipped the blocks that are not live
  Eigen::VectorXd tile_val_;
  bool tiles_packed_ = false;
  Eigen::MatrixXd Lp_;       // Cholesky factor of G's dense block (+εI) in its lower triangle, padded (cholesky.hpp)
  Eigen::MatrixXd Gk_;       // n×n, G's leading dense_ × dense_ block as given (without ε), for Gx
  Eigen::MatrixXd J0_;       // L⁻ᵀ (upper triangular) in the leading n×n block; padded like Lp_
  Eigen::MatrixXd Linv_;     // L⁻¹ of the dense block (lower triangular, = J0ᵀ there), padded like Lp_
  int dense_ = 0;            // G's trailing n − dense_ variables are decoupled (diagonal rows): L, J0 diagonal there
  int j0_dense_ = -1;        // dense_ when J0_ was last cleared (its zeros outside the blocks are kept)
  double eps_factorized_ = 0;  // the proximal ε added to G's diagonal by the last factorization
  Eigen::VectorXd row_norm_; // m, ‖row i of C‖₂ (0 marks a skipped all-zero row)
  Eigen::VectorXd pick_scale_;  // m+n, 1/‖c‖ in the metric diag(G)⁻¹: ranks violated constraints
  Eigen::VectorXd pick_reduced_;  // m+n, the same in the metric diag(J₂J₂ᵀ) of the state a block add left
  bool scales_valid_ = false;     // pick_scale_ is up to date with the factorization
  bool reduced_valid_ = false;    // pick_reduced_ is, from a block add under this factorization; the dual
                                  // loop (during which it never changes) then ranks by it, else by pick_scale_
  Eigen::VectorXd elig_, score_;  // m+n, the scale in use or 0 (active, skipped) during the dual loop; scores
  // Problem vectors of the current solve.
  Eigen::VectorXd a_, l_, u_, xl_, xu_, a_eff_, xk_;
  // Goldfarb–Idnani state: J = L⁻ᵀQ, JᵀN_A = [R; 0]; it survives a solve so that the next warm
  // start from (nearly) the same active set costs a few O(n²) operations.
  Eigen::MatrixXd J_, R_;
  Eigen::MatrixXd Ri_;       // R⁻¹ in the leading q×q block (upper triangular, exact zeros below): kept
                             // up to date by every add and drop (O(q) and O(q²)), so that the solves
                             // with R and Rᵀ are matrix–vector products
  Eigen::VectorXd mult_;     // q multipliers of the active set (≥ 0 for inequalities)
  std::vector<int> act_id_;
  std::vector<signed char> act_sign_, act_eq_;
  std::vector<int> active_pos_;      // m+n, position in the active set or -1
  std::vector<signed char> target_;  // m+n, the warm target side (0 none, ±1, 2 equality, 3 ignored)
  bool ignored_marks_ = false;       // target_ holds marks of redundant constraints from the last run
  bool strict_dependent_ = false;    // this dual loop skips dependent inequalities for rounding only
  bool certificate_ok_ = false;      // the last Infeasible came with a certificate that checks out
  bool exact_bounds_ = false;        // a second look: solve_on_active_set keeps x exactly on active bounds
  double masked_scale_ = 0;          // and the largest multiplier before the active bounds' a_j are added
  int q_ = 0;
  bool state_valid_ = false;         // J_, R_ match the current factorization
  bool j_is_j0_pending_ = false;     // J_ should be J0 (reset) but is not copied yet: a block add writes it whole
  int changes_since_reset_ = 0;      // rounding drift guard: rebuild J from L⁻ᵀ now and then
  int iterations_ = 0;
  // Workspace.
  Eigen::VectorXd d_, z_, r_, w_, y_, xprev_, Cx_, Gx_, bA_, tmp_;
  Eigen::MatrixXd Nb_, Bb_, V_, T_;  // blocked adds: normals then J0V, JᵀN then J0VT, Householder vectors, WY T
  // The equality block of cold starts under the current factorization (save_eq_block).
  Eigen::MatrixXd eq_J_, eq_R_, eq_Ri_;
  Eigen::VectorXd eq_pick_;
  std::vector<int> eq_ids_, eq_act_;  // the candidates add_block was given; the ones it added
  int eq_next_ = 0, eq_added_ = 0;
  double eq_dependency_tol_ = 0;
  int eq_blocks_ = 0;                 // equality-only blocks added under this factorization
  bool eq_cached_ = false;
  Eigen::VectorXd rowbuf_;
  std::vector<int> cand_;            // m+n, constraints waiting to be added (finish: the active rows)
};

// Convenience: KKT residuals of (x, active set) for the problem, independent of the solver's internals.
KKTResiduals kkt_residuals(const Eigen::Ref<const Eigen::MatrixXd>& G, const Eigen::Ref<const Eigen::VectorXd>& a,
                           const Eigen::Ref<const Eigen::MatrixXd>& C, const Eigen::Ref<const Eigen::VectorXd>& l,
                           const Eigen::Ref<const Eigen::VectorXd>& u, const Eigen::Ref<const Eigen::VectorXd>& xl,
                           const Eigen::Ref<const Eigen::VectorXd>& xu, const Eigen::Ref<const Eigen::VectorXd>& x,
                           const std::vector<ActiveConstraint>& active);

}  // namespace frugal::qp

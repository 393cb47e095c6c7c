#pragma once
// The value types of frugal::qp's interface (solver.hpp): the status of a solve, the settings, an
// active constraint, the KKT residuals and the solve's information.
#include <cstdint>
#include <string_view>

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

// The storage of the matrix J = L⁻ᵀQ that every iteration of a solve reads and updates (and of the
// kept equality block's copy of it), see Settings::factor_precision.
enum class FactorPrecision : std::uint8_t { Double, Single };
std::string_view to_string(FactorPrecision p);  // "double", "single"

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
  // Double or Single: with Single, J (the dual method's L⁻ᵀQ, read by every iteration and carried
  // from solve to solve under frozen matrices) and the kept equality block's copy of it are stored in
  // float, half the bytes; every product converts to double and accumulates in double. Double stays:
  // the Cholesky factorization and L⁻ᵀ itself, R and R⁻¹, the step, the rates and the ratio test, the
  // selection, the copies of G and C and the final check. The solution on the final active set is
  // refined in double (iterative refinement against G and C, with the float J as the solver of each
  // correction), so Optimal means what it means in double: the final check in the caller's units
  // confirms it, or the status is NumericalFailure. Takes effect at the next factorize/update.
  FactorPrecision factor_precision = FactorPrecision::Double;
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

}  // namespace frugal::qp

// Iterative refinement of the solution on the active set, for a solver whose J is stored in float
// (Settings::factor_precision). With J = L⁻ᵀQ held to float accuracy, the closed-form solve on the
// active set (gi_updates.hpp) is the exact solve of a nearby problem, off by about the float
// rounding times the condition of L. Each step computes the residuals of the equality-constrained QP
// on the active set in double, against the solver's double copies of G and C,
//   s = (G + εI)x + a − Σ_k λ_k n_k,   p_k = b_k − n_kᵀx,
// and solves for the correction with the same float J: (dx, dλ) is the solution on the active set
// of the QP with linear term s and right-hand sides p. The error shrinks by that same factor per
// step, so a few steps reach double accuracy on a well-conditioned G, and the final check in the
// caller's units then decides, as in double.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"  // (GCC 12's false positives in Eigen's AVX-512 code)
#include "qp/kernels.hpp"
#include "qp/solver.hpp"

#include <limits>

namespace frugal::qp {

void Solver::refine_on_active_set(const Eigen::VectorXd& a) {
  constexpr int kMaxSteps = 3;
  constexpr double kSettled = 4 * std::numeric_limits<double>::epsilon();  // relative to ‖x‖∞
  const int q = active_.size();
  Eigen::VectorXd& mult = active_.multipliers();
  Eigen::VectorXd &s = refine_residual_, &p = refine_rhs_, &dx = refine_dx_, &dmult = refine_dmult_;
  double last = std::numeric_limits<double>::infinity();
  for (int step = 0; step < kMaxSteps; ++step) {
    factor_.times(x_, s);
    s += factor_.epsilon() * x_ + a;
    for (int k = 0; k < q; ++k) {
      const int id = active_.id(k), sign = active_.sign(k);
      const double signed_mult = sign * mult[k];
      if (id < m_) {
        const auto row = rows_.row_vector(id);
        s.noalias() -= signed_mult * row;
        p[k] = bounds_.rhs(id, sign, active_.is_equality(k)) - sign * row.dot(x_);
      } else {
        s[id - m_] -= signed_mult;
        p[k] = bounds_.rhs(id, sign, active_.is_equality(k)) - sign * x_[id - m_];
      }
    }
    gi_.solve_on_active_set(q, p.data(), s, false, dx, dmult);
    const double size = dx.lpNorm<Eigen::Infinity>();
    // A correction that is not finite or does not shrink (G too ill-conditioned for float J) is not
    // taken: the check then reports what the last point is worth.
    if (!(size < last) || !kernels::all_finite(dmult.data(), q)) break;
    x_ += dx;
    mult.head(q) += dmult.head(q);
    last = size;
    if (size <= kSettled * x_.lpNorm<Eigen::Infinity>()) break;
  }
  active_.clamp_inequality_multipliers();
  cx_current_ = false;  // (x moved since the dual loop's last C·x)
}

}  // namespace frugal::qp

#pragma once
// The final check of a solve: the KKT residuals of (x, active set) in absolute terms and against the
// problem's own scale, which decide whether the solver may claim Optimal; and the check of the
// Farkas certificate behind an Infeasible.
#include "qp/active_set.hpp"
#include "qp/g_factor.hpp"
#include "qp/solver_types.hpp"
#include "qp/tiled_rows.hpp"

#include <Eigen/Core>
#include <vector>

namespace frugal::qp {

// What the check reads: the user's G (without ε) and C, the bounds, the linear term, the primal
// point x with C·x, and the active set with its multipliers.
struct KktPoint {
  const GFactor& G;
  const TiledRows& C;
  const ProblemBounds& bounds;
  const ActiveSet& active;
  const Eigen::VectorXd& a;
  const Eigen::VectorXd& x;
  const Eigen::VectorXd& Cx;
};

class KktCheck {
 public:
  void setup(int n, int m);
  // Writes info.kkt, info.kkt_relative and info.objective; true when the relative residuals are
  // within the check tolerances of settings (see Info::kkt_relative for their definitions).
  bool check(const KktPoint& p, const Settings& settings, Info& info);
  // G·x of the last check (the user's G).
  const Eigen::VectorXd& Gx() const { return Gx_; }

 private:
  Eigen::VectorXd Gx_;
  Eigen::VectorXd residual_;        // G x + a − Cᵀy − z
  Eigen::VectorXd floor_terms_;     // the size of the terms of each component: |z_j| + (|C|ᵀ|y|)_j
  std::vector<int> active_rows_;    // the active rows of C and their signed multipliers,
  Eigen::VectorXd active_row_mult_; // gathered for Cᵀy
};

// ½xᵀGx + aᵀx = x·(½Gx + a), finite or ±inf when it exceeds the double range, never NaN.
double objective_value(const Eigen::VectorXd& x, const Eigen::VectorXd& Gx, const Eigen::VectorXd& a, double x_inf);

// The dual loop found constraint p (side psign) violated and linearly dependent on the active normals
// with no inequality multiplier to decrease, the rates r = R⁻¹d₁ of the active multipliers at hand.
// Whether y = e_p − Σ r_k e_k is a Farkas certificate that checks out on the stored normals and bounds
// (not on the factorization). sum is scratch of n entries.
bool farkas_certificate_holds(int p, int psign, bool peq, const Eigen::VectorXd& rates, const ActiveSet& active,
                              const TiledRows& C, const ProblemBounds& bounds, Eigen::VectorXd& sum);

}  // namespace frugal::qp

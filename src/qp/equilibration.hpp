#pragma once
// Ruiz equilibration of a QP's matrices by powers of two (exact scalings: the scaled problem has
// the same solution, scaled back without rounding).
#include <Eigen/Core>

namespace frugal::qp {

// 2^-⌊log2(v)/2⌋: about 1/√v, a power of two; 1 for v ≤ 0, +inf or NaN.
double inverse_sqrt_pow2(double v);

// Scales [G Cᵀ; C 0] in place: variables by D (G ← DGD, C ← CD), rows by E (C ← EC), so that every
// column and row of the scaled matrix has its largest magnitude in [1/2, 2) or so (each pass halves
// the exponent of each imbalance; at most 40 passes), then the objective by σ (G ← σG) so that
// max |G_jj| ∈ [1, 2). D, E, σ are powers of two. The scaled problem in y = D⁻¹x has multipliers
// ỹ = σE⁻¹y for the rows and z̃ = σDz for the bounds.
void ruiz_equilibrate(Eigen::MatrixXd& G, Eigen::MatrixXd& C, Eigen::VectorXd& D, Eigen::VectorXd& E, double& sigma);

}  // namespace frugal::qp

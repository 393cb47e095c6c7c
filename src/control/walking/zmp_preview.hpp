#pragma once
// The CoM reference of walking: ZMP preview control on the cart-table model (Kajita et al., 2003),
// with its optimal gains from the discrete algebraic Riccati equation solved at start-up. The
// equations are in docs/walking.md; in short, per horizontal axis, sampled at T with the CoM jerk
// u piecewise constant:
//   x = [c; ċ; c̈],  x_{k+1} = A x_k + B u_k,  p_k = C x_k = c_k − (z_c/g) c̈_k   (the cart-table ZMP)
// The controller acts on the jerk increment Δu_k = u_k − u_{k−1} with the tracking error
// e_k = p_k − p*_k in its state X_k = [e_k; x_k − x_{k−1}] (so it has integral action):
//   X_{k+1} = Ã X_k + B̃ Δu_k − ẽ₁ (p*_{k+1} − p*_k),   Ã = [1 CA; 0 A],  B̃ = [CB; B]
// and minimizes Σ Q e_k² + R Δu_k² with the reference known N samples ahead (constant after):
//   Δu_k = −K X_k + Σ_{j=1..N} f_j (p*_{k+j} − p*_{k+j−1})
//   K = S⁻¹ B̃ᵀ P Ã,  f_j = S⁻¹ B̃ᵀ (Ã − B̃K)ᵀ^(j−1) P ẽ₁,  S = R + B̃ᵀ P B̃,
// P the stabilizing solution of P = Q̃ + ÃᵀPÃ − ÃᵀPB̃ S⁻¹ B̃ᵀPÃ, Q̃ = diag(Q, 0, 0, 0).
// Eigen only.
#include <Eigen/Core>
#include <functional>
#include <vector>

#include "control/config_problem.hpp"
#include "control/tasks/com_task.hpp"

namespace frugal::control::walking {

struct PreviewConfig {
  double dt_s = 0.005;         // T: the preview's sampling period
  double horizon_s = 1.6;      // N·T: how far ahead the ZMP reference is seen
  double zmp_weight = 1.0;     // Q [1/m²] on the ZMP tracking error
  double jerk_weight = 1e-6;   // R [s⁶/m²] on the jerk increment
  double com_height_m = 0;     // z_c of the cart-table model; 0: the CoM's start height above the ground
};

// Ranges: dt_s in [1e-4, 0.05] s; horizon_s in [dt_s, 10] s with at most 10000 samples; the weights
// finite and > 0; com_height_m 0 or in [0.1, 5] m.
void check(const PreviewConfig& config, ConfigChecker checker);

// The stabilizing solution of the DARE  P = Q + AᵀPA − AᵀPB (R + BᵀPB)⁻¹ BᵀPA  by the structure-
// preserving doubling algorithm (quadratic convergence): A_{k+1} = A_k W⁻¹A_k,
// G_{k+1} = G_k + A_k W⁻¹G_k A_kᵀ, H_{k+1} = H_k + A_kᵀH_k W⁻¹A_k, W = I + G_k H_k, from
// A_0 = A, G_0 = B R⁻¹ Bᵀ, H_0 = Q; H_k → P.
struct DareSolution {
  Eigen::MatrixXd P;
  int iterations = 0;
  bool converged = false;   // ‖H_{k+1} − H_k‖ ≤ tol ‖H_{k+1}‖ within max_iterations
};
DareSolution solve_dare(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q,
                        const Eigen::MatrixXd& R, int max_iterations = 100, double tol = 1e-14);
// ‖Q + AᵀPA − AᵀPB (R + BᵀPB)⁻¹ BᵀPA − P‖_F / max(1, ‖P‖_F).
double dare_residual(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q,
                     const Eigen::MatrixXd& R, const Eigen::MatrixXd& P);

// One horizontal axis of the cart-table model at height z_c [m], gravity g [m/s²], sampled at dt [s].
struct CartTable {
  Eigen::Matrix3d A;
  Eigen::Vector3d B;
  Eigen::RowVector3d C;
  double dt = 0, z_c = 0, g = 0;
};
CartTable cart_table(double dt_s, double z_c_m, double g_mps2);

struct PreviewGains {
  CartTable model;
  double Q = 0, R = 0;
  Eigen::Matrix4d A_aug, P;       // Ã and the Riccati solution
  Eigen::Vector4d B_aug;          // B̃
  Eigen::RowVector4d K;           // on X = [e; Δx]
  Eigen::VectorXd f;              // f_1 … f_N, on the reference increments
  double dare_residual = 0;
  int dare_iterations = 0;
  int horizon() const { return static_cast<int>(f.size()); }
};
// Solves the DARE and forms K and f. Throws std::invalid_argument for a bad configuration or a
// height ≤ 0, std::runtime_error when the DARE does not converge.
PreviewGains preview_gains(const PreviewConfig& config, double com_height_m, double gravity_mps2);

// One axis of the preview controller driving the cart-table model, from rest at c0 (ZMP at c0).
class PreviewAxis {
 public:
  PreviewAxis(const PreviewGains& gains, double c0);
  // One sample: window holds p*_k, p*_{k+1}, …, p*_{k+N} (N + 1 values). Returns the jerk u_k and
  // advances the state to x_{k+1}. No heap allocation.
  double step(const Eigen::Ref<const Eigen::VectorXd>& window);
  const Eigen::Vector3d& state() const { return x_; }  // [c, ċ, c̈] at the current sample
  double zmp() const { return gains_->model.C * x_; }

 private:
  const PreviewGains* gains_;
  Eigen::Vector3d x_, x_prev_;
  double u_prev_ = 0;
};

// The CoM reference of a whole walk, computed once at start-up: the preview controller on each
// horizontal axis over the ZMP reference, from rest at com_start, sampled at T over [0, duration]
// (the reference is held at its value at `duration` for the last window); the height stays at
// com_start.z. Between samples the CoM is the exact cubic of the constant jerk, so at(t) is C².
class ComTrajectory {
 public:
  ComTrajectory(const PreviewGains& gains, const Eigen::Vector3d& com_start,
                const std::function<Eigen::Vector2d(double)>& zmp_reference, double duration_s);
  PointReference at(double t) const;                  // position, velocity, acceleration (world)
  Eigen::Vector2d model_zmp(double t) const;          // c − (z_c/g) c̈ of the cart-table model
  Eigen::Vector2d zmp_reference(double t) const;      // p* sampled at the preceding sample
  double duration_s() const { return duration_; }
  double dt_s() const { return dt_; }

 private:
  double dt_, duration_, z_, height_, g_;
  std::vector<Eigen::Matrix<double, 3, 2>> x_;  // per sample: [c; ċ; c̈] of x and y
  std::vector<Eigen::Vector2d> u_, p_ref_;      // jerk, reference per sample
};

}  // namespace frugal::control::walking

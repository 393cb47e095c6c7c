// The ZMP preview controller: its Riccati solver against a closed form and its residual, its gains
// against the batch optimum of the same finite-preview problem (an independent least-squares solve),
// and the cart-table ZMP tracking a walking reference, which fails without the preview gains.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <cmath>
#include <random>

#include "control/walking/footstep_plan.hpp"
#include "control/walking/zmp_preview.hpp"

namespace frugal::control::walking {
namespace {

constexpr double kG = 9.81;
constexpr double kHeight = 0.93;

TEST(Dare, ScalarMatchesTheClosedForm) {
  // p = q + a²p − a²b²p²/(r + b²p)  ⇔  b²p² + (r − q b² − a² r) p − q r = 0, the positive root.
  for (const auto [a, b, q, r] : {std::array{1.1, 0.5, 2.0, 0.3}, std::array{0.5, 1.0, 1.0, 1.0}, std::array{1.0, 1e-3, 1.0, 1e-6}}) {
    const double beta = r - q * b * b - a * a * r;
    const double p = (-beta + std::sqrt(beta * beta + 4 * b * b * q * r)) / (2 * b * b);
    const DareSolution s = solve_dare(Eigen::MatrixXd::Constant(1, 1, a), Eigen::MatrixXd::Constant(1, 1, b),
                                      Eigen::MatrixXd::Constant(1, 1, q), Eigen::MatrixXd::Constant(1, 1, r));
    ASSERT_TRUE(s.converged);
    EXPECT_NEAR(s.P(0, 0), p, 1e-10 * p) << "a " << a << " b " << b;
  }
}

TEST(Dare, CartTableGainsSolveTheRiccatiEquationAndStabilize) {
  const PreviewGains g = preview_gains(PreviewConfig{}, kHeight, kG);
  EXPECT_EQ(g.horizon(), 320);  // 1.6 s at 5 ms
  EXPECT_LT(g.dare_residual, 1e-12);
  EXPECT_LT(g.dare_iterations, 40);  // doubling converges quadratically
  // The residual of an independent check: P satisfies the equation written out here.
  const double S = g.R + g.B_aug.dot(g.P * g.B_aug);
  const Eigen::RowVector4d BPA = g.B_aug.transpose() * g.P * g.A_aug;
  Eigen::Matrix4d Qa = Eigen::Matrix4d::Zero();
  Qa(0, 0) = g.Q;
  const Eigen::Matrix4d res = Qa + g.A_aug.transpose() * g.P * g.A_aug - BPA.transpose() * BPA / S - g.P;
  EXPECT_LT(res.norm(), 1e-9 * g.P.norm());
  EXPECT_TRUE(g.P.isApprox(g.P.transpose(), 1e-12));
  EXPECT_GT(Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d>(g.P).eigenvalues().minCoeff(), -1e-9 * g.P.norm());
  // The closed loop is stable, and the preview gains have decayed by the end of the horizon.
  const Eigen::Matrix4d Ac = g.A_aug - g.B_aug * g.K;
  const Eigen::Vector4cd poles = Eigen::EigenSolver<Eigen::Matrix4d>(Ac).eigenvalues();
  for (int i = 0; i < 4; ++i) EXPECT_LT(std::abs(poles[i]), 1.0) << poles[i];
  EXPECT_LT(std::abs(g.f[g.horizon() - 1]), 1e-2 * g.f.cwiseAbs().maxCoeff());
  // Integral action: a constant ZMP offset is removed (the e gain has the sign of a feedback).
  EXPECT_GT(g.K[0], 0);
}

// The preview law is the first move of the optimal plan over the preview window (the reference
// constant after it, the cost-to-go of the remaining state X_Nᵀ P X_N): solve that plan as one
// least-squares problem in Δu_0 … Δu_{N−1} and compare.
TEST(Preview, GainsGiveTheBatchOptimum) {
  PreviewConfig config;
  config.dt_s = 0.01;
  config.horizon_s = 1.0;
  const PreviewGains g = preview_gains(config, kHeight, kG);
  const int N = g.horizon();
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> unit(-1, 1);

  // A state reached by running the axis on some reference, then a random window.
  PreviewAxis axis(g, 0.02);
  Eigen::VectorXd window(N + 1);
  Eigen::Vector3d x_prev = axis.state();
  double u_prev = 0;
  for (int k = 0; k < 30; ++k) {
    for (int j = 0; j <= N; ++j) window[j] = 0.1 * std::sin(0.05 * (k + j));
    x_prev = axis.state();
    u_prev = axis.step(window);
  }
  for (int j = 0; j <= N; ++j) window[j] = 0.05 * unit(rng) + (j > N / 2 ? 0.1 : 0);
  Eigen::Vector4d X0;
  X0(0) = g.model.C * axis.state() - window[0];
  X0.tail<3>() = axis.state() - x_prev;
  const double du_preview = axis.step(window) - u_prev;

  // X_i = Φ_i X_0 + Γ_i Δu + c_i, with w_l = −ẽ₁ (p*_{l+1} − p*_l).
  Eigen::MatrixXd rows = Eigen::MatrixXd::Zero(N + 4 + N, N);
  Eigen::VectorXd rhs = Eigen::VectorXd::Zero(N + 4 + N);
  Eigen::Vector4d c = X0;              // free response (with the reference's increments)
  Eigen::MatrixXd Gam = Eigen::MatrixXd::Zero(4, N);
  const Eigen::Matrix4d L = g.P.llt().matrixU();  // P = LᵀL
  for (int i = 1; i <= N; ++i) {
    Gam = g.A_aug * Gam;
    Gam.col(i - 1) += g.B_aug;
    c = g.A_aug * c;
    c(0) -= window[i] - window[i - 1];
    if (i < N) {  // stage cost Q e_i² (e_0 is fixed)
      rows.row(i - 1) = std::sqrt(g.Q) * Gam.row(0);
      rhs[i - 1] = -std::sqrt(g.Q) * c(0);
    } else {      // cost-to-go X_Nᵀ P X_N
      rows.block(N - 1, 0, 4, N) = L * Gam;
      rhs.segment(N - 1, 4) = -L * c;
    }
  }
  rows.block(N + 3, 0, N, N) = std::sqrt(g.R) * Eigen::MatrixXd::Identity(N, N);
  const Eigen::VectorXd du = (rows.transpose() * rows).ldlt().solve(rows.transpose() * rhs);
  EXPECT_NEAR(du_preview, du[0], 1e-6 * std::abs(du[0])) << "batch " << du[0] << " preview " << du_preview;
  EXPECT_GT(std::abs(du[0]), 1e-3);
}

// A walking ZMP reference: 8 steps of 0.2 m, feet 0.19 m apart, 0.8 s per step with 0.2 s double support.
struct Walk {
  FootstepPlan plan;
  Eigen::Vector3d com;
};
Walk walk() {
  model::Pose left, right;
  left.p << 0.03, 0.096, 0;
  right.p << 0.03, -0.096, 0;
  const Eigen::Vector3d com(0.03, 0, kHeight);
  return {FootstepPlan(FootstepPlanConfig{}, left, right, com), com};
}

struct Tracking {
  double start_error_m = 0;      // max |p − p*| in the initial double support (the CoM starts from rest)
  double max_error_m = 0;        // max |p − p*| after it
  double rms_error_m = 0;        // after it
  double max_single_support_error_m = 0;
  double final_speed_mps = 0, final_error_m = 0;
};
Tracking track(const PreviewGains& g) {
  const Walk w = walk();
  const double duration = w.plan.duration_s() + 1.5;
  const ComTrajectory com(g, w.com, [&](double t) { return w.plan.zmp_reference(t); }, duration);
  Tracking out;
  int n = 0;
  const double start = w.plan.steps().front().lift_off_s;
  for (double t = 0; t <= duration; t += 0.001) {
    const double e = (com.model_zmp(t) - w.plan.zmp_reference(t)).norm();
    if (t < start) {
      out.start_error_m = std::max(out.start_error_m, e);
      continue;
    }
    out.max_error_m = std::max(out.max_error_m, e);
    out.rms_error_m += e * e;
    ++n;
    if (w.plan.support(t).swing_step >= 0) out.max_single_support_error_m = std::max(out.max_single_support_error_m, e);
  }
  out.rms_error_m = std::sqrt(out.rms_error_m / n);
  const PointReference end = com.at(duration);
  out.final_speed_mps = end.velocity.norm();
  out.final_error_m = (end.position.head<2>() - w.plan.zmp_final()).norm();
  return out;
}

// The ZMP of the model follows the reference within millimetres, except in the first instants: to
// move the CoM from rest towards the first stance foot the ZMP has to go the other way first (the
// cart-table is non-minimum phase), by a few centimetres, while both feet support the robot.
TEST(Preview, CartTableZmpTracksAWalkingReference) {
  const Tracking t = track(preview_gains(PreviewConfig{}, kHeight, kG));
  std::printf("[preview] |p - p*|: initial double support %.4f m, then max %.4f m, in single support %.4f m, rms %.4f m; "
              "at the end %.2e m from the final point, %.2e m/s\n",
              t.start_error_m, t.max_error_m, t.max_single_support_error_m, t.rms_error_m, t.final_error_m,
              t.final_speed_mps);
  EXPECT_LT(t.start_error_m, 0.06);
  EXPECT_LT(t.max_error_m, 0.006);
  EXPECT_LT(t.max_single_support_error_m, 0.006);
  EXPECT_LT(t.rms_error_m, 0.003);
  EXPECT_LT(t.final_error_m, 1e-3);
  EXPECT_LT(t.final_speed_mps, 1e-3);
}

TEST(Preview, WithoutThePreviewGainsTheZmpLagsFarBehind) {
  PreviewGains g = preview_gains(PreviewConfig{}, kHeight, kG);
  const Tracking with = track(g);
  g.f.setZero();  // feedback only: the controller reacts to the error, it does not anticipate
  const Tracking without = track(g);
  std::printf("[preview] without preview: max |p - p*| %.4f m, rms %.4f m (with: %.4f m, %.4f m)\n", without.max_error_m,
              without.rms_error_m, with.max_error_m, with.rms_error_m);
  EXPECT_GT(without.max_error_m, 0.05);
  EXPECT_GT(without.max_error_m, 10 * with.max_error_m);
  EXPECT_GT(without.rms_error_m, 5 * with.rms_error_m);
}

TEST(Preview, TheCoMReferenceIsTwiceDifferentiable) {
  const Walk w = walk();
  const PreviewGains g = preview_gains(PreviewConfig{}, kHeight, kG);
  const ComTrajectory com(g, w.com, [&](double t) { return w.plan.zmp_reference(t); }, w.plan.duration_s());
  const double h = 1e-5;
  double worst_v = 0, worst_a = 0;
  for (double t = 0.0123; t < w.plan.duration_s() - 0.01; t += 0.0371) {
    const PointReference r = com.at(t), lo = com.at(t - h), hi = com.at(t + h);
    worst_v = std::max(worst_v, ((hi.position - lo.position) / (2 * h) - r.velocity).norm());
    worst_a = std::max(worst_a, ((hi.velocity - lo.velocity) / (2 * h) - r.acceleration).norm());
  }
  EXPECT_LT(worst_v, 1e-6);
  EXPECT_LT(worst_a, 1e-4);
  // Continuous across a sample boundary (t = 1 s is one).
  const PointReference a = com.at(1.0 - 1e-9), b = com.at(1.0 + 1e-9);
  EXPECT_LT((a.position - b.position).norm(), 1e-9);
  EXPECT_LT((a.velocity - b.velocity).norm(), 1e-7);
  EXPECT_LT((a.acceleration - b.acceleration).norm(), 1e-5);
  EXPECT_DOUBLE_EQ(com.at(0.5).position.z(), kHeight);
}

TEST(Preview, BadConfigurationsAreRejected) {
  PreviewConfig c;
  c.dt_s = 0;
  c.zmp_weight = -1;
  c.com_height_m = 0.01;
  std::vector<ConfigProblem> problems;
  check(c, ConfigChecker(problems, "preview"));
  ASSERT_EQ(problems.size(), 3u);
  EXPECT_EQ(problems[0].field, "preview.dt_s");
  EXPECT_EQ(problems[1].field, "preview.zmp_weight");
  EXPECT_EQ(problems[2].field, "preview.com_height_m");
  EXPECT_THROW(preview_gains(c, kHeight, kG), std::invalid_argument);
  EXPECT_THROW(preview_gains(PreviewConfig{}, -1, kG), std::invalid_argument);
}

}  // namespace
}  // namespace frugal::control::walking

#include "control/walking/zmp_preview.hpp"

#include <Eigen/LU>
#include <cmath>
#include <stdexcept>
#include <string>

namespace frugal::control::walking {

void check(const PreviewConfig& c, ConfigChecker k) {
  k.in_range("dt_s", c.dt_s, 1e-4, 0.05, "s");
  if (std::isfinite(c.dt_s) && c.dt_s >= 1e-4) {
    k.in_range("horizon_s", c.horizon_s, c.dt_s, 10, "s (at least one sample of dt_s)");
    if (std::isfinite(c.horizon_s) && c.horizon_s / c.dt_s > 10000)
      k.fail("horizon_s", "holds " + format_number(std::round(c.horizon_s / c.dt_s)) +
                              " samples of dt_s, at most 10000 are allowed");
  }
  k.positive("zmp_weight", c.zmp_weight, "");
  k.positive("jerk_weight", c.jerk_weight, "");
  if (c.com_height_m != 0) k.in_range("com_height_m", c.com_height_m, 0.1, 5, "m (or 0: the CoM's start height)");
}

DareSolution solve_dare(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q,
                        const Eigen::MatrixXd& R, int max_iterations, double tol) {
  const Eigen::Index n = A.rows();
  if (A.cols() != n || B.rows() != n || Q.rows() != n || Q.cols() != n || R.rows() != B.cols() || R.cols() != B.cols())
    throw std::invalid_argument("frugal::control::walking: solve_dare: inconsistent sizes");
  DareSolution out;
  Eigen::MatrixXd Ak = A, Gk = B * R.llt().solve(B.transpose()), Hk = Q;
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(n, n);
  for (int it = 1; it <= max_iterations; ++it) {
    const Eigen::PartialPivLU<Eigen::MatrixXd> W(I + Gk * Hk);
    const Eigen::MatrixXd WA = W.solve(Ak), WG = W.solve(Gk);
    Eigen::MatrixXd H1 = Hk + Ak.transpose() * Hk * WA;
    Eigen::MatrixXd G1 = Gk + Ak * WG * Ak.transpose();
    Ak = Ak * WA;
    H1 = 0.5 * (H1 + H1.transpose());
    Gk = 0.5 * (G1 + G1.transpose());
    const double change = (H1 - Hk).norm();
    Hk = std::move(H1);
    out.iterations = it;
    if (!Hk.allFinite()) break;
    if (change <= tol * Hk.norm()) {
      out.converged = true;
      break;
    }
  }
  out.P = std::move(Hk);
  return out;
}

double dare_residual(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q,
                     const Eigen::MatrixXd& R, const Eigen::MatrixXd& P) {
  const Eigen::MatrixXd S = R + B.transpose() * P * B;
  const Eigen::MatrixXd BPA = B.transpose() * P * A;
  const Eigen::MatrixXd res = Q + A.transpose() * P * A - BPA.transpose() * S.ldlt().solve(BPA) - P;
  return res.norm() / std::max(1.0, P.norm());
}

CartTable cart_table(double dt, double z_c, double g) {
  CartTable m;
  m.dt = dt;
  m.z_c = z_c;
  m.g = g;
  m.A << 1, dt, dt * dt / 2,  //
      0, 1, dt,               //
      0, 0, 1;
  m.B << dt * dt * dt / 6, dt * dt / 2, dt;
  m.C << 1, 0, -z_c / g;
  return m;
}

PreviewGains preview_gains(const PreviewConfig& config, double com_height_m, double gravity_mps2) {
  std::vector<ConfigProblem> problems;
  check(config, ConfigChecker(problems));
  if (!problems.empty()) throw std::invalid_argument("frugal::control::walking: preview: " + describe(problems));
  if (!(std::isfinite(com_height_m) && com_height_m > 0) || !(std::isfinite(gravity_mps2) && gravity_mps2 > 0))
    throw std::invalid_argument("frugal::control::walking: preview: the CoM height and gravity must be > 0, got " +
                                format_number(com_height_m) + " m and " + format_number(gravity_mps2) + " m/s^2");
  PreviewGains g;
  g.model = cart_table(config.dt_s, com_height_m, gravity_mps2);
  g.Q = config.zmp_weight;
  g.R = config.jerk_weight;
  const CartTable& m = g.model;
  g.A_aug.setZero();
  g.A_aug(0, 0) = 1;
  g.A_aug.block<1, 3>(0, 1) = m.C * m.A;
  g.A_aug.block<3, 3>(1, 1) = m.A;
  g.B_aug(0) = m.C * m.B;
  g.B_aug.tail<3>() = m.B;
  Eigen::Matrix4d Qa = Eigen::Matrix4d::Zero();
  Qa(0, 0) = g.Q;
  const Eigen::MatrixXd Ra = Eigen::MatrixXd::Constant(1, 1, g.R);
  const DareSolution dare = solve_dare(g.A_aug, g.B_aug, Qa, Ra);
  if (!dare.converged)
    throw std::runtime_error("frugal::control::walking: preview: the Riccati equation did not converge in " +
                             std::to_string(dare.iterations) + " doubling steps");
  g.P = dare.P;
  g.dare_iterations = dare.iterations;
  g.dare_residual = dare_residual(g.A_aug, g.B_aug, Qa, Ra, g.P);

  const double S = g.R + g.B_aug.dot(g.P * g.B_aug);
  g.K = (g.B_aug.transpose() * g.P * g.A_aug) / S;
  const Eigen::Matrix4d Ac = g.A_aug - g.B_aug * g.K;
  const int N = std::max(1, static_cast<int>(std::lround(config.horizon_s / config.dt_s)));
  g.f.resize(N);
  Eigen::Vector4d v = g.P.col(0);  // (Ãcᵀ)^(j−1) P ẽ₁
  for (int j = 0; j < N; ++j) {
    g.f[j] = g.B_aug.dot(v) / S;
    v = Ac.transpose() * v;
  }
  return g;
}

PreviewAxis::PreviewAxis(const PreviewGains& gains, double c0) : gains_(&gains), x_(c0, 0, 0), x_prev_(x_) {}

double PreviewAxis::step(const Eigen::Ref<const Eigen::VectorXd>& window) {
  const PreviewGains& g = *gains_;
  const int N = g.horizon();
  if (window.size() != N + 1)
    throw std::invalid_argument("frugal::control::walking: PreviewAxis::step: the window needs " + std::to_string(N + 1) +
                                " reference samples, got " + std::to_string(window.size()));
  Eigen::Vector4d X;
  X(0) = g.model.C * x_ - window[0];
  X.tail<3>() = x_ - x_prev_;
  double du = -g.K.dot(X);
  for (int j = 1; j <= N; ++j) du += g.f[j - 1] * (window[j] - window[j - 1]);
  const double u = u_prev_ + du;
  x_prev_ = x_;
  x_ = g.model.A * x_ + g.model.B * u;
  u_prev_ = u;
  return u;
}

ComTrajectory::ComTrajectory(const PreviewGains& gains, const Eigen::Vector3d& com_start,
                             const std::function<Eigen::Vector2d(double)>& zmp_reference, double duration_s)
    : dt_(gains.model.dt), duration_(duration_s), z_(com_start.z()), height_(gains.model.z_c), g_(gains.model.g) {
  if (!(std::isfinite(duration_s) && duration_s >= 0) || !com_start.allFinite())
    throw std::invalid_argument("frugal::control::walking: ComTrajectory: needs a finite start and duration >= 0 s");
  const int samples = static_cast<int>(std::ceil(duration_s / dt_)) + 1;
  const int N = gains.horizon();
  // The reference at every sample the windows reach, held after the duration.
  std::vector<Eigen::Vector2d> ref(static_cast<std::size_t>(samples + N));
  for (int k = 0; k < samples + N; ++k) ref[static_cast<std::size_t>(k)] = zmp_reference(std::min(k * dt_, duration_s));
  PreviewAxis axes[2] = {PreviewAxis(gains, com_start.x()), PreviewAxis(gains, com_start.y())};
  x_.resize(static_cast<std::size_t>(samples));
  u_.resize(static_cast<std::size_t>(samples));
  p_ref_.assign(ref.begin(), ref.begin() + samples);
  Eigen::VectorXd window(N + 1);
  for (int k = 0; k < samples; ++k) {
    for (int a = 0; a < 2; ++a) {
      x_[static_cast<std::size_t>(k)].col(a) = axes[a].state();
      for (int j = 0; j <= N; ++j) window[j] = ref[static_cast<std::size_t>(k + j)][a];
      u_[static_cast<std::size_t>(k)][a] = axes[a].step(window);
    }
  }
}

PointReference ComTrajectory::at(double t) const {
  PointReference r;
  r.position.z() = z_;
  const double tc = std::clamp(t, 0.0, (x_.size() - 1) * dt_);
  const std::size_t k = std::min(x_.size() - 1, static_cast<std::size_t>(tc / dt_));
  const double s = tc - static_cast<double>(k) * dt_;
  const Eigen::Matrix<double, 3, 2>& x = x_[k];
  const Eigen::Vector2d& u = u_[k];
  for (int a = 0; a < 2; ++a) {
    r.position[a] = x(0, a) + x(1, a) * s + x(2, a) * s * s / 2 + u[a] * s * s * s / 6;
    r.velocity[a] = x(1, a) + x(2, a) * s + u[a] * s * s / 2;
    r.acceleration[a] = x(2, a) + u[a] * s;
  }
  return r;
}

Eigen::Vector2d ComTrajectory::model_zmp(double t) const {
  const PointReference r = at(t);
  return r.position.head<2>() - (height_ / g_) * r.acceleration.head<2>();
}

Eigen::Vector2d ComTrajectory::zmp_reference(double t) const {
  const double tc = std::clamp(t, 0.0, (p_ref_.size() - 1) * dt_);
  return p_ref_[std::min(p_ref_.size() - 1, static_cast<std::size_t>(tc / dt_))];
}

}  // namespace frugal::control::walking

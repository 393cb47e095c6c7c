#pragma once
// A fixed, seeded family of QPs shaped like the whole-body controller's, and a slowly drifting
// sequence of them (a robot moving for a few seconds). Header-only: the benchmark and the tests
// (tests/qp/test_qp_family.cpp) both use it.
//
// Variables x = [q̈ (48: 6 floating-base + 42 joints, m/s² and rad/s²); f (24: 8 foot-corner
// contact forces, N, world frame)]. Another joint count (the constructor's `joints`) gives a robot
// with that many joints in the same shape: the extra joints are posture-weighted joints like the
// 42 (a share in the CoM, a torque row, acceleration bounds), n = 30 + joints, m = 50 + joints, drawn
// from a random stream of their own: everything the default robot has is drawn as for the default
// (only the mass matrix's coupling is normalized over all joints), so the sizes compare on nearly
// the same problems; the default's sequence is the same with or without the argument. Rows of C (for 42 joints):
//    0..5    floating-base dynamics   M_b q̈ − J_c,bᵀ f = −h_b                (equalities)
//    6..17   feet do not move         J_feet q̈ = −J̇_feet q̇                   (equalities)
//   18..59   joint torque limits      τ_min − h_j ≤ M_j q̈ − J_c,jᵀ f ≤ τ_max − h_j   (two-sided)
//   60..91   friction pyramids        ±f_x − μ f_z ≤ 0, ±f_y − μ f_z ≤ 0    (one-sided, 4 per corner)
// Bounds: the 42 joint accelerations; the base accelerations and the forces are free.
// Cost ½ Σ w ‖R q̈ − r‖² + ½ 0.01 ‖f‖², i.e. G = RᵀWR ⊕ 0.01 I, a = −RᵀW r, with tasks
//   hands (6 rows, w 5000 right / 2000 left), CoM (3 rows, w 1000 horizontal / 200 vertical),
//   posture (42 rows, w 1, or 5000 for the 6 torso and neck joints).
// Matrices are smooth functions of time (like M(q), J(q) along a trajectory); the bounds are
// built around a nominal feasible point x0(t) (weight shifting between the feet) so that every
// problem is feasible, with limits tuned so that 10–30 % of the 116 inequalities are active.
#include <Eigen/Cholesky>
#include <algorithm>
#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

#include "qp/qp_file.hpp"
#include "qp/solver.hpp"

namespace frugal::bench {

// How hard the tasks push against the limits; the defaults give 10–30 % active inequalities.
struct QpFamilyTuning {
  double hand_swing = 3.0;       // m/s², amplitude of the desired hand accelerations around nominal
  double com_swing = 5.0;        // m/s², CoM
  double posture_swing = 8.0;    // rad/s², posture (scaled per joint by U(0.2, 1))
  double posture_bias = 20.0;    // rad/s², a constant offset per posture row, U(−1, 1) times this
  double torque_margin_min = 2.0, torque_margin_max = 30.0;  // N·m, limits around the nominal torque
  double accel_margin_min = 2.0, accel_margin_max = 15.0;    // rad/s², joint acceleration bounds
};

class QpFamily {
 public:
  // The default robot's sizes (42 joints); n(), m() and joints() give an instance's.
  static constexpr int kBase = 6, kJoints = 42, kNv = 48, kCorners = 8, kNf = 24, kN = 72;
  static constexpr int kDynRows = 6, kFeetRows = 12, kTorqueRows = 42, kFrictionRows = 32;
  static constexpr int kM = kDynRows + kFeetRows + kTorqueRows + kFrictionRows;  // 92
  static constexpr int kEqualities = kDynRows + kFeetRows;                        // 18
  static constexpr int kInequalities = kTorqueRows + kFrictionRows + kJoints;     // 116 (rows + bounds)
  static constexpr int kMinJoints = 42;  // the arms, torso and neck of the tasks live in the first 42
  static constexpr double kDt = 0.002;   // s between consecutive problems (a 500 Hz controller)
  static constexpr double kMu = 0.6;     // friction coefficient of the pyramids
  static constexpr double kMass = 60.0;  // kg
  static constexpr double kGravity = 9.81;

  using Tuning = QpFamilyTuning;

  explicit QpFamily(std::uint64_t seed = 20240613, const Tuning& tuning = Tuning{}, int joints = kJoints)
      : rng_(seed), tuning_(tuning), extra_rng_(seed ^ 0x9e3779b97f4a7c15ULL), joints_(std::max(joints, kMinJoints)), nv_(kBase + joints_), n_(nv_ + kNf),
        torque_rows_(joints_), m_(kDynRows + kFeetRows + torque_rows_ + kFrictionRows), task_rows_(6 + 3 + joints_) {
    build();
  }
  int joints() const { return joints_; }
  int n() const { return n_; }
  int m() const { return m_; }

  // Problem k of the sequence (time t = k·kDt), written into p (resized if needed).
  void fill(int k, qp::Problem& p) const {
    const double t = k * kDt;
    p.name = "family" + std::to_string(k);
    p.G.resize(n_, n_);
    p.a.resize(n_);
    p.C.resize(m_, n_);
    p.l.resize(m_);
    p.u.resize(m_);
    p.xl.resize(n_);
    p.xu.resize(n_);
    p.c0 = 0;

    // Configuration-dependent matrices.
    const Eigen::MatrixXd S = coupling_.at(t);
    Eigen::MatrixXd M = d_sqrt_.asDiagonal() * (Eigen::MatrixXd::Identity(nv_, nv_) + 0.5 * S) * d_sqrt_.asDiagonal();
    M = 0.5 * (M + M.transpose()).eval();
    Eigen::MatrixXd Jfeet(kFeetRows, nv_);  // rows: foot 0 (lin, ang), foot 1 (lin, ang)
    Eigen::MatrixXd Jc(kNf, nv_);           // corner point Jacobians
    for (int f = 0; f < 2; ++f) {
      const Eigen::Vector3d p_foot = foot_pos_[f] + 0.02 * std::sin(0.7 * t + f) * Eigen::Vector3d(1, 0, 0);
      Eigen::MatrixXd J = Eigen::MatrixXd::Zero(6, nv_);
      J.block<3, 3>(0, 0).setIdentity();
      J.block<3, 3>(0, 3) = -skew(p_foot);
      J.block<3, 3>(3, 3).setIdentity();
      J.block(0, 6 + 6 * f, 6, 6) = leg_[f].at(t);
      Jfeet.middleRows(6 * f, 6) = J;
      for (int c = 0; c < 4; ++c)
        Jc.middleRows(3 * (4 * f + c), 3) = J.topRows(3) - skew(corner_[c]) * J.bottomRows(3);
    }
    Eigen::MatrixXd R(task_rows_, nv_);
    R.setZero();
    for (int h = 0; h < 2; ++h) {  // hands: position rows, through the base, torso and one arm
      const Eigen::Vector3d p_hand = hand_pos_[h] + 0.1 * Eigen::Vector3d(std::sin(1.3 * t + h), 0, std::cos(1.3 * t));
      R.block<3, 3>(3 * h, 0).setIdentity();
      R.block<3, 3>(3 * h, 3) = -skew(p_hand);
      R.block(3 * h, 18, 3, 3) = torso_[h].at(t);
      R.block(3 * h, 21 + 7 * h, 3, 7) = arm_[h].at(t);
    }
    R.block<3, 3>(6, 0).setIdentity();  // CoM: base translation plus a small share of every joint
    R.block(6, 6, 3, joints_) = com_.at(t);
    R.block(9, 6, joints_, joints_).setIdentity();  // posture

    // Nominal feasible point x0(t): smooth accelerations, weight shifting between the feet.
    Eigen::VectorXd x0(n_);
    for (int j = 0; j < nv_; ++j) x0[j] = qdd0_[j].at(t);
    const double share_left = 0.5 + 0.3 * std::sin(2.0 * t);
    for (int c = 0; c < kCorners; ++c) {
      const double fz = kMass * kGravity * (c < 4 ? share_left : 1 - share_left) / 4 * (1 + 0.2 * corner_load_[c].at(t));
      x0[nv_ + 3 * c + 0] = 0.3 * kMu * fz * std::sin(1.1 * t + c);
      x0[nv_ + 3 * c + 1] = 0.3 * kMu * fz * std::cos(0.9 * t + 2 * c);
      x0[nv_ + 3 * c + 2] = fz;
    }

    // Cost.
    const Eigen::VectorXd r0 = R * x0.head(nv_);
    Eigen::VectorXd r(task_rows_);
    for (int i = 0; i < task_rows_; ++i)
      r[i] = r0[i] + task_bias_[i] + task_amp_[i] * std::sin(task_omega_[i] * t + task_phase_[i]);
    p.G.setZero();
    p.G.topLeftCorner(nv_, nv_).noalias() = R.transpose() * w_.asDiagonal() * R;
    p.G.bottomRightCorner(kNf, kNf).diagonal().setConstant(kForceWeight);
    p.G = 0.5 * (p.G + p.G.transpose()).eval();
    p.a.setZero();
    p.a.head(nv_).noalias() = -(R.transpose() * w_.cwiseProduct(r));

    // Constraints.
    p.C.setZero();
    p.C.block(0, 0, kDynRows, nv_) = M.topRows(kBase);
    p.C.block(0, nv_, kDynRows, kNf) = -Jc.leftCols(kBase).transpose();
    p.C.block(kDynRows, 0, kFeetRows, nv_) = Jfeet;
    const int tr = kEqualities;
    p.C.block(tr, 0, torque_rows_, nv_) = M.bottomRows(joints_);
    p.C.block(tr, nv_, torque_rows_, kNf) = -Jc.rightCols(joints_).transpose();
    const int fr = tr + torque_rows_;
    for (int c = 0; c < kCorners; ++c)
      for (int s = 0; s < 4; ++s) {
        const int row = fr + 4 * c + s;
        p.C(row, nv_ + 3 * c + s / 2) = s % 2 ? -1.0 : 1.0;
        p.C(row, nv_ + 3 * c + 2) = -kMu;
      }
    const Eigen::VectorXd cx0 = p.C * x0;
    p.l.head(kEqualities) = cx0.head(kEqualities);
    p.u.head(kEqualities) = cx0.head(kEqualities);
    for (int j = 0; j < torque_rows_; ++j) {  // limits around the nominal torque (τ0 + margin)
      p.l[tr + j] = cx0[tr + j] - torque_margin_[j];
      p.u[tr + j] = cx0[tr + j] + torque_margin_[j];
    }
    p.l.segment(fr, kFrictionRows).setConstant(-kInf);
    p.u.segment(fr, kFrictionRows).setZero();
    p.xl.setConstant(-kInf);
    p.xu.setConstant(kInf);
    for (int j = 0; j < joints_; ++j) {
      p.xl[kBase + j] = x0[kBase + j] - accel_margin_[j];
      p.xu[kBase + j] = x0[kBase + j] + accel_margin_[j];
    }
  }

  qp::Problem problem(int k) const {
    qp::Problem p;
    fill(k, p);
    return p;
  }
  std::vector<qp::Problem> sequence(int count = 1000) const {
    std::vector<qp::Problem> v(static_cast<std::size_t>(count));
    for (int k = 0; k < count; ++k) fill(k, v[std::size_t(k)]);
    return v;
  }

  // Active inequalities (torque rows, friction rows, bounds; not the equalities) over their count.
  double active_fraction(const std::vector<qp::ActiveConstraint>& active) const {
    int count = 0;
    for (const qp::ActiveConstraint& c : active)
      if (c.side != qp::ActiveConstraint::Side::Equal && !(c.kind == qp::ActiveConstraint::Kind::Row && c.index < kEqualities))
        ++count;
    return double(count) / (torque_rows_ + kFrictionRows + joints_);
  }

 private:
  static constexpr double kForceWeight = 0.01;
  static constexpr double kInf = std::numeric_limits<double>::infinity();

  // A matrix that drifts smoothly: X(t) = X0 + Σ_k sin(ω_k t + φ_k) X_k.
  struct Drifting {
    Eigen::MatrixXd x0, x1, x2;
    double w1 = 0, w2 = 0, p1 = 0, p2 = 0;
    Eigen::MatrixXd at(double t) const { return x0 + std::sin(w1 * t + p1) * x1 + std::sin(w2 * t + p2) * x2; }
  };
  struct Signal {
    double mean = 0, amp = 0, omega = 0, phase = 0;
    double at(double t) const { return mean + amp * std::sin(omega * t + phase); }
  };

  // Portable uniform/normal draws (std:: distributions differ between standard libraries).
  // Draws for the joints beyond the default's 42 (extra_ set) come from a stream of their own, so
  // that everything the default robot has is drawn as for the default.
  double uniform(double lo, double hi) {
    std::mt19937_64& g = extra_ ? extra_rng_ : rng_;
    return lo + (hi - lo) * double(g() >> 11) * 0x1.0p-53;
  }
  double normal() {
    const double u1 = uniform(1e-300, 1), u2 = uniform(0, 1);
    return std::sqrt(-2 * std::log(u1)) * std::cos(2 * M_PI * u2);
  }
  // Entries outside the leading base_rows × base_cols block are the extra joints'.
  Eigen::MatrixXd random_matrix(int rows, int cols, double scale, int base_rows, int base_cols) {
    Eigen::MatrixXd m(rows, cols);
    for (int j = 0; j < cols; ++j)
      for (int i = 0; i < rows; ++i) {
        extra_ = i >= base_rows || j >= base_cols;
        m(i, j) = scale * normal();
      }
    extra_ = false;
    return m;
  }
  Drifting drifting(int rows, int cols, double scale, double drift, int base_rows = -1, int base_cols = -1) {
    if (base_rows < 0) base_rows = rows, base_cols = cols;
    Drifting d;
    d.x0 = random_matrix(rows, cols, scale, base_rows, base_cols);
    d.x1 = random_matrix(rows, cols, drift * scale, base_rows, base_cols);
    d.x2 = random_matrix(rows, cols, drift * scale, base_rows, base_cols);
    d.w1 = uniform(0.5, 3);
    d.w2 = uniform(0.5, 3);
    d.p1 = uniform(0, 2 * M_PI);
    d.p2 = uniform(0, 2 * M_PI);
    return d;
  }
  static Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
    Eigen::Matrix3d s;
    s << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
    return s;
  }

  void build() {
    // Mass matrix M = D½ (I + ½S(t)) D½ with ‖S(t)‖₂ < 1, so M stays positive definite.
    d_sqrt_.resize(nv_);
    d_sqrt_.head(3).setConstant(std::sqrt(kMass));
    const double base_inertia[3] = {8.0, 9.0, 3.0};  // kg·m² (element-wise: avoids a GCC 12 AVX-512 false warning)
    for (int i = 0; i < 3; ++i) d_sqrt_[3 + i] = std::sqrt(base_inertia[i]);
    for (int j = 0; j < joints_; ++j) {
      extra_ = j >= kJoints;
      d_sqrt_[kBase + j] = std::sqrt(std::exp(uniform(std::log(0.02), std::log(2.0))));
    }
    extra_ = false;
    coupling_ = drifting(nv_, nv_, 1, 0.2, kNv, kNv);
    for (Eigen::MatrixXd* s : {&coupling_.x0, &coupling_.x1, &coupling_.x2}) *s = 0.5 * (*s + s->transpose()).eval();
    const double norm = coupling_.x0.norm() + coupling_.x1.norm() + coupling_.x2.norm();  // Frobenius ≥ spectral
    for (Eigen::MatrixXd* s : {&coupling_.x0, &coupling_.x1, &coupling_.x2}) *s *= 0.95 / norm;

    foot_pos_[0] = Eigen::Vector3d(0, 0.1, -0.9);
    foot_pos_[1] = Eigen::Vector3d(0, -0.1, -0.9);
    hand_pos_[0] = Eigen::Vector3d(0.3, -0.25, 0.2);
    hand_pos_[1] = Eigen::Vector3d(0.3, 0.25, 0.2);
    const double cx[4] = {0.12, 0.12, -0.08, -0.08}, cy[4] = {0.05, -0.05, 0.05, -0.05};
    for (int c = 0; c < 4; ++c) corner_[c] = Eigen::Vector3d(cx[c], cy[c], 0);
    for (int f = 0; f < 2; ++f) leg_[f] = drifting(6, 6, 0.5, 0.1);
    for (int h = 0; h < 2; ++h) {
      torso_[h] = drifting(3, 3, 0.4, 0.1);
      arm_[h] = drifting(3, 7, 0.3, 0.1);
    }
    com_ = drifting(3, joints_, 0.05, 0.1, 3, kJoints);

    w_.resize(task_rows_);
    w_.head(3).setConstant(5000);  // right hand
    w_.segment(3, 3).setConstant(2000);
    w_.segment(6, 2).setConstant(1000);  // CoM x, y
    w_[8] = 200;                         // CoM z
    w_.tail(joints_).setConstant(1);     // posture
    w_.segment(9 + 12, 3).setConstant(5000);  // torso joints (12..14)
    w_.segment(9 + 35, 2).setConstant(5000);  // neck (35, 36)
    w_[9 + 37] = 5000;

    qdd0_.resize(std::size_t(nv_));
    for (int j = 0; j < nv_; ++j) {
      extra_ = j >= kNv;
      qdd0_[std::size_t(j)] = Signal{0, j < kBase ? 0.2 : 1.0, uniform(0.5, 3), uniform(0, 2 * M_PI)};
    }
    extra_ = false;
    for (int c = 0; c < kCorners; ++c) corner_load_[c] = Signal{0, 1, uniform(0.5, 2), uniform(0, 2 * M_PI)};
    // Desired task accelerations: nominal plus a swing of this amplitude (m/s², rad/s²).
    task_amp_.resize(task_rows_);
    task_omega_.resize(task_rows_);
    task_phase_.resize(task_rows_);
    task_bias_.resize(task_rows_);
    for (int i = 0; i < task_rows_; ++i) {
      extra_ = i >= 9 + kJoints;
      task_bias_[i] = i < 9 ? 0.0 : tuning_.posture_bias * uniform(-1, 1);
      task_amp_[i] = i < 6 ? tuning_.hand_swing : i < 9 ? tuning_.com_swing : tuning_.posture_swing * uniform(0.2, 1);
      task_omega_[i] = uniform(0.5, 3);
      task_phase_[i] = uniform(0, 2 * M_PI);
    }
    torque_margin_.resize(torque_rows_);
    extra_ = false;
    for (int j = 0; j < torque_rows_; ++j) {
      extra_ = j >= kTorqueRows;
      torque_margin_[j] = uniform(tuning_.torque_margin_min, tuning_.torque_margin_max);
    }
    extra_ = false;
    accel_margin_.resize(joints_);
    for (int j = 0; j < joints_; ++j) {
      extra_ = j >= kJoints;
      accel_margin_[j] = uniform(tuning_.accel_margin_min, tuning_.accel_margin_max);
    }
    extra_ = false;
  }

  std::mt19937_64 rng_;
  Tuning tuning_;
  std::mt19937_64 extra_rng_;
  bool extra_ = false;
  int joints_, nv_, n_, torque_rows_, m_, task_rows_;
  Eigen::VectorXd d_sqrt_;
  Drifting coupling_, leg_[2], torso_[2], arm_[2], com_;
  Eigen::Vector3d foot_pos_[2], hand_pos_[2], corner_[4];
  Eigen::VectorXd w_;
  std::vector<Signal> qdd0_;
  Signal corner_load_[kCorners];
  Eigen::VectorXd task_amp_, task_omega_, task_phase_, task_bias_;
  Eigen::VectorXd torque_margin_, accel_margin_;
};

}  // namespace frugal::bench

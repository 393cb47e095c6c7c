#include "control/controller.hpp"

#include <chrono>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "control/constraints.hpp"
#include "control/layout.hpp"
#include "control/tasks.hpp"

namespace frugal::control {
namespace {

using Clock = std::chrono::steady_clock;
constexpr double kInf = std::numeric_limits<double>::infinity();

double microseconds(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::micro>(b - a).count();
}

void require(bool condition, const std::string& message) {
  if (!condition) throw std::invalid_argument("frugal::control: " + message);
}

void validate(const ControllerConfig& c) {
  require(std::isfinite(c.control_frequency_hz) && c.control_frequency_hz > 0, "control_frequency_hz must be > 0");
  for (double k : {c.hand_gain, c.com_gain, c.posture_gain, c.foot_gain})
    require(std::isfinite(k) && k >= 0, "task gains must be finite and >= 0");
  for (double w : {c.hand_position_weight, c.hand_orientation_weight, c.com_weight_xy, c.com_weight_z,
                   c.posture_weight_left_arm, c.posture_weight_other})
    require(std::isfinite(w) && w >= 0, "task weights must be finite and >= 0");
  require(std::isfinite(c.force_weight) && c.force_weight > 0,
          "force_weight must be > 0 (it makes the QP strictly convex)");
  require(std::isfinite(c.friction_coefficient) && c.friction_coefficient > 0, "friction_coefficient must be > 0");
  require(c.damper_security_rad >= 0 && c.damper_influence_rad > c.damper_security_rad,
          "velocity damper needs 0 <= damper_security_rad < damper_influence_rad");
  require(std::isfinite(c.damper_xi) && c.damper_xi > 0, "damper_xi must be > 0");
  require(std::isfinite(c.torque_limit_scale) && c.torque_limit_scale > 0, "torque_limit_scale must be > 0");
  require(std::isfinite(c.reference_lead) && c.reference_lead >= 0 && c.reference_lead <= 1,
          "reference_lead must be in [0, 1]");
  require(c.update_ratio >= 1, "update_ratio must be >= 1");
  require(std::isfinite(c.noise) && c.noise >= 0, "noise must be finite and >= 0");
}

}  // namespace

struct ControllerImpl {
  const model::Model& model;
  ControllerConfig config;
  Layout layout;
  model::Data data;
  double dt;  // control period [s]
  PdGains hand_position, hand_orientation, com, posture, foot;
  DamperSettings damper;

  model::FrameId hand_frame, foot_frames[2];
  std::vector<model::FrameId> contact_frames;
  Eigen::VectorXd q_nominal;          // posture target (nq)
  Eigen::VectorXd posture_weight;     // nj
  Eigen::VectorXd dense_weight;       // 9
  Eigen::VectorXd force_target;       // 24, weight sharing
  Eigen::VectorXd torque_limit;       // nj

  // Targets taken at reset().
  model::Pose hand_at_reset, foot_target[2];
  Eigen::Vector3d com_target = Eigen::Vector3d::Zero();

  // The QP in canonical form, and the matrices it was built from (frozen between refreshes).
  Eigen::MatrixXd G, C;
  Eigen::VectorXd a, l, u, xl, xu;
  Eigen::MatrixXd R_dense;            // 9×nv: [J_hand; J_com] at the last refresh
  Eigen::MatrixXd WR_dense;           // 9×nv scratch
  Eigen::MatrixXd J_hand, J_foot[2];  // 6×nv
  Eigen::MatrixXd JcT;                // nv×24: J_cᵀ = [J_lfᵀ A_l, J_rfᵀ A_r] at the last refresh
  Eigen::VectorXd s_dense;            // 9
  Eigen::VectorXd s_posture;          // nj
  Eigen::Vector3d com_velocity;

  qp::Solver solver;
  std::vector<qp::ActiveConstraint> warm;
  bool have_warm = false;
  bool force_refresh = true;

  // Integrator state and the last good solution.
  Eigen::VectorXd q_ref, v_ref;       // nj
  // The period's polynomial q0 + q̇0 s + ½v̇ s² per joint (nj each), for servo_references().
  Eigen::VectorXd anchor_q, anchor_v, anchor_qdd;
  Eigen::VectorXd x_good;             // n
  Eigen::VectorXd tau_good;           // nj
  std::mt19937_64 rng;
  StepOutput out;

  ControllerImpl(const model::Model& m, const ControllerConfig& c)
      : model(m), config(c), layout(make_layout(m)), data(m), dt(1.0 / c.control_frequency_hz) {
    validate(c);
    const int nv = layout.nv, nj = layout.nj, n = layout.n(), mrows = layout.m();
    require(static_cast<int>(m.contact_points().size()) == Layout::kContacts,
            "the robot must have 8 contact points (4 sole corners per foot)");
    hand_position = critically_damped(c.hand_gain);
    hand_orientation = critically_damped(c.hand_gain);
    com = critically_damped(c.com_gain);
    posture = critically_damped(c.posture_gain);
    foot = critically_damped(c.foot_gain);
    damper = {c.damper_influence_rad, c.damper_security_rad, c.damper_xi};

    hand_frame = m.left_hand();
    foot_frames[0] = m.left_foot();
    foot_frames[1] = m.right_foot();
    contact_frames = m.contact_points();
    q_nominal = m.nominal_q();

    posture_weight = Eigen::VectorXd::Constant(nj, c.posture_weight_other);
    for (int j : m.group("left_arm")) posture_weight[j] = c.posture_weight_left_arm;
    dense_weight.resize(Layout::dense_task_rows());
    s_dense = Eigen::VectorXd::Zero(Layout::dense_task_rows());
    dense_weight << Eigen::Vector3d::Constant(c.hand_position_weight), Eigen::Vector3d::Constant(c.hand_orientation_weight),
        c.com_weight_xy, c.com_weight_xy, c.com_weight_z;

    force_target = Eigen::VectorXd::Zero(Layout::force_size());
    const Eigen::Vector3d share = -m.total_mass() * m.gravity() / Layout::kContacts;
    for (int i = 0; i < Layout::kContacts; ++i) force_target.segment<3>(3 * i) = share;
    torque_limit.resize(nj);
    for (int j = 0; j < nj; ++j) torque_limit[j] = c.torque_limit_scale * m.joints()[j].torque_limit;

    G = Eigen::MatrixXd::Zero(n, n);
    C = Eigen::MatrixXd::Zero(mrows, n);
    a = Eigen::VectorXd::Zero(n);
    l = Eigen::VectorXd::Zero(mrows);
    u = Eigen::VectorXd::Zero(mrows);
    xl = Eigen::VectorXd::Constant(n, -kInf);
    xu = Eigen::VectorXd::Constant(n, kInf);
    R_dense = Eigen::MatrixXd::Zero(Layout::dense_task_rows(), nv);
    WR_dense = R_dense;
    J_hand = Eigen::MatrixXd::Zero(6, nv);
    J_foot[0] = J_foot[1] = J_hand;
    JcT = Eigen::MatrixXd::Zero(nv, Layout::force_size());
    s_posture = Eigen::VectorXd::Zero(nj);

    // The constant parts, written once: force regularization, friction rows, force bounds.
    const int fo = layout.force_offset();
    G.diagonal().segment(fo, Layout::force_size()).setConstant(c.force_weight);
    a.segment(fo, Layout::force_size()) = -c.force_weight * force_target;
    for (int i = 0; i < Layout::kContacts; ++i) {
      const int row = Layout::friction_offset() + Layout::kFacetsPerContact * i;
      Eigen::Matrix<double, 4, 3> rows;
      Eigen::Vector4d lo, hi;
      friction_pyramid_rows(c.friction_coefficient, rows, lo, hi);
      C.block<4, 3>(row, layout.force_index(i, 0)) = rows;
      l.segment<4>(row) = lo;
      u.segment<4>(row) = hi;
      xl[layout.force_index(i, 2)] = 0;  // f_z ≥ 0
    }

    solver.setup(n, mrows, c.qp);
    warm.reserve(n + mrows);
    q_ref = Eigen::VectorXd::Zero(nj);
    v_ref = Eigen::VectorXd::Zero(nj);
    anchor_q = anchor_v = anchor_qdd = Eigen::VectorXd::Zero(nj);
    x_good = Eigen::VectorXd::Zero(n);
    tau_good = Eigen::VectorXd::Zero(nj);
    out.q_ref = q_ref;
    out.v_ref = v_ref;
    out.tau_ff = tau_good;
    out.qdd = Eigen::VectorXd::Zero(nv);
    out.x = x_good;
  }

  void check_state(const Eigen::Ref<const Eigen::VectorXd>& q, const Eigen::Ref<const Eigen::VectorXd>& v) const {
    // Messages are built only on failure: step() must not allocate.
    if (q.size() != model.nq())
      require(false, "q has size " + std::to_string(q.size()) + ", expected " + std::to_string(model.nq()));
    if (v.size() != model.nv())
      require(false, "v has size " + std::to_string(v.size()) + ", expected " + std::to_string(model.nv()));
    if (!q.allFinite() || !v.allFinite()) require(false, "the measured state contains NaN or Inf");
  }

  void reset(const Eigen::Ref<const Eigen::VectorXd>& q, const Eigen::Ref<const Eigen::VectorXd>& v) {
    check_state(q, v);
    model::compute_terms(model, data, q, v);
    hand_at_reset = model::frame_pose(model, data, hand_frame);
    for (int k = 0; k < 2; ++k) foot_target[k] = model::frame_pose(model, data, foot_frames[k]);
    com_target = data.com;
    for (int j = 0; j < layout.nj; ++j) {
      q_ref[j] = q[model.joints()[j].q_index];
      v_ref[j] = v[model.joints()[j].v_index];
    }
    anchor_q = q_ref;
    anchor_v = v_ref;
    anchor_qdd.setZero();
    x_good.setZero();
    x_good.segment(layout.force_offset(), Layout::force_size()) = force_target;
    tau_good.setZero();
    have_warm = false;
    force_refresh = true;
    rng.seed(config.seed);
    out = StepOutput{};
    out.q_ref = q_ref;
    out.v_ref = v_ref;
    out.tau_ff = Eigen::VectorXd::Zero(layout.nj);
    out.qdd = Eigen::VectorXd::Zero(layout.nv);
    out.x = x_good;
  }

  // G and C from the current state (data holds compute_terms of it). Frozen until the next refresh.
  void assemble_matrices() {
    const int nv = layout.nv, nj = layout.nj, fo = layout.force_offset(), nf = Layout::force_size();
    model::frame_jacobian(model, data, hand_frame, J_hand);
    R_dense.middleRows<6>(Layout::hand_row()) = J_hand;
    R_dense.middleRows<3>(Layout::com_row()) = data.J_com;

    Eigen::Vector3d corners[Layout::kContacts];
    for (int i = 0; i < Layout::kContacts; ++i) corners[i] = model::frame_pose(model, data, contact_frames[i]).p;
    for (int k = 0; k < 2; ++k) {
      model::frame_jacobian(model, data, foot_frames[k], J_foot[k]);
      const Matrix6x12 A = contact_wrench_map(model::frame_pose(model, data, foot_frames[k]).p,
                                              corners + Layout::kContactsPerFoot * k);
      JcT.middleCols<12>(12 * k).noalias() = J_foot[k].transpose() * A;
    }

    // G_vv = R_dᵀ W R_d + diag(posture weights on the joints); the force block is constant.
    WR_dense.noalias() = dense_weight.asDiagonal() * R_dense;
    G.topLeftCorner(nv, nv).noalias() = R_dense.transpose() * WR_dense;
    G.diagonal().segment(layout.joint_acc_offset(), nj) += posture_weight;

    // Dynamics rows: M_b v̇ − J_c,bᵀ f = −h_b.
    C.middleRows<6>(Layout::dynamics_offset()).leftCols(nv) = data.M.topRows<6>();
    C.middleRows<6>(Layout::dynamics_offset()).middleCols(fo, nf) = -JcT.topRows<6>();
    // Feet rows: J_f v̇ = s_f (force columns stay zero).
    C.middleRows<6>(Layout::feet_offset()).leftCols(nv) = J_foot[0];
    C.middleRows<6>(Layout::feet_offset() + 6).leftCols(nv) = J_foot[1];
    // Torque rows: τ − h_l = M_l v̇ − J_c,lᵀ f.
    C.middleRows(Layout::torque_offset(), nj).leftCols(nv) = data.M.bottomRows(nj);
    C.middleRows(Layout::torque_offset(), nj).middleCols(fo, nf) = -JcT.bottomRows(nj);
  }

  // a, l, u, xl, xu from the current state, consistent with the (possibly frozen) R_dense and C.
  void assemble_vectors(const Eigen::Ref<const Eigen::VectorXd>& q, const Eigen::Ref<const Eigen::VectorXd>& v,
                        const HandReference& hand) {
    const int nv = layout.nv, nj = layout.nj;
    // Hand pose rows.
    const PoseError hand_err = pose_error(model::frame_pose(model, data, hand_frame),
                                          model::frame_velocity(model, data, hand_frame), hand.pose, hand.velocity);
    s_dense.segment<6>(Layout::hand_row()) = pose_row_target(hand_err, hand.acceleration,
                                                             model::frame_drift(model, data, hand_frame),
                                                             hand_position, hand_orientation);
    // CoM rows.
    com_velocity.noalias() = data.J_com * v;
    s_dense.segment<3>(Layout::com_row()) = point_row_target(data.com, com_velocity, com_target, data.com_drift, com);
    // Posture rows (diagonal).
    posture_row_targets(model, q, v, q_nominal, posture, s_posture);

    const Eigen::Matrix<double, 9, 1> Ws = dense_weight.cwiseProduct(s_dense);
    a.head(nv).noalias() = -R_dense.transpose() * Ws;
    a.segment(layout.joint_acc_offset(), nj) -= posture_weight.cwiseProduct(s_posture);

    // Dynamics rows.
    l.segment<6>(Layout::dynamics_offset()) = -data.h.head<6>();
    u.segment<6>(Layout::dynamics_offset()) = -data.h.head<6>();
    // Feet rows: PD toward the pose at reset, zero target velocity and acceleration.
    for (int k = 0; k < 2; ++k) {
      const PoseError err = pose_error(model::frame_pose(model, data, foot_frames[k]),
                                       model::frame_velocity(model, data, foot_frames[k]), foot_target[k],
                                       model::Vector6::Zero());
      const model::Vector6 s =
          pose_row_target(err, model::Vector6::Zero(), model::frame_drift(model, data, foot_frames[k]), foot, foot);
      l.segment<6>(Layout::feet_offset() + 6 * k) = s;
      u.segment<6>(Layout::feet_offset() + 6 * k) = s;
    }
    // Torque rows.
    l.segment(Layout::torque_offset(), nj) = -torque_limit - data.h.tail(nj);
    u.segment(Layout::torque_offset(), nj) = torque_limit - data.h.tail(nj);
    // Joint acceleration bounds.
    const auto& joints = model.joints();
    for (int j = 0; j < nj; ++j) {
      const AccelerationBounds b =
          joint_acceleration_bounds(joints[j], q[joints[j].q_index], v[joints[j].v_index], dt, damper);
      xl[layout.joint_acc_offset() + j] = b.lower;
      xu[layout.joint_acc_offset() + j] = b.upper;
    }
  }

  const StepOutput& step(double t, const Eigen::Ref<const Eigen::VectorXd>& q,
                         const Eigen::Ref<const Eigen::VectorXd>& v, const HandReference& hand) {
    const Clock::time_point t0 = Clock::now();
    check_state(q, v);
    if (!hand.pose.R.allFinite() || !hand.pose.p.allFinite() || !hand.velocity.allFinite() ||
        !hand.acceleration.allFinite())
      require(false, "the hand reference contains NaN or Inf");
    const int nv = layout.nv, nj = layout.nj;
    model::compute_terms(model, data, q, v);

    const bool refresh = force_refresh || out.period % config.update_ratio == 0;
    if (refresh) assemble_matrices();
    assemble_vectors(q, v, hand);

    // Solve (timed: the factorization when refreshed, and the solve).
    const Clock::time_point ts = Clock::now();
    qp::Status status = qp::Status::NonConvex;
    bool factorized = solver.factorized() && !refresh;
    if (refresh) factorized = solver.factorize(G, C) == qp::Status::NotSolved;
    if (factorized) status = solver.solve(a, l, u, xl, xu, config.warm_start && have_warm ? &warm : nullptr);
    const Clock::time_point te = Clock::now();
    force_refresh = !factorized;

    out.status = status;
    out.refactorized = refresh;
    out.qp_iterations = factorized ? solver.info().iterations : 0;
    out.qp_failed = status != qp::Status::Optimal || !solver.x().allFinite();
    if (!out.qp_failed) {
      out.x = solver.x();
      x_good = out.x;
      if (config.warm_start) {
        warm.assign(solver.active_set().begin(), solver.active_set().end());
        have_warm = true;
      }
    } else {
      // Defined fallback (docs/controller.md): bring the joints' reference velocity to rest within this
      // period (v̇_j = −q̇_anchor,j/dt), base acceleration 0, keep the last good contact forces.
      ++out.qp_failures;
      have_warm = false;
      out.x.head(nv).setZero();
      for (int j = 0; j < nj; ++j) {
        const double v_anchor = config.integration_anchor == ControllerConfig::Anchor::Reference
                                    ? v_ref[j]
                                    : v[model.joints()[j].v_index];
        out.x[layout.joint_acc_offset() + j] = -v_anchor / dt;
      }
      out.x.segment(layout.force_offset(), Layout::force_size()) =
          x_good.segment(layout.force_offset(), Layout::force_size());
    }
    if (config.noise > 0) {
      std::uniform_real_distribution<double> noise(-config.noise, config.noise);
      for (int i = 0; i < out.x.size(); ++i) out.x[i] += noise(rng);
    }
    out.qdd = out.x.head(nv);

    // Feed-forward torque from eq. (12), with the same (possibly frozen) rows the QP bounded.
    if (config.feedforward_torque) {
      out.tau_ff.noalias() = C.middleRows(Layout::torque_offset(), nj) * out.x;
      out.tau_ff += data.h.tail(nj);
      if (out.qp_failed) out.tau_ff = tau_good;
      else tau_good = out.tau_ff;
    }

    // Double integration of v̇ into the servo references (exact for v̇ constant over the period).
    const double lead = config.reference_lead * dt;
    for (int j = 0; j < nj; ++j) {
      const double qdd = out.qdd[layout.joint_acc_offset() + j];
      double q0 = q_ref[j], v0 = v_ref[j];
      if (config.integration_anchor == ControllerConfig::Anchor::Measured) {
        q0 = q[model.joints()[j].q_index];
        v0 = v[model.joints()[j].v_index];
      }
      q_ref[j] = q0 + v0 * dt + 0.5 * qdd * dt * dt;
      v_ref[j] = v0 + qdd * dt;
      anchor_q[j] = q0;
      anchor_v[j] = v0;
      anchor_qdd[j] = qdd;
      if (config.reference_sampling == ControllerConfig::ReferenceSampling::Held) {
        out.q_ref[j] = q0 + v0 * lead + 0.5 * qdd * lead * lead;
        out.v_ref[j] = v0 + qdd * lead;
      } else {
        out.q_ref[j] = q0;
        out.v_ref[j] = v0;
      }
    }
    ++out.period;
    (void)t;
    out.qp_solve_us = microseconds(ts, te);
    out.controller_us = microseconds(t0, Clock::now());
    return out;
  }

  void servo_references(double s, Eigen::Ref<Eigen::VectorXd> q_out, Eigen::Ref<Eigen::VectorXd> v_out) const {
    // A little slack above dt: callers compute s as i·h with h = dt/N.
    if (!(s >= 0 && s <= dt * (1 + 1e-9))) require(false, "servo_references: s must be in [0, dt]");
    if (q_out.size() != layout.nj || v_out.size() != layout.nj) require(false, "servo_references: outputs must have nj entries");
    if (config.reference_sampling == ControllerConfig::ReferenceSampling::Held) {
      q_out = out.q_ref;
      v_out = out.v_ref;
      return;
    }
    q_out = anchor_q + s * anchor_v + (0.5 * s * s) * anchor_qdd;
    v_out = anchor_v + s * anchor_qdd;
  }
};

WholeBodyController::WholeBodyController(const model::Model& model, const ControllerConfig& config)
    : impl_(std::make_unique<ControllerImpl>(model, config)) {
  impl_->reset(model.nominal_q(), Eigen::VectorXd::Zero(model.nv()));
}
WholeBodyController::WholeBodyController(WholeBodyController&&) noexcept = default;
WholeBodyController::~WholeBodyController() = default;

void WholeBodyController::reset(const Eigen::Ref<const Eigen::VectorXd>& q, const Eigen::Ref<const Eigen::VectorXd>& v) {
  impl_->reset(q, v);
}
const StepOutput& WholeBodyController::step(double t, const Eigen::Ref<const Eigen::VectorXd>& q,
                                            const Eigen::Ref<const Eigen::VectorXd>& v, const HandReference& hand) {
  return impl_->step(t, q, v, hand);
}
void WholeBodyController::servo_references(double s, Eigen::Ref<Eigen::VectorXd> q_ref,
                                           Eigen::Ref<Eigen::VectorXd> v_ref) const {
  impl_->servo_references(s, q_ref, v_ref);
}
const ControllerConfig& WholeBodyController::config() const { return impl_->config; }
model::Pose WholeBodyController::hand_pose_at_reset() const { return impl_->hand_at_reset; }
Eigen::Vector3d WholeBodyController::com_target() const { return impl_->com_target; }
const Eigen::MatrixXd& WholeBodyController::G() const { return impl_->G; }
const Eigen::VectorXd& WholeBodyController::a() const { return impl_->a; }
const Eigen::MatrixXd& WholeBodyController::C() const { return impl_->C; }
const Eigen::VectorXd& WholeBodyController::l() const { return impl_->l; }
const Eigen::VectorXd& WholeBodyController::u() const { return impl_->u; }
const Eigen::VectorXd& WholeBodyController::xl() const { return impl_->xl; }
const Eigen::VectorXd& WholeBodyController::xu() const { return impl_->xu; }
const qp::Solver& WholeBodyController::solver() const { return impl_->solver; }
const Layout& WholeBodyController::layout() const { return impl_->layout; }
const Eigen::MatrixXd& WholeBodyController::dense_task_rows() const { return impl_->R_dense; }
const Eigen::VectorXd& WholeBodyController::dense_task_targets() const { return impl_->s_dense; }
const Eigen::VectorXd& WholeBodyController::dense_task_weights() const { return impl_->dense_weight; }
const Eigen::VectorXd& WholeBodyController::posture_targets() const { return impl_->s_posture; }
const Eigen::VectorXd& WholeBodyController::posture_weights() const { return impl_->posture_weight; }

}  // namespace frugal::control

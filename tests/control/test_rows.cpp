// The assembled task and feet rows against finite differences of the task errors along a
// trajectory q(h) = q ⊕ (v h + ½ v̇ h²) with a random v̇: for every row block,
//     R v̇ − s  =  ë − ë*(e, ė)  with  ë* = −k e − 2√k ė,
// where e(h) is computed from frame poses alone, and ė, ë by central differences in h.
#include <gtest/gtest.h>

#include <functional>

#include "control/controller.hpp"
#include "control/constraints.hpp"
#include "control/tasks.hpp"
#include "fixture.hpp"

namespace frugal::control {
namespace {

using testing::humanoid;
using testing::perturbed_state;

struct Derivatives {
  Eigen::VectorXd e, e_dot, e_ddot;
};

// e, ė, ë at h = 0 of a task error e(q(h), h) by central differences.
Derivatives differentiate(const model::Model& model, const Eigen::VectorXd& q, const Eigen::VectorXd& v,
                          const Eigen::VectorXd& vdot,
                          const std::function<Eigen::VectorXd(const Eigen::VectorXd&, double)>& error) {
  const double h = 1e-3;
  Eigen::VectorXd qh(model.nq());
  auto at = [&](double s) {
    model::integrate(model, q, v * s + 0.5 * vdot * s * s, 1.0, qh);
    return error(qh, s);
  };
  const Eigen::VectorXd e0 = at(0), ep = at(h), em = at(-h);
  return {e0, (ep - em) / (2 * h), (ep - 2 * e0 + em) / (h * h)};
}

Eigen::VectorXd pd_residual(const Derivatives& d, double k) {
  // ë − ë* = ë + k e + 2√k ė
  return d.e_ddot + k * d.e + 2 * std::sqrt(k) * d.e_dot;
}

class RowsTest : public ::testing::Test {
 protected:
  const model::Model& model = humanoid();
  ControllerConfig config;
  testing::State state = perturbed_state(model, 7);
  Eigen::VectorXd q_reset;
  Eigen::VectorXd vdot;
  HandReference hand;

  void SetUp() override {
    // Reset at the state translated by δ: the feet and CoM targets are then off by exactly δ while
    // their orientation errors stay zero.
    q_reset = state.q;
    q_reset.head<3>() += Eigen::Vector3d(0.004, -0.003, 0.002);
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> unit(-1, 1);
    vdot = Eigen::VectorXd::NullaryExpr(model.nv(), [&] { return 2.0 * unit(rng); });
    hand = testing::hand_reference_near(model, state.q, state.v, Eigen::Vector3d(0.01, -0.02, 0.015));
  }
};

TEST_F(RowsTest, HandAndComRowsMatchFiniteDifferences) {
  WholeBodyController controller(model, config);
  controller.reset(q_reset, Eigen::VectorXd::Zero(model.nv()));
  const Eigen::Vector3d com_target = controller.com_target();
  controller.step(0, state.q, state.v, hand);
  const Eigen::MatrixXd& R = controller.dense_task_rows();
  const Eigen::VectorXd& s = controller.dense_task_targets();
  const Eigen::VectorXd residual = R * vdot - s;

  model::Data data(model);
  const auto hand_error = [&](const Eigen::VectorXd& qh, double t) {
    model::compute_terms(model, data, qh, Eigen::VectorXd::Zero(model.nv()));
    const model::Pose pose = model::frame_pose(model, data, model.left_hand());
    Eigen::VectorXd e(6);
    const Eigen::Vector3d p_target = hand.pose.p + hand.velocity.head<3>() * t + 0.5 * hand.acceleration.head<3>() * t * t;
    e.head<3>() = pose.p - p_target;
    e.tail<3>() = model::log3(pose.R * hand.pose.R.transpose());
    return e;
  };
  const Derivatives dh = differentiate(model, state.q, state.v, vdot, hand_error);
  ASSERT_LT(dh.e.tail<3>().norm(), 1e-12);  // orientation error zero at h = 0: ë = ω̇ exactly
  ASSERT_GT(dh.e.head<3>().norm(), 0.01);
  const Eigen::VectorXd expected_hand = pd_residual(dh, config.hand_gain);
  EXPECT_LT((residual.head<6>() - expected_hand).norm(), 1e-3 * (1 + expected_hand.norm()))
      << "rows: " << residual.head<6>().transpose() << "\nFD:   " << expected_hand.transpose();

  const auto com_error = [&](const Eigen::VectorXd& qh, double) -> Eigen::VectorXd {
    model::compute_terms(model, data, qh, Eigen::VectorXd::Zero(model.nv()));
    return data.com - com_target;
  };
  const Derivatives dc = differentiate(model, state.q, state.v, vdot, com_error);
  ASSERT_GT(dc.e.norm(), 1e-3);
  const Eigen::VectorXd expected_com = pd_residual(dc, config.com_gain);
  EXPECT_LT((residual.tail<3>() - expected_com).norm(), 1e-4 * (1 + expected_com.norm()))
      << "rows: " << residual.tail<3>().transpose() << "\nFD:   " << expected_com.transpose();
}

TEST_F(RowsTest, HandOrientationRowsCarryTheWorldRotationError) {
  // At rest with a rotated target: ė = 0, and R·0 − s = k e with e = R* log(R*ᵀ R) (world).
  WholeBodyController controller(model, config);
  const Eigen::VectorXd v0 = Eigen::VectorXd::Zero(model.nv());
  controller.reset(state.q, v0);
  HandReference target = testing::hand_reference_near(model, state.q, v0, Eigen::Vector3d::Zero());
  target.velocity.setZero();
  target.acceleration.setZero();
  const Eigen::Matrix3d R_hand = target.pose.R;
  target.pose.R = model::exp3(Eigen::Vector3d(0.01, -0.02, 0.005)) * R_hand;
  controller.step(0, state.q, v0, target);

  model::Data data(model);
  model::compute_terms(model, data, state.q, v0);
  const Eigen::Vector3d drift = model::frame_drift(model, data, model.left_hand()).tail<3>();
  const Eigen::Vector3d e_world = target.pose.R * model::log3(target.pose.R.transpose() * R_hand);
  const Eigen::Vector3d minus_s = -controller.dense_task_targets().segment<3>(3);
  EXPECT_LT((minus_s - config.hand_gain * e_world - drift).norm(), 1e-9 * config.hand_gain);
}

TEST_F(RowsTest, FeetRowsMatchFiniteDifferences) {
  WholeBodyController controller(model, config);
  controller.reset(q_reset, Eigen::VectorXd::Zero(model.nv()));
  model::Data data(model);
  model::compute_terms(model, data, q_reset, Eigen::VectorXd::Zero(model.nv()));
  const model::Pose targets[2] = {model::frame_pose(model, data, model.left_foot()),
                                  model::frame_pose(model, data, model.right_foot())};
  controller.step(0, state.q, state.v, hand);
  const Layout& L = controller.layout();
  const Eigen::MatrixXd& C = controller.C();
  for (int k = 0; k < 2; ++k) {
    const int row = Layout::feet_offset() + 6 * k;
    const Eigen::VectorXd residual = C.middleRows(row, 6).leftCols(L.nv) * vdot - controller.l().segment(row, 6);
    EXPECT_EQ(controller.l().segment(row, 6), controller.u().segment(row, 6));  // equalities
    EXPECT_EQ(C.middleRows(row, 6).rightCols(Layout::force_size()).norm(), 0);
    const model::FrameId frame = k == 0 ? model.left_foot() : model.right_foot();
    const auto foot_error = [&](const Eigen::VectorXd& qh, double) {
      model::compute_terms(model, data, qh, Eigen::VectorXd::Zero(model.nv()));
      const model::Pose pose = model::frame_pose(model, data, frame);
      Eigen::VectorXd e(6);
      e << pose.p - targets[k].p, model::log3(pose.R * targets[k].R.transpose());
      return e;
    };
    const Derivatives d = differentiate(model, state.q, state.v, vdot, foot_error);
    ASSERT_GT(d.e.head<3>().norm(), 1e-3);
    ASSERT_LT(d.e.tail<3>().norm(), 1e-12);
    const Eigen::VectorXd expected = pd_residual(d, config.foot_gain);
    EXPECT_LT((residual - expected).norm(), 1e-4 * (1 + expected.norm()))
        << "foot " << k << "\nrows: " << residual.transpose() << "\nFD:   " << expected.transpose();
  }
}

TEST_F(RowsTest, ObjectiveIsAssembledFromTheRows) {
  WholeBodyController controller(model, config);
  controller.reset(q_reset, Eigen::VectorXd::Zero(model.nv()));
  controller.step(0, state.q, state.v, hand);
  const Layout& L = controller.layout();
  const Eigen::MatrixXd& R = controller.dense_task_rows();
  const Eigen::VectorXd W = controller.dense_task_weights();
  const int nj = L.nj, nv = L.nv;

  // Independent G and a: R_dᵀWR_d, the posture selection rows and the force regularization.
  Eigen::MatrixXd R_full = Eigen::MatrixXd::Zero(9 + nj + Layout::force_size(), L.n());
  Eigen::VectorXd s_full(R_full.rows()), W_full(R_full.rows());
  R_full.topLeftCorner(9, nv) = R;
  s_full.head(9) = controller.dense_task_targets();
  W_full.head(9) = W;
  for (int j = 0; j < nj; ++j) {
    R_full(9 + j, L.joint_acc_offset() + j) = 1;
    s_full[9 + j] = controller.posture_targets()[j];
    W_full[9 + j] = controller.posture_weights()[j];
  }
  const Eigen::Vector3d share = -model.total_mass() * model.gravity() / 8;
  for (int i = 0; i < Layout::force_size(); ++i) {
    R_full(9 + nj + i, L.force_offset() + i) = 1;
    s_full[9 + nj + i] = share[i % 3];
    W_full[9 + nj + i] = config.force_weight;
  }
  const Eigen::MatrixXd G = R_full.transpose() * W_full.asDiagonal() * R_full;
  const Eigen::VectorXd a = -R_full.transpose() * W_full.asDiagonal() * s_full;
  EXPECT_LT((G - controller.G()).cwiseAbs().maxCoeff(), 1e-9 * G.cwiseAbs().maxCoeff());
  EXPECT_LT((a - controller.a()).cwiseAbs().maxCoeff(), 1e-9 * (1 + a.cwiseAbs().maxCoeff()));

  // Posture weights follow the "left_arm" group, targets the nominal configuration.
  for (int j : model.group("left_arm")) EXPECT_EQ(controller.posture_weights()[j], config.posture_weight_left_arm);
  EXPECT_EQ(controller.posture_weights()[model.joint_index("l_knee")], config.posture_weight_other);
  const auto& joint = model.joints()[3];
  const PdGains g = critically_damped(config.posture_gain);
  EXPECT_NEAR(controller.posture_targets()[3],
              -g.k * (state.q[joint.q_index] - model.nominal_q()[joint.q_index]) - g.d * state.v[joint.v_index], 1e-12);
}

TEST(Constraints, WrenchMapEqualsCornerJacobians) {
  // J_cᵀ f from the wrench map equals Σ J_cornerᵀ f_i with the model's own point Jacobians.
  const model::Model& model = humanoid();
  const testing::State s = perturbed_state(model, 11);
  model::Data data(model);
  model::compute_terms(model, data, s.q, s.v);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> unit(-50, 50);
  for (int k = 0; k < 2; ++k) {
    const auto& corners = k == 0 ? model.left_foot_contacts() : model.right_foot_contacts();
    const model::FrameId foot = k == 0 ? model.left_foot() : model.right_foot();
    Eigen::Vector3d p[4];
    for (int i = 0; i < 4; ++i) p[i] = model::frame_pose(model, data, corners[i]).p;
    const Matrix6x12 A = contact_wrench_map(model::frame_pose(model, data, foot).p, p);
    model::Matrix6X J(6, model.nv());
    model::frame_jacobian(model, data, foot, J);
    Eigen::Matrix<double, 12, 1> f = Eigen::Matrix<double, 12, 1>::NullaryExpr([&] { return unit(rng); });
    Eigen::VectorXd expected = Eigen::VectorXd::Zero(model.nv());
    model::Matrix3X Jc(3, model.nv());
    for (int i = 0; i < 4; ++i) {
      model::point_jacobian(model, data, corners[i], Jc);
      expected += Jc.transpose() * f.segment<3>(3 * i);
    }
    EXPECT_LT((J.transpose() * (A * f) - expected).norm(), 1e-9 * expected.norm());
  }
}

TEST(Constraints, VelocityDamperBounds) {
  model::Joint j;
  j.lower = -1;
  j.upper = 1;
  j.velocity_limit = 5;
  const DamperSettings d{0.1, 0.01, 1.0};
  const double dt = 0.005;
  // Far from the limits: velocity limits over one period.
  AccelerationBounds b = joint_acceleration_bounds(j, 0, 1.0, dt, d);
  EXPECT_DOUBLE_EQ(b.lower, (-5 - 1.0) / dt);
  EXPECT_DOUBLE_EQ(b.upper, (5 - 1.0) / dt);
  // Inside the influence distance of the upper limit: q̇ ≤ ξ (d − d_s)/(d_i − d_s).
  b = joint_acceleration_bounds(j, 0.95, 0.0, dt, d);
  EXPECT_NEAR(b.upper, (0.05 - 0.01) / 0.09 / dt, 1e-9);
  EXPECT_DOUBLE_EQ(b.lower, -5 / dt);
  // Inside the security distance: the joint is pushed back (upper velocity bound negative).
  b = joint_acceleration_bounds(j, 0.995, 0.0, dt, d);
  EXPECT_LT(b.upper, 0);
  EXPECT_LE(b.lower, b.upper);
  // Symmetric at the lower limit.
  b = joint_acceleration_bounds(j, -0.95, 0.0, dt, d);
  EXPECT_NEAR(b.lower, -(0.05 - 0.01) / 0.09 / dt, 1e-9);
}

}  // namespace
}  // namespace frugal::control

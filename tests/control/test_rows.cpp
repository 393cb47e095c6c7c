// Each task and constraint type on its own, against finite differences or the model. For the PD
// rows, along a trajectory q(h) = q ⊕ (v h + ½ v̇ h²) with a random v̇:
//     J v̇ − s  =  ë − ë*(e, ė)  with  ë* = −k e − 2√k ė   (targets moving: e includes them),
// where e(h) is computed from frame poses alone, and ė, ë by central differences in h. For the
// force rows, against the model's own point Jacobians.
#include <gtest/gtest.h>

#include <functional>
#include <limits>

#include "control/constraints/contact_acceleration.hpp"
#include "control/constraints/floating_base_dynamics.hpp"
#include "control/constraints/friction_pyramids.hpp"
#include "control/constraints/joint_acceleration_limits.hpp"
#include "control/constraints/torque_limits.hpp"
#include "control/contact.hpp"
#include "control/tasks/com_task.hpp"
#include "control/tasks/force_regularization.hpp"
#include "control/tasks/frame_task.hpp"
#include "control/tasks/posture_task.hpp"
#include "fixture.hpp"

namespace frugal::control {
namespace {

using testing::humanoid;
using testing::perturbed_state;
constexpr double kInf = std::numeric_limits<double>::infinity();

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

// The pose error of a frame at configuration qh against a target moving as ref from h = 0.
Eigen::VectorXd pose_error_at(const model::Model& model, model::Data& data, model::FrameId frame,
                              const FrameReference& ref, const Eigen::VectorXd& qh, double t) {
  model::compute_terms(model, data, qh, Eigen::VectorXd::Zero(model.nv()));
  const model::Pose pose = model::frame_pose(model, data, frame);
  Eigen::VectorXd e(6);
  e.head<3>() = pose.p - (ref.pose.p + ref.velocity.head<3>() * t + 0.5 * ref.acceleration.head<3>() * t * t);
  e.tail<3>() = model::log3(pose.R * ref.pose.R.transpose());  // the tests keep the target orientation fixed
  return e;
}

class RowsTest : public ::testing::Test {
 protected:
  const model::Model& model = humanoid();
  const JointCoordinates coordinates{model, MimicMethod::Eliminate};  // T = I: no mimic joint
  testing::State state = perturbed_state(model, 7);
  Eigen::VectorXd vdot;
  model::Data data{model};

  void SetUp() override {
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> unit(-1, 1);
    vdot = Eigen::VectorXd::NullaryExpr(model.nv(), [&] { return 2.0 * unit(rng); });
    model::compute_terms(model, data, state.q, state.v);
  }
};

TEST_F(RowsTest, FrameTaskRowsMatchFiniteDifferences) {
  for (const char* frame : {"left_hand", "right_hand", "lf_c2"}) {  // description frames and an MJCF site
    FrameTaskConfig config;
    config.frame = frame;
    config.gain = 900;
    config.position_weight = 3;
    config.orientation_weight = 7;
    FrameTask task(model, config);
    FrameReference ref = testing::hand_reference_near(model, state.q, state.v, Eigen::Vector3d(0.01, -0.02, 0.015),
                                                      resolve_frame(model, frame));
    task.set_target(ref);
    model::Matrix6X J(6, model.nv());
    Eigen::VectorXd w(6), s(6);
    model::compute_terms(model, data, state.q, state.v);
    task.update_rows(model, data, J, w);
    task.update_targets(model, data, s);
    EXPECT_EQ(w, (Eigen::VectorXd(6) << 3, 3, 3, 7, 7, 7).finished()) << frame;

    const Derivatives d = differentiate(model, state.q, state.v, vdot, [&](const Eigen::VectorXd& qh, double t) {
      return pose_error_at(model, data, task.frame(), ref, qh, t);
    });
    ASSERT_LT(d.e.tail<3>().norm(), 1e-12);  // orientation error zero at h = 0: ë = ω̇ exactly
    ASSERT_GT(d.e.head<3>().norm(), 0.01);
    const Eigen::VectorXd expected = pd_residual(d, config.gain);
    const Eigen::VectorXd residual = J * vdot - s;
    EXPECT_LT((residual - expected).norm(), 1e-3 * (1 + expected.norm()))
        << frame << "\nrows: " << residual.transpose() << "\nFD:   " << expected.transpose();
  }
  EXPECT_THROW(FrameTask(model, FrameTaskConfig{"no_such_frame"}), std::invalid_argument);
}

TEST_F(RowsTest, FrameTaskOrientationError) {
  // At rest with a rotated target: ė = 0, and J·0 − s = k e + J̇v with e = R* log(R*ᵀ R) (world).
  const Eigen::VectorXd v0 = Eigen::VectorXd::Zero(model.nv());
  model::compute_terms(model, data, state.q, v0);
  FrameTask task(model, FrameTaskConfig{});
  FrameReference target;
  const Eigen::Matrix3d R_hand = model::frame_pose(model, data, model.left_hand()).R;
  target.pose = model::frame_pose(model, data, model.left_hand());
  target.pose.R = model::exp3(Eigen::Vector3d(0.01, -0.02, 0.005)) * R_hand;
  task.set_target(target);
  Eigen::VectorXd s(6);
  task.update_targets(model, data, s);
  const Eigen::Vector3d drift = model::frame_drift(model, data, model.left_hand()).tail<3>();
  const Eigen::Vector3d e_world = target.pose.R * model::log3(target.pose.R.transpose() * R_hand);
  const double k = FrameTaskConfig{}.gain;
  EXPECT_LT((-s.tail<3>() - k * e_world - drift).norm(), 1e-9 * k);

  FrameReference bad = target;
  bad.velocity[4] = std::nan("");
  EXPECT_THROW(task.set_target(bad), std::invalid_argument);
}

TEST_F(RowsTest, ComTaskRowsMatchFiniteDifferences) {
  ComTaskConfig config;
  config.gain = 250;
  ComTask task(config);
  task.hold(data);
  EXPECT_EQ(task.target().position, data.com);
  PointReference ref;  // a moving target: its velocity and acceleration are fed forward
  ref.position = data.com + Eigen::Vector3d(0.004, -0.003, 0.002);
  ref.velocity = Eigen::Vector3d(0.02, 0.01, -0.03);
  ref.acceleration = Eigen::Vector3d(-0.2, 0.3, 0.1);
  task.set_target(ref);
  Eigen::MatrixXd J(3, model.nv());
  Eigen::VectorXd w(3), s(3);
  task.update_rows(data, J, w);
  task.update_targets(data, state.v, s);
  EXPECT_EQ(w, Eigen::Vector3d(config.weight_xy, config.weight_xy, config.weight_z));
  EXPECT_EQ(J, data.J_com);

  model::Data scratch(model);
  const Derivatives d = differentiate(model, state.q, state.v, vdot, [&](const Eigen::VectorXd& qh, double t) -> Eigen::VectorXd {
    model::compute_terms(model, scratch, qh, Eigen::VectorXd::Zero(model.nv()));
    return scratch.com - (ref.position + ref.velocity * t + 0.5 * ref.acceleration * t * t);
  });
  ASSERT_GT(d.e.norm(), 1e-3);
  const Eigen::VectorXd expected = pd_residual(d, config.gain);
  const Eigen::VectorXd residual = J * vdot - s;
  EXPECT_LT((residual - expected).norm(), 1e-4 * (1 + expected.norm()))
      << "rows: " << residual.transpose() << "\nFD:   " << expected.transpose();
}

TEST_F(RowsTest, ContactAccelerationRows) {
  // Targets: the feet poses at the state translated by δ, so that their position errors are δ and
  // their orientation errors zero.
  Eigen::VectorXd q_target = state.q;
  q_target.head<3>() += Eigen::Vector3d(0.004, -0.003, 0.002);
  model::Data target_data(model);
  model::compute_terms(model, target_data, q_target, Eigen::VectorXd::Zero(model.nv()));
  ContactAccelerationConfig config;
  config.gain = 150;
  for (const ContactSpec& spec : foot_contacts(model)) {
    Contact contact(model, spec);
    ContactAcceleration rows(config);
    rows.hold(model, target_data, contact);
    contact.update_jacobians(model, data);
    const int n = model.nv() + 3 * contact.point_count();
    contact.place({model.nv(), 3 * contact.point_count()});
    Eigen::MatrixXd C = Eigen::MatrixXd::Zero(6, n);
    Eigen::VectorXd l(6), u(6);
    rows.update_rows(contact, C);
    rows.update_bounds(model, data, contact, l, u);
    EXPECT_EQ(l, u);  // equalities
    EXPECT_EQ(C.rightCols(n - model.nv()).norm(), 0);  // no force columns

    const Derivatives d = differentiate(model, state.q, state.v, vdot, [&](const Eigen::VectorXd& qh, double t) {
      return pose_error_at(model, data, contact.frame(), rows.target(), qh, t);
    });
    ASSERT_GT(d.e.head<3>().norm(), 1e-3);
    ASSERT_LT(d.e.tail<3>().norm(), 1e-12);
    const Eigen::VectorXd expected = pd_residual(d, config.gain);
    const Eigen::VectorXd residual = C.leftCols(model.nv()) * vdot - l;
    EXPECT_LT((residual - expected).norm(), 1e-4 * (1 + expected.norm()))
        << spec.name << "\nrows: " << residual.transpose() << "\nFD:   " << expected.transpose();

    model::compute_terms(model, data, state.q, state.v);
    contact.set_active(false);
    rows.update_bounds(model, data, contact, l, u);
    EXPECT_EQ(l, Eigen::VectorXd::Constant(6, -kInf));
    EXPECT_EQ(u, Eigen::VectorXd::Constant(6, kInf));
  }
}

// J_cᵀ f from the contact (wrench map) equals Σ J_iᵀ f_i with the model's own point Jacobians, and
// the dynamics and torque rows are M v̇ + h − J_cᵀ f split at the base: for any number of points.
TEST_F(RowsTest, ContactForceRowsMatchPointJacobians) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> unit(-50, 50);
  // The feet as described (4 corners each), and feet with 3 and with 5 points (corners and sole centre).
  std::vector<ContactSpec> specs = foot_contacts(model);
  specs[0].points.pop_back();
  specs[1].points.push_back(model.right_foot());
  std::vector<Contact> contacts;
  int x = model.nv();
  for (const ContactSpec& s : specs) {
    contacts.emplace_back(model, s);
    contacts.back().place({x, 3 * contacts.back().point_count()});
    x += 3 * contacts.back().point_count();
  }
  ASSERT_EQ(x, model.nv() + 3 * (3 + 5));
  const Eigen::VectorXd sol = Eigen::VectorXd::NullaryExpr(x, [&] { return unit(rng); });

  Eigen::VectorXd JcTf = Eigen::VectorXd::Zero(model.nv());
  model::Matrix3X Jp(3, model.nv());
  for (Contact& c : contacts) {
    c.update_jacobians(model, data);
    Eigen::VectorXd expected = Eigen::VectorXd::Zero(model.nv());
    for (int i = 0; i < c.point_count(); ++i) {
      model::point_jacobian(model, data, c.points()[i], Jp);
      expected += Jp.transpose() * sol.segment<3>(c.forces().offset + 3 * i);
    }
    const Eigen::VectorXd f = sol.segment(c.forces().offset, c.forces().size);
    EXPECT_LT((c.force_jacobian_transpose() * f - expected).norm(), 1e-9 * expected.norm()) << c.name();
    JcTf += expected;
  }
  const Eigen::VectorXd residual = data.M * sol.head(model.nv()) + data.h - JcTf;  // = Sᵀτ

  FloatingBaseDynamics dynamics;
  Eigen::MatrixXd Cd = Eigen::MatrixXd::Zero(6, x);
  Eigen::VectorXd ld(6), ud(6);
  dynamics.update_rows(data.M, contacts, Cd);
  dynamics.update_bounds(data.h, ld, ud);
  EXPECT_EQ(ld, ud);
  EXPECT_LT((Cd * sol - ld - residual.head<6>()).norm(), 1e-9 * (1 + residual.norm()));

  TorqueLimitsConfig tc;
  tc.scale = 0.5;
  TorqueLimits torques(model, coordinates, tc, 0.01);
  const int nj = model.nj();
  Eigen::MatrixXd Ct = Eigen::MatrixXd::Zero(nj, x);
  Eigen::VectorXd lt(nj), ut(nj), tau(nj);
  torques.update_rows(data.M, contacts, Ct);
  torques.update_bounds(data.h, state.q, lt, ut);
  torques.joint_torques(Ct, sol, data.h, tau);
  EXPECT_LT((tau - residual.tail(nj)).norm(), 1e-9 * (1 + residual.norm()));
  for (int j = 0; j < nj; ++j) {
    EXPECT_EQ(torques.limits()[j], 0.5 * model.joints()[j].torque_limit);
    // l ≤ Cx ≤ u  ⇔  |τ| ≤ τ_max
    EXPECT_NEAR(lt[j], -torques.limits()[j] - data.h[6 + j], 1e-12);
    EXPECT_NEAR(ut[j], torques.limits()[j] - data.h[6 + j], 1e-12);
  }
}

TEST_F(RowsTest, FrictionPyramids) {
  FrictionConfig config;
  config.coefficient = 0.5;
  FrictionPyramids friction(config);
  Contact contact(model, foot_contacts(model)[1]);
  contact.place({model.nv(), 12});
  const int rows = FrictionPyramids::row_count(contact), n = model.nv() + 12;
  ASSERT_EQ(rows, 16);
  Eigen::MatrixXd C = Eigen::MatrixXd::Zero(rows, n);
  Eigen::VectorXd l(rows), u(rows), fl(12), fu(12);
  friction.update_rows(contact, C);
  friction.update_bounds(contact, l, u, fl, fu);
  EXPECT_EQ(C.leftCols(model.nv()).norm(), 0);
  // Inside the cone ⇔ every row within its bounds, for forces on and off the pyramid's faces.
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> unit(-1, 1);
  for (int trial = 0; trial < 200; ++trial) {
    Eigen::VectorXd x = Eigen::VectorXd::Zero(n);
    for (int i = 0; i < 12; ++i) x[model.nv() + i] = 100 * unit(rng);
    const Eigen::VectorXd Cx = C * x;
    for (int p = 0; p < 4; ++p) {
      const Eigen::Vector3d f = x.segment<3>(model.nv() + 3 * p);
      const bool inside = std::abs(f.x()) <= 0.5 * f.z() && std::abs(f.y()) <= 0.5 * f.z();
      const bool rows_hold = ((Cx.segment<4>(4 * p).array() >= l.segment<4>(4 * p).array()) &&
                              (Cx.segment<4>(4 * p).array() <= u.segment<4>(4 * p).array()))
                                 .all();
      EXPECT_EQ(rows_hold, inside) << f.transpose();
    }
  }
  for (int p = 0; p < 4; ++p) {
    EXPECT_EQ(fl.segment<3>(3 * p), Eigen::Vector3d(-kInf, -kInf, 0));  // f_z ≥ 0
    EXPECT_EQ(fu.segment<3>(3 * p), Eigen::Vector3d::Constant(kInf));
  }
  contact.set_active(false);
  friction.update_bounds(contact, l, u, fl, fu);
  EXPECT_EQ(l, Eigen::VectorXd::Constant(rows, -kInf));
  EXPECT_EQ(u, Eigen::VectorXd::Constant(rows, kInf));
  EXPECT_EQ(fl, Eigen::VectorXd::Zero(12));  // forces fixed at zero
  EXPECT_EQ(fu, Eigen::VectorXd::Zero(12));
}

TEST_F(RowsTest, PostureTargetsAndGroupWeights) {
  PostureTaskConfig config;
  config.gain = 60;
  config.weight = 4000;
  config.group_weights = {{"left_arm", 2}, {"head", 30}};
  PostureTask task(model, coordinates, config);
  for (int j : model.group("left_arm")) EXPECT_EQ(task.weights()[j], 2);
  for (int j : model.group("head")) EXPECT_EQ(task.weights()[j], 30);
  EXPECT_EQ(task.weights()[model.joint_index("l_knee")], 4000);
  Eigen::VectorXd w(model.nj()), s(model.nj());
  task.update_weights(w);
  EXPECT_EQ(w, task.weights());
  task.update_targets(model, state.q, state.v, s);
  const PdGains g = critically_damped(60);
  for (int j = 0; j < model.nj(); ++j) {
    const auto& joint = model.joints()[j];
    EXPECT_NEAR(s[j], -g.k * (state.q[joint.q_index] - model.nominal_q()[joint.q_index]) - g.d * state.v[joint.v_index], 1e-12);
  }
  // A joint in two groups with different weights, and a group the robot lacks, are refused.
  config.group_weights = {{"left_arm", 2}, {"left_hand", 3}, {"tail", 1}};
  EXPECT_THROW(PostureTask(model, coordinates, config), std::invalid_argument);
}

TEST_F(RowsTest, ForceRegularizationTargets) {
  std::vector<Contact> contacts;
  for (const ContactSpec& s : foot_contacts(model)) contacts.emplace_back(model, s);
  contacts[0].place({model.nv(), 12});
  contacts[1].place({model.nv() + 12, 12});
  ForceRegularization task(model, ForceRegularizationConfig{});
  task.place({model.nv(), 24});
  Eigen::VectorXd s(24), w(24);
  task.update_weights(w);
  EXPECT_EQ(w, Eigen::VectorXd::Constant(24, 0.01));
  const Eigen::Vector3d weight = -model.total_mass() * model.gravity();
  task.update_targets(contacts, s);
  for (int i = 0; i < 8; ++i) EXPECT_LT((s.segment<3>(3 * i) - weight / 8).norm(), 1e-12);
  contacts[0].set_active(false);  // all on the right foot
  task.update_targets(contacts, s);
  EXPECT_EQ(s.head(12), Eigen::VectorXd::Zero(12));
  for (int i = 4; i < 8; ++i) EXPECT_LT((s.segment<3>(3 * i) - weight / 4).norm(), 1e-12);
}

TEST(JointLimits, VelocityDamperBounds) {
  model::Joint j;
  j.lower = -1;
  j.upper = 1;
  j.velocity_limit = 5;
  const JointLimitsConfig d{0.1, 0.01, 1.0};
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
  // An unlimited joint (±∞, as model::Joint has it): velocity limits only, wherever it is.
  j.lower = -kInf;
  j.upper = kInf;
  b = joint_acceleration_bounds(j, 1e6, 2.0, dt, d);
  EXPECT_DOUBLE_EQ(b.lower, (-5 - 2.0) / dt);
  EXPECT_DOUBLE_EQ(b.upper, (5 - 2.0) / dt);
}

TEST_F(RowsTest, JointAccelerationLimitsFollowTheState) {
  JointAccelerationLimits limits(model, coordinates, JointLimitsConfig{}, 0.005);
  Eigen::VectorXd lo(model.nj()), hi(model.nj());
  limits.update_bounds(state.q, state.v, lo, hi);
  for (int j = 0; j < model.nj(); ++j) {
    const auto& joint = model.joints()[j];
    const AccelerationBounds b = joint_acceleration_bounds(joint, state.q[joint.q_index], state.v[joint.v_index], 0.005, {});
    EXPECT_EQ(lo[j], b.lower);
    EXPECT_EQ(hi[j], b.upper);
    EXPECT_LE(lo[j], hi[j]);
  }
}

}  // namespace
}  // namespace frugal::control

// The controller's QP at perturbed states: KKT conditions of the returned solution, and the
// solution checked against an independent evaluation of the equations of motion with the model's
// own point Jacobians (τ = M_l v̇ + h_l − J_c,lᵀ f_c), torque limits and friction pyramids; the
// same with a contact inactive and with contacts of other point counts.
#include <gtest/gtest.h>

#include <limits>

#include "control/controller.hpp"
#include "fixture.hpp"

namespace frugal::control {
namespace {

using testing::expect_kkt;
using testing::humanoid;
using testing::perturbed_state;

struct Independent {
  Eigen::VectorXd base_residual;  // M_b v̇ + h_b − J_c,bᵀ f  (should be 0)
  Eigen::VectorXd tau;            // M_l v̇ + h_l − J_c,lᵀ f
};

// Over the controller's contacts, with each point's own Jacobian.
Independent evaluate_dynamics(const model::Model& model, const WholeBodyController& c, const Eigen::VectorXd& q,
                              const Eigen::VectorXd& v, const Eigen::VectorXd& x) {
  model::Data data(model);
  model::compute_terms(model, data, q, v);
  const int nv = model.nv();
  Eigen::VectorXd JcTf = Eigen::VectorXd::Zero(nv);
  model::Matrix3X Jc(3, nv);
  for (int k = 0; k < c.contact_count(); ++k) {
    const Contact& contact = c.contact(k);
    for (int i = 0; i < contact.point_count(); ++i) {
      model::point_jacobian(model, data, contact.points()[i], Jc);
      JcTf += Jc.transpose() * x.segment<3>(contact.forces().offset + 3 * i);
    }
  }
  const Eigen::VectorXd r = data.M * x.head(nv) + data.h - JcTf;
  return {r.head(6), r.tail(model.nj())};
}


// The physics of a solution: base dynamics, torques within limits and equal to the torque rows,
// friction pyramids, Newton on the CoM, joint acceleration bounds.
void expect_physical(const model::Model& model, const WholeBodyController& c, const testing::State& s,
                     const Eigen::VectorXd& x) {
  const Layout& L = c.layout();
  const Independent dyn = evaluate_dynamics(model, c, s.q, s.v, x);
  EXPECT_LT(dyn.base_residual.cwiseAbs().maxCoeff(), 1e-6) << dyn.base_residual.transpose();

  const Slot tr = c.torque_limits().rows();
  const Eigen::VectorXd tau_rows = c.C().middleRows(tr.offset, tr.size) * x;
  // The torque rows read τ − h_l, their bounds ±τ_max − h_l: recover h_l from the bounds.
  const Eigen::VectorXd h_l = -(c.l().segment(tr.offset, tr.size) + c.u().segment(tr.offset, tr.size)) / 2;
  EXPECT_LT((tau_rows + h_l - dyn.tau).cwiseAbs().maxCoeff(), 1e-6 * (1 + dyn.tau.cwiseAbs().maxCoeff()));
  for (int j = 0; j < L.nj; ++j)
    EXPECT_LE(std::abs(dyn.tau[j]), model.joints()[j].torque_limit + 1e-6) << model.joints()[j].name;

  const double mu = c.config().friction.coefficient;
  Eigen::Vector3d total_force = Eigen::Vector3d::Zero();
  for (int i = 0; i < L.forces.size / 3; ++i) {
    const Eigen::Vector3d f = x.segment<3>(L.forces.offset + 3 * i);
    EXPECT_GE(f.z(), -1e-9);
    EXPECT_LE(std::abs(f.x()), mu * f.z() + 1e-6);
    EXPECT_LE(std::abs(f.y()), mu * f.z() + 1e-6);
    total_force += f;
  }
  // Newton: the contact forces accelerate the CoM, Σ f = m (c̈ − g) with c̈ = J_com v̇ + J̇_com v.
  model::Data data(model);
  model::compute_terms(model, data, s.q, s.v);
  const Eigen::Vector3d com_acc = data.J_com * x.head(L.nv) + data.com_drift;
  EXPECT_LT((total_force - model.total_mass() * (com_acc - model.gravity())).norm(), 1e-6 * total_force.norm());

  const Slot ja = L.joint_accelerations;
  for (int j = 0; j < L.nj; ++j) {
    EXPECT_GE(x[ja.offset + j], c.xl()[ja.offset + j] - 1e-6);
    EXPECT_LE(x[ja.offset + j], c.xu()[ja.offset + j] + 1e-6);
  }
}

class QpTest : public ::testing::TestWithParam<unsigned> {};

TEST_P(QpTest, SolutionSatisfiesKktAndDynamics) {
  const model::Model& model = humanoid();
  WholeBodyController controller(model, {});
  const testing::State s = perturbed_state(model, GetParam());
  controller.reset(model.nominal_q(), Eigen::VectorXd::Zero(model.nv()));
  controller.set_frame_target(0, testing::hand_reference_near(model, s.q, s.v, Eigen::Vector3d(0.005, 0.01, -0.01)));
  const StepOutput& out = controller.step(s.q, s.v);
  ASSERT_EQ(out.status, qp::Status::Optimal);
  ASSERT_FALSE(out.qp_failed);
  expect_kkt(controller);
  EXPECT_EQ(out.x, controller.solver().x());  // no noise: the solution itself
  expect_physical(model, controller, s, out.x);
}

INSTANTIATE_TEST_SUITE_P(PerturbedStates, QpTest, ::testing::Values(1u, 2u, 3u, 4u));

// An inactive contact at the QP level: its forces are fixed at zero by their bounds, its
// acceleration and friction rows relaxed; the other foot carries the robot and the dynamics hold.
TEST(Qp, InactiveContact) {
  const model::Model& model = humanoid();
  constexpr double inf = std::numeric_limits<double>::infinity();
  WholeBodyController controller(model, {});
  const testing::State s = perturbed_state(model, 2, 0.02, 0.05);
  controller.reset(s.q, Eigen::VectorXd::Zero(model.nv()));
  controller.set_contact_active(0, false);  // the left foot
  const StepOutput& out = controller.step(s.q, s.v);
  ASSERT_EQ(out.status, qp::Status::Optimal);
  expect_kkt(controller);
  expect_physical(model, controller, s, out.x);

  const Slot lf = controller.contact(0).forces(), rf = controller.contact(1).forces();
  // Zero to the solver's accuracy (a fixed variable is an equality of the dual method, not clamped).
  EXPECT_LT(out.x.segment(lf.offset, lf.size).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_EQ(controller.xl().segment(lf.offset, lf.size), Eigen::VectorXd::Zero(lf.size));
  EXPECT_EQ(controller.xu().segment(lf.offset, lf.size), Eigen::VectorXd::Zero(lf.size));
  for (const Slot rows : {controller.contact_acceleration(0).rows(), controller.friction_pyramids(0).rows()}) {
    EXPECT_EQ(controller.l().segment(rows.offset, rows.size), Eigen::VectorXd::Constant(rows.size, -inf));
    EXPECT_EQ(controller.u().segment(rows.offset, rows.size), Eigen::VectorXd::Constant(rows.size, inf));
  }
  // The active foot keeps its equalities and carries about the weight; its regularization target
  // is the weight over its 4 points.
  const Slot ra = controller.contact_acceleration(1).rows();
  EXPECT_EQ(controller.l().segment(ra.offset, ra.size), controller.u().segment(ra.offset, ra.size));
  double fz = 0;
  for (int i = 0; i < 4; ++i) fz += out.x[rf.offset + 3 * i + 2];
  const double weight = -model.total_mass() * model.gravity().z();
  EXPECT_GT(fz, 0.5 * weight);
  EXPECT_NEAR(controller.diagonal_task_targets()[rf.offset + 2], weight / 4, 1e-9 * weight);
  EXPECT_EQ(controller.diagonal_task_targets()[lf.offset + 2], 0);
}

// Contacts with other point counts than the description's 4 (the layout follows them).
TEST(Qp, ContactsWithOtherPointCounts) {
  const model::Model& model = humanoid();
  std::vector<ContactSpec> contacts = foot_contacts(model);
  contacts[0].points.push_back(model.left_foot());  // 4 corners and the sole centre
  contacts[1].points.resize(3);                     // 3 corners
  contacts.push_back({"left_hand", model.left_hand(), {model.left_hand()}});  // a hand on a support
  WholeBodyController controller(model, {}, contacts);
  const Layout& L = controller.layout();
  EXPECT_EQ(L.n, model.nv() + 3 * 9);
  EXPECT_EQ(controller.contact(0).forces(), (Slot{model.nv(), 15}));
  EXPECT_EQ(controller.contact(1).forces(), (Slot{model.nv() + 15, 9}));
  EXPECT_EQ(controller.contact(2).forces(), (Slot{model.nv() + 24, 3}));
  EXPECT_EQ(controller.friction_pyramids(0).rows().size, 20);
  EXPECT_EQ(controller.friction_pyramids(1).rows().size, 12);
  EXPECT_EQ(L.m, 6 + 3 * 6 + 4 * 9 + model.nj());
  const testing::State s = perturbed_state(model, 3);
  controller.reset(model.nominal_q(), Eigen::VectorXd::Zero(model.nv()));
  controller.set_contact_active(2, false);  // the hand is in the air: vectors only
  const StepOutput& out = controller.step(s.q, s.v);
  ASSERT_EQ(out.status, qp::Status::Optimal);
  expect_kkt(controller);
  expect_physical(model, controller, s, out.x);
  EXPECT_LT(out.x.segment<3>(model.nv() + 24).cwiseAbs().maxCoeff(), 1e-9);
}

TEST(Qp, FeedforwardTorqueIsEquationTwelve) {
  const model::Model& model = humanoid();
  ControllerConfig config;
  config.servo.feedforward_torque = true;
  WholeBodyController controller(model, config);
  const testing::State s = perturbed_state(model, 9);
  controller.reset(s.q, Eigen::VectorXd::Zero(model.nv()));
  controller.set_frame_target(0, testing::hand_reference_near(model, s.q, s.v, Eigen::Vector3d(0.002, 0, 0)));
  const StepOutput& out = controller.step(s.q, s.v);
  ASSERT_FALSE(out.qp_failed);
  const Independent dyn = evaluate_dynamics(model, controller, s.q, s.v, out.x);
  EXPECT_LT((out.servo.tau_ff - dyn.tau).cwiseAbs().maxCoeff(), 1e-6 * (1 + dyn.tau.cwiseAbs().maxCoeff()));

  config.servo.feedforward_torque = false;
  WholeBodyController without(model, config);
  without.reset(s.q, Eigen::VectorXd::Zero(model.nv()));
  EXPECT_EQ(without.step(s.q, s.v).servo.tau_ff, Eigen::VectorXd::Zero(model.nj()));
}

}  // namespace
}  // namespace frugal::control

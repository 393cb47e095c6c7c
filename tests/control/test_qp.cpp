// The controller's QP at perturbed states: KKT conditions of the returned solution, and the
// solution checked against an independent evaluation of the equations of motion with the model's
// own corner Jacobians (τ = M_l v̇ + h_l − J_c,lᵀ f_c), torque limits and friction pyramids.
#include <gtest/gtest.h>

#include "control/controller.hpp"
#include "fixture.hpp"

namespace frugal::control {
namespace {

using testing::humanoid;
using testing::perturbed_state;

struct Independent {
  Eigen::VectorXd base_residual;  // M_b v̇ + h_b − J_c,bᵀ f  (should be 0)
  Eigen::VectorXd tau;            // M_l v̇ + h_l − J_c,lᵀ f
};

Independent evaluate_dynamics(const model::Model& model, const Eigen::VectorXd& q, const Eigen::VectorXd& v,
                              const Eigen::VectorXd& x) {
  model::Data data(model);
  model::compute_terms(model, data, q, v);
  const int nv = model.nv();
  Eigen::VectorXd JcTf = Eigen::VectorXd::Zero(nv);
  model::Matrix3X Jc(3, nv);
  for (int i = 0; i < 8; ++i) {
    model::point_jacobian(model, data, model.contact_points()[i], Jc);
    JcTf += Jc.transpose() * x.segment<3>(nv + 3 * i);
  }
  const Eigen::VectorXd r = data.M * x.head(nv) + data.h - JcTf;
  return {r.head(6), r.tail(model.nj())};
}

class QpTest : public ::testing::TestWithParam<unsigned> {};

TEST_P(QpTest, SolutionSatisfiesKktAndDynamics) {
  const model::Model& model = humanoid();
  ControllerConfig config;
  WholeBodyController controller(model, config);
  const testing::State s = perturbed_state(model, GetParam());
  controller.reset(model.nominal_q(), Eigen::VectorXd::Zero(model.nv()));
  const HandReference hand = testing::hand_reference_near(model, s.q, s.v, Eigen::Vector3d(0.005, 0.01, -0.01));
  const StepOutput& out = controller.step(0, s.q, s.v, hand);
  ASSERT_EQ(out.status, qp::Status::Optimal);
  ASSERT_FALSE(out.qp_failed);

  const qp::Solver& solver = controller.solver();
  const qp::KKTResiduals kkt =
      qp::kkt_residuals(controller.G(), controller.a(), controller.C(), controller.l(), controller.u(), controller.xl(),
                        controller.xu(), solver.x(), solver.active_set());
  const double scale = 1 + controller.a().cwiseAbs().maxCoeff();
  EXPECT_LT(kkt.stationarity, 1e-7 * scale);
  EXPECT_LT(kkt.primal, 1e-6);
  EXPECT_LT(kkt.complementarity, 1e-6 * scale);
  EXPECT_LT(kkt.dual_sign, 1e-7 * scale);

  const Eigen::VectorXd& x = out.x;
  EXPECT_EQ(x, solver.x());  // no noise: the solution itself
  const Independent dyn = evaluate_dynamics(model, s.q, s.v, x);
  EXPECT_LT(dyn.base_residual.cwiseAbs().maxCoeff(), 1e-6) << dyn.base_residual.transpose();

  const Layout& L = controller.layout();
  const Eigen::VectorXd tau_rows = controller.C().middleRows(Layout::torque_offset(), L.nj) * x;
  // The torque rows read τ − h_l, their bounds ±τ_max − h_l: recover h_l from the bounds.
  const Eigen::VectorXd h_l = -(controller.l().segment(Layout::torque_offset(), L.nj) +
                                controller.u().segment(Layout::torque_offset(), L.nj)) / 2;
  EXPECT_LT((tau_rows + h_l - dyn.tau).cwiseAbs().maxCoeff(), 1e-6 * (1 + dyn.tau.cwiseAbs().maxCoeff()));
  for (int j = 0; j < L.nj; ++j)
    EXPECT_LE(std::abs(dyn.tau[j]), model.joints()[j].torque_limit + 1e-6) << model.joints()[j].name;

  const double mu = config.friction_coefficient;
  Eigen::Vector3d total_force = Eigen::Vector3d::Zero();
  for (int i = 0; i < Layout::kContacts; ++i) {
    const Eigen::Vector3d f = x.segment<3>(L.force_index(i, 0));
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

  // Joint acceleration bounds hold.
  for (int j = 0; j < L.nj; ++j) {
    const double qdd = x[L.joint_acc_offset() + j];
    EXPECT_GE(qdd, controller.xl()[L.joint_acc_offset() + j] - 1e-6);
    EXPECT_LE(qdd, controller.xu()[L.joint_acc_offset() + j] + 1e-6);
  }
}

INSTANTIATE_TEST_SUITE_P(PerturbedStates, QpTest, ::testing::Values(1u, 2u, 3u, 4u));

TEST(Qp, FeedforwardTorqueIsEquationTwelve) {
  const model::Model& model = humanoid();
  ControllerConfig config;
  config.feedforward_torque = true;
  WholeBodyController controller(model, config);
  const testing::State s = perturbed_state(model, 9);
  controller.reset(s.q, Eigen::VectorXd::Zero(model.nv()));
  const HandReference hand = testing::hand_reference_near(model, s.q, s.v, Eigen::Vector3d(0.002, 0, 0));
  const StepOutput& out = controller.step(0, s.q, s.v, hand);
  ASSERT_FALSE(out.qp_failed);
  const Independent dyn = evaluate_dynamics(model, s.q, s.v, out.x);
  EXPECT_LT((out.tau_ff - dyn.tau).cwiseAbs().maxCoeff(), 1e-6 * (1 + dyn.tau.cwiseAbs().maxCoeff()));
}

}  // namespace
}  // namespace frugal::control

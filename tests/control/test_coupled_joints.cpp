// The kid's mimic grippers and passive toes in the controller's QP: the coordinates v = T v_r against
// a T built here from the model's couplings; the QP's solution with the followers eliminated and
// with them kept as equality rows checked against the full equations of motion with the couplings'
// constraint forces (M v̇ + h − J_cᵀf = Sᵀτ + J_eqᵀλ), and both methods against each other; a
// passive joint's torque is zero away from its limits and of the limit's sign on one; no heap
// allocation in a period.
#include <gtest/gtest.h>

#include <limits>

#include "../common/no_malloc.hpp"
#include "control/controller.hpp"
#include "fixture.hpp"

// The allocation counters are defined once for this binary, in test_controller.cpp.


namespace frugal::control {
namespace {

using testing::expect_kkt;
using testing::kid;
using testing::perturbed_state;
constexpr double kInf = std::numeric_limits<double>::infinity();

// T (nv × nv_r) from the model's joints alone: the identity on the base and the independent
// joints, the multiplier in the driver's column for each follower.
Eigen::MatrixXd coupling_matrix(const model::Model& model) {
  std::vector<int> column(static_cast<std::size_t>(model.nj()), -1);
  int nr = 6;
  for (int j = 0; j < model.nj(); ++j)
    if (model.joints()[j].kind != model::JointKind::mimic) column[static_cast<std::size_t>(j)] = nr++;
  Eigen::MatrixXd T = Eigen::MatrixXd::Zero(model.nv(), nr);
  T.topLeftCorner(6, 6).setIdentity();
  for (int j = 0; j < model.nj(); ++j) {
    const model::Joint& joint = model.joints()[j];
    if (joint.kind == model::JointKind::mimic)
      T(joint.v_index, column[static_cast<std::size_t>(joint.driver)]) = joint.multiplier;
    else
      T(joint.v_index, column[static_cast<std::size_t>(j)]) = 1;
  }
  return T;
}

ControllerConfig with(MimicMethod method) {
  ControllerConfig config;
  config.mimic_joints = method;
  return config;
}

TEST(CoupledJoints, CoordinatesAreTheCouplingMatrix) {
  const model::Model& model = kid();
  ASSERT_EQ(model.mimic_joints().size(), 6u);
  ASSERT_EQ(model.passive_joints().size(), 2u);
  const Eigen::MatrixXd T = coupling_matrix(model);
  ASSERT_EQ(T.cols(), model.nv() - 6);

  std::mt19937 rng(4);
  std::uniform_real_distribution<double> unit(-1, 1);
  const Eigen::MatrixXd X = Eigen::MatrixXd::NullaryExpr(7, model.nv(), [&] { return unit(rng); });
  const Eigen::MatrixXd Y = Eigen::MatrixXd::NullaryExpr(model.nv(), 5, [&] { return unit(rng); });

  const JointCoordinates eliminate(model, MimicMethod::Eliminate), constrain(model, MimicMethod::Constrain);
  EXPECT_TRUE(eliminate.eliminated());
  EXPECT_FALSE(constrain.eliminated());
  EXPECT_EQ(eliminate.nv(), T.cols());
  EXPECT_EQ(constrain.nv(), model.nv());
  for (const JointCoordinates* c : {&eliminate, &constrain}) {
    EXPECT_EQ(c->reduced_nv(), T.cols());
    EXPECT_EQ(c->torque_joints().size(), 30u);  // 28 servoed, 2 passive
    Eigen::MatrixXd rows(c->reduced_nv(), Y.cols());
    c->to_reduced_rows(Y, rows);
    EXPECT_LT((rows - T.transpose() * Y).cwiseAbs().maxCoeff(), 1e-15);
    Eigen::VectorXd h(c->reduced_nv());
    c->to_reduced_vector(Y.col(0), h);
    EXPECT_LT((h - T.transpose() * Y.col(0)).cwiseAbs().maxCoeff(), 1e-15);
  }
  Eigen::MatrixXd cols(X.rows(), eliminate.nv());
  eliminate.to_variables(X, cols);
  EXPECT_LT((cols - X * T).cwiseAbs().maxCoeff(), 1e-15);
  const Eigen::VectorXd vr = Eigen::VectorXd::NullaryExpr(eliminate.nv(), [&] { return unit(rng); });
  Eigen::VectorXd v(model.nv());
  eliminate.to_model(vr, v);
  EXPECT_LT((v - T * vr).cwiseAbs().maxCoeff(), 1e-15);
  // Chains are resolved: l_grip_b_tip follows l_grip_b, which follows l_grip, so it follows l_grip with 0.5.
  const model::Joint& tip = model.joints()[model.joint_index("l_grip_b_tip")];
  EXPECT_EQ(model.joints()[tip.driver].name, "l_grip");
  EXPECT_DOUBLE_EQ(tip.multiplier, 0.5);
}

TEST(CoupledJoints, LayoutOfBothMethods) {
  const model::Model& model = kid();
  WholeBodyController eliminated(model, with(MimicMethod::Eliminate)), constrained(model, with(MimicMethod::Constrain));
  constrained.step(model.nominal_q(), Eigen::VectorXd::Zero(model.nv()));
  const Layout& e = eliminated.layout();
  const Layout& c = constrained.layout();
  EXPECT_EQ(e.nv, 36);
  EXPECT_EQ(e.n, 36 + 24);
  EXPECT_EQ(e.m, 6 + 12 + 32 + 30);
  EXPECT_EQ(eliminated.mimic_coupling().row_count(), 0);
  EXPECT_EQ(c.nv, 42);
  EXPECT_EQ(c.n, 42 + 24);
  EXPECT_EQ(c.m, 6 + 6 + 12 + 32 + 30);
  EXPECT_EQ(constrained.mimic_coupling().rows(), (Slot{6, 6}));
  EXPECT_EQ(constrained.torque_limits().rows(), (Slot{56, 30}));
  // The coupling rows: v̇_f − m v̇_d, bounds 0.
  const Slot mr = constrained.mimic_coupling().rows();
  const auto& followers = constrained.coordinates().followers();
  for (int i = 0; i < mr.size; ++i) {
    const auto& f = followers[static_cast<std::size_t>(i)];
    Eigen::RowVectorXd row = Eigen::RowVectorXd::Zero(c.n);
    row[f.v] = 1;
    row[model.joints()[f.driver_joint].v_index] = -f.multiplier;
    EXPECT_EQ(constrained.C().row(mr.offset + i), row);
    EXPECT_EQ(constrained.l()[mr.offset + i], 0);
    EXPECT_EQ(constrained.u()[mr.offset + i], 0);
  }
}

struct Physics {
  Eigen::VectorXd residual;  // M v̇ + h − J_cᵀ f (the model's nv): Sᵀτ + J_eqᵀλ
  Eigen::VectorXd tau;       // Tᵀ residual, joint part: the torque of each independent joint
};

Physics physics(const model::Model& model, const WholeBodyController& c, const testing::State& s, const StepOutput& out) {
  model::Data data(model);
  model::compute_terms(model, data, s.q, s.v);
  Eigen::VectorXd JcTf = Eigen::VectorXd::Zero(model.nv());
  model::Matrix3X Jp(3, model.nv());
  for (int k = 0; k < c.contact_count(); ++k)
    for (int i = 0; i < c.contact(k).point_count(); ++i) {
      model::point_jacobian(model, data, c.contact(k).points()[i], Jp);
      JcTf += Jp.transpose() * out.x.segment<3>(c.contact(k).forces().offset + 3 * i);
    }
  Physics p;
  p.residual = data.M * out.qdd + data.h - JcTf;
  p.tau = (coupling_matrix(model).transpose() * p.residual).tail(model.nv() - 6 - 6);
  return p;
}

// The solution obeys the equations of motion with the couplings' forces: the base rows vanish, the
// followers move with their drivers, each independent joint's torque (its row plus its followers')
// is within its limit (zero for the passive toes, which are away from their limits here), and the
// feed-forward torque is that torque (none for followers).
void expect_coupled_physics(const model::Model& model, const WholeBodyController& c, const testing::State& s,
                            const StepOutput& out) {
  const Physics p = physics(model, c, s, out);
  EXPECT_LT(p.residual.head(6).cwiseAbs().maxCoeff(), 1e-6) << p.residual.head(6).transpose();
  for (int k : model.mimic_joints()) {
    const model::Joint& f = model.joints()[k];
    EXPECT_NEAR(out.qdd[f.v_index], f.multiplier * out.qdd[model.joints()[f.driver].v_index], 1e-7) << f.name;
    EXPECT_EQ(out.servo.tau_ff[k], 0) << f.name;
  }
  const std::vector<int>& joints = c.torque_limits().joints();
  ASSERT_EQ(static_cast<int>(joints.size()), p.tau.size());
  const double scale = 1 + p.tau.cwiseAbs().maxCoeff();
  for (std::size_t i = 0; i < joints.size(); ++i) {
    const model::Joint& j = model.joints()[joints[i]];
    const double tau = p.tau[static_cast<Eigen::Index>(i)];
    if (j.kind == model::JointKind::passive) EXPECT_NEAR(tau, 0, 1e-6 * scale) << j.name;
    else EXPECT_LE(std::abs(tau), j.torque_limit + 1e-6) << j.name;
    EXPECT_NEAR(out.servo.tau_ff[joints[i]], tau, 1e-6 * scale) << j.name;
  }
}

class KidQp : public ::testing::TestWithParam<unsigned> {};

TEST_P(KidQp, BothMethodsObeyTheCoupledDynamicsAndAgree) {
  const model::Model& model = kid();
  const testing::State s = perturbed_state(model, GetParam(), 0.03, 0.2);
  std::vector<Eigen::VectorXd> qdd, forces;
  for (MimicMethod method : {MimicMethod::Eliminate, MimicMethod::Constrain}) {
    WholeBodyController c(model, with(method));
    c.reset(model.nominal_q(), Eigen::VectorXd::Zero(model.nv()));
    c.set_frame_target(0, testing::hand_reference_near(model, s.q, s.v, Eigen::Vector3d(0.005, 0.01, -0.01)));
    const StepOutput& out = c.step(s.q, s.v);
    ASSERT_EQ(out.status, qp::Status::Optimal) << to_string(method);
    expect_kkt(c);
    expect_coupled_physics(model, c, s, out);
    qdd.push_back(out.qdd);
    forces.push_back(out.x.segment(c.layout().forces.offset, c.layout().forces.size));
  }
  // One problem in two coordinate systems: the same accelerations and forces.
  EXPECT_LT((qdd[0] - qdd[1]).cwiseAbs().maxCoeff(), 1e-6 * (1 + qdd[0].cwiseAbs().maxCoeff()));
  EXPECT_LT((forces[0] - forces[1]).cwiseAbs().maxCoeff(), 1e-6 * (1 + forces[0].cwiseAbs().maxCoeff()));
}

INSTANTIATE_TEST_SUITE_P(PerturbedStates, KidQp, ::testing::Values(1u, 2u, 3u));

// A passive toe on its upper limit (q = 0, the standing posture) is held there by the limit: its
// torque row allows τ ≤ 0 only, and its acceleration may not take it further into the limit. Away
// from its limits it is free with τ = 0.
TEST(CoupledJoints, PassiveJointRestsOnItsLimit) {
  const model::Model& model = kid();
  const int toe = model.joint_index("l_toe");
  const model::Joint& joint = model.joints()[toe];
  ASSERT_EQ(joint.kind, model::JointKind::passive);
  ASSERT_EQ(joint.upper, 0);
  WholeBodyController c(model, {});
  int row = -1, variable = -1;
  for (std::size_t i = 0; i < c.torque_limits().joints().size(); ++i)
    if (c.torque_limits().joints()[i] == toe) row = c.torque_limits().rows().offset + static_cast<int>(i);
  for (std::size_t i = 0; i < c.coordinates().variable_joints().size(); ++i)
    if (c.coordinates().variable_joints()[i] == toe) variable = 6 + static_cast<int>(i);
  ASSERT_GE(row, 0);
  ASSERT_GE(variable, 0);

  testing::State s{model.nominal_q(), Eigen::VectorXd::Zero(model.nv())};
  s.q[joint.q_index] = -0.002;  // within damper_security_rad of the upper limit
  s.v[joint.v_index] = 0.1;     // moving into it
  c.reset(s.q, s.v);
  const StepOutput& on = c.step(s.q, s.v);
  ASSERT_FALSE(on.qp_failed);
  EXPECT_EQ(c.l()[row], -kInf);
  EXPECT_LT(c.u()[row], kInf);
  EXPECT_EQ(c.xl()[variable], -kInf);
  EXPECT_DOUBLE_EQ(c.xu()[variable], -0.1 * c.config().control_frequency_hz);
  EXPECT_LE(on.x[variable], c.xu()[variable] + 1e-9);
  const Physics p = physics(model, c, s, on);
  const auto it = std::find(c.torque_limits().joints().begin(), c.torque_limits().joints().end(), toe);
  EXPECT_LE(p.tau[it - c.torque_limits().joints().begin()], 1e-6);  // the limit pushes down

  s.q[joint.q_index] = -0.3;  // free
  c.reset(s.q, s.v);
  const StepOutput& off = c.step(s.q, s.v);
  ASSERT_FALSE(off.qp_failed);
  EXPECT_EQ(c.l()[row], c.u()[row]);
  EXPECT_EQ(c.xl()[variable], -kInf);
  EXPECT_EQ(c.xu()[variable], kInf);
  EXPECT_NEAR(physics(model, c, s, off).tau[it - c.torque_limits().joints().begin()], 0, 1e-6);
}

// With followers eliminated, a driver's acceleration bounds are its own and its followers' (divided
// by the multiplier): the set the constrained QP allows through v̇_f = m v̇_d. Near the gripper's
// upper limit, where the driver's and the followers' dampers engage.
TEST(CoupledJoints, DriverBoundsIncludeTheFollowers) {
  const model::Model& model = kid();
  testing::State s{model.nominal_q(), Eigen::VectorXd::Zero(model.nv())};
  const model::Joint& grip = model.joints()[model.joint_index("l_grip")];
  s.q[grip.q_index] = grip.upper - 0.03;
  s.v[grip.v_index] = 0.4;
  for (int k : model.mimic_joints()) {
    const model::Joint& f = model.joints()[k];
    s.q[f.q_index] = f.offset + f.multiplier * s.q[model.joints()[f.driver].q_index];
    s.v[f.v_index] = f.multiplier * s.v[model.joints()[f.driver].v_index];
  }
  s.q[model.joints()[model.joint_index("l_grip_b")].q_index] -= 0.004;  // a follower lagging (as in the simulation)
  WholeBodyController eliminated(model, with(MimicMethod::Eliminate)), constrained(model, with(MimicMethod::Constrain));
  eliminated.step(s.q, s.v);
  constrained.step(s.q, s.v);
  const auto& variables = eliminated.coordinates().variable_joints();
  for (std::size_t i = 0; i < variables.size(); ++i) {
    const int d = variables[i];
    const int xe = 6 + static_cast<int>(i), xc = model.joints()[d].v_index;
    double lo = constrained.xl()[xc], hi = constrained.xu()[xc];
    for (int k : model.mimic_joints()) {
      const model::Joint& f = model.joints()[k];
      if (f.driver != d) continue;
      double flo = constrained.xl()[f.v_index] / f.multiplier, fhi = constrained.xu()[f.v_index] / f.multiplier;
      if (f.multiplier < 0) std::swap(flo, fhi);
      lo = std::max(lo, flo);
      hi = std::min(hi, fhi);
    }
    EXPECT_DOUBLE_EQ(eliminated.xl()[xe], lo) << model.joints()[d].name;
    EXPECT_DOUBLE_EQ(eliminated.xu()[xe], hi) << model.joints()[d].name;
  }
  // The gripper's bound is its lagging follower's, tighter than its own.
  const int xg = 6 + static_cast<int>(std::find(variables.begin(), variables.end(), model.joint_index("l_grip")) - variables.begin());
  EXPECT_LT(eliminated.xu()[xg], constrained.xu()[grip.v_index]);
}

TEST(CoupledJoints, StepDoesNotAllocate) {
  const model::Model& model = kid();
  for (MimicMethod method : {MimicMethod::Eliminate, MimicMethod::Constrain}) {
    ControllerConfig config = with(method);
    config.update_ratio = 2;
    WholeBodyController controller(model, config);
    testing::State s = perturbed_state(model, 5, 0.02, 0.1);
    controller.reset(s.q, s.v);
    controller.step(s.q, s.v);  // warm-up outside the scope
    frugal::testing::NoMallocScope scope;
    for (int i = 0; i < 5; ++i) {
      controller.step(s.q, s.v);
      s.v *= 0.9;
    }
    EXPECT_EQ(scope.allocations(), 0) << to_string(method);
  }
}

}  // namespace
}  // namespace frugal::control

// Controller behaviour over several periods: update ratio (frozen G, C), noise reproducibility,
// the QP-failure path, the double integration, misuse errors and no heap allocation in step().
#include <gtest/gtest.h>

#include "../common/no_malloc.hpp"
#include "control/controller.hpp"
#include "fixture.hpp"

FRUGAL_DEFINE_ALLOCATION_COUNTER
FRUGAL_DEFINE_MALLOC_COUNTER

namespace frugal::control {
namespace {

using testing::humanoid;
using testing::perturbed_state;

// A short open-loop state sequence: the state drifts along v so that every period differs.
struct Sequence {
  Eigen::VectorXd q, v;
  const model::Model& model;
  explicit Sequence(const model::Model& m, unsigned seed) : model(m) {
    const testing::State s = perturbed_state(m, seed, 0.03, 0.2);
    q = s.q;
    v = s.v;
  }
  void advance(double dt) {
    Eigen::VectorXd q1(q.size());
    model::integrate(model, q, v, dt, q1);
    q = q1;
  }
};

TEST(Controller, UpdateRatioFreezesGAndC) {
  const model::Model& model = humanoid();
  ControllerConfig config;
  config.update_ratio = 3;
  WholeBodyController controller(model, config);
  Sequence seq(model, 21);
  controller.reset(seq.q, Eigen::VectorXd::Zero(model.nv()));
  const HandReference hand = testing::hand_reference_near(model, seq.q, seq.v, Eigen::Vector3d(0.01, 0, 0));
  Eigen::MatrixXd C_frozen, G_frozen;
  Eigen::VectorXd a_prev, l_prev;
  for (int i = 0; i < 7; ++i) {
    const StepOutput& out = controller.step(i / 200.0, seq.q, seq.v, hand);
    EXPECT_EQ(out.refactorized, i % 3 == 0) << "period " << i;
    EXPECT_FALSE(out.qp_failed) << "period " << i;
    if (out.refactorized) {
      if (i > 0) EXPECT_NE(controller.C(), C_frozen) << "a refresh must rebuild C from the new state";
      C_frozen = controller.C();
      G_frozen = controller.G();
    } else {
      EXPECT_EQ(controller.C(), C_frozen) << "period " << i;
      EXPECT_EQ(controller.G(), G_frozen) << "period " << i;
      EXPECT_NE(controller.a(), a_prev) << "the vectors follow the current state";
      EXPECT_NE(controller.l(), l_prev);
    }
    a_prev = controller.a();
    l_prev = controller.l();
    seq.advance(1 / 200.0);
  }
}

TEST(Controller, FrozenPeriodUsesFrozenRowsWithCurrentTargets) {
  // Between refreshes a = −R_frozenᵀ W s_now − posture: identical to a controller refreshed at the
  // frozen state but fed the vectors of the current state.
  const model::Model& model = humanoid();
  ControllerConfig config;
  config.update_ratio = 2;
  WholeBodyController controller(model, config);
  Sequence seq(model, 4);
  controller.reset(seq.q, Eigen::VectorXd::Zero(model.nv()));
  const HandReference hand = testing::hand_reference_near(model, seq.q, seq.v, Eigen::Vector3d(0, 0.01, 0));
  controller.step(0, seq.q, seq.v, hand);
  const Eigen::MatrixXd R_frozen = controller.dense_task_rows();
  seq.advance(0.02);
  controller.step(0.005, seq.q, seq.v, hand);
  EXPECT_EQ(controller.dense_task_rows(), R_frozen);
  const Layout& L = controller.layout();
  Eigen::VectorXd a = Eigen::VectorXd::Zero(L.n());
  a.head(L.nv) = -R_frozen.transpose() * controller.dense_task_weights().cwiseProduct(controller.dense_task_targets());
  a.segment(L.joint_acc_offset(), L.nj) -= controller.posture_weights().cwiseProduct(controller.posture_targets());
  EXPECT_LT((a - controller.a()).head(L.nv).cwiseAbs().maxCoeff(), 1e-9 * (1 + a.cwiseAbs().maxCoeff()));
}

TEST(Controller, NoiseIsReproducibleAndBounded) {
  const model::Model& model = humanoid();
  ControllerConfig clean_config;
  ControllerConfig noisy_config;
  noisy_config.noise = 0.5;
  noisy_config.seed = 42;
  WholeBodyController clean(model, clean_config), noisy_a(model, noisy_config), noisy_b(model, noisy_config);
  ControllerConfig other_seed = noisy_config;
  other_seed.seed = 43;
  WholeBodyController noisy_c(model, other_seed);
  Sequence seq(model, 8);
  for (auto* c : {&clean, &noisy_a, &noisy_b, &noisy_c}) c->reset(seq.q, Eigen::VectorXd::Zero(model.nv()));
  const HandReference hand = testing::hand_reference_near(model, seq.q, seq.v, Eigen::Vector3d(0, 0, 0.01));
  for (int i = 0; i < 3; ++i) {
    const Eigen::VectorXd x_clean = clean.step(0, seq.q, seq.v, hand).x;
    const StepOutput& a = noisy_a.step(0, seq.q, seq.v, hand);
    const StepOutput& b = noisy_b.step(0, seq.q, seq.v, hand);
    const StepOutput& c = noisy_c.step(0, seq.q, seq.v, hand);
    EXPECT_EQ(a.x, b.x);
    EXPECT_EQ(a.q_ref, b.q_ref);
    EXPECT_NE(a.x, c.x);
    const Eigen::VectorXd sigma = a.x - x_clean;
    EXPECT_LE(sigma.cwiseAbs().maxCoeff(), noisy_config.noise);
    EXPECT_GT(sigma.cwiseAbs().minCoeff(), 0.0);                 // every component is perturbed
    EXPECT_NEAR(sigma.mean(), 0.0, 0.2);                        // 72 samples of U(−0.5, 0.5)
    EXPECT_EQ(a.qdd, a.x.head(model.nv()));                     // the noisy v̇ is what is integrated
    seq.advance(0.005);
  }
}

TEST(Controller, DoubleIntegrationOfTheAcceleration) {
  const model::Model& model = humanoid();
  for (auto anchor : {ControllerConfig::Anchor::Reference, ControllerConfig::Anchor::Measured}) {
    ControllerConfig config;
    config.integration_anchor = anchor;
    config.reference_sampling = ControllerConfig::ReferenceSampling::Held;
    config.reference_lead = 1;  // the references are the integrator's state itself
    WholeBodyController controller(model, config);
    Sequence seq(model, 5);
    controller.reset(seq.q, seq.v);
    const HandReference hand = testing::hand_reference_near(model, seq.q, seq.v, Eigen::Vector3d::Zero());
    const double dt = 1 / config.control_frequency_hz;
    Eigen::VectorXd q_prev(model.nj()), v_prev(model.nj());
    for (int j = 0; j < model.nj(); ++j) {
      q_prev[j] = seq.q[7 + j];
      v_prev[j] = seq.v[6 + j];
    }
    for (int i = 0; i < 3; ++i) {
      Eigen::VectorXd q_meas = seq.q.tail(model.nj()), v_meas = seq.v.tail(model.nj());
      const StepOutput& out = controller.step(i * dt, seq.q, seq.v, hand);
      const Eigen::VectorXd qdd = out.qdd.tail(model.nj());
      const Eigen::VectorXd q0 = anchor == ControllerConfig::Anchor::Reference ? q_prev : q_meas;
      const Eigen::VectorXd v0 = anchor == ControllerConfig::Anchor::Reference ? v_prev : v_meas;
      EXPECT_LT((out.v_ref - (v0 + qdd * dt)).cwiseAbs().maxCoeff(), 1e-12);
      EXPECT_LT((out.q_ref - (q0 + v0 * dt + 0.5 * qdd * dt * dt)).cwiseAbs().maxCoeff(), 1e-12);
      q_prev = out.q_ref;
      v_prev = out.v_ref;
      seq.advance(dt);
      seq.v *= 0.9;  // measured state differs from the references
    }
  }
}

TEST(Controller, ReferenceLeadEvaluatesTheIntegralInsideThePeriod) {
  const model::Model& model = humanoid();
  ControllerConfig config;
  config.integration_anchor = ControllerConfig::Anchor::Measured;
  config.reference_sampling = ControllerConfig::ReferenceSampling::Held;
  config.reference_lead = 0.5;
  WholeBodyController controller(model, config);
  Sequence seq(model, 15);
  controller.reset(seq.q, seq.v);
  const HandReference hand = testing::hand_reference_near(model, seq.q, seq.v, Eigen::Vector3d::Zero());
  const double s = 0.5 / config.control_frequency_hz;
  const StepOutput& out = controller.step(0, seq.q, seq.v, hand);
  const Eigen::VectorXd qdd = out.qdd.tail(model.nj());
  const Eigen::VectorXd q0 = seq.q.tail(model.nj()), v0 = seq.v.tail(model.nj());
  EXPECT_LT((out.v_ref - (v0 + qdd * s)).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((out.q_ref - (q0 + v0 * s + 0.5 * qdd * s * s)).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(Controller, FailureGivesFiniteOutputsAndIsCounted) {
  const model::Model& model = humanoid();
  ControllerConfig config;
  // Nearly no torque and no friction: the passive robot cannot hold both feet in place with vertical
  // forces alone, so the QP is infeasible.
  config.torque_limit_scale = 1e-6;
  config.friction_coefficient = 1e-6;
  config.feedforward_torque = true;
  config.integration_anchor = ControllerConfig::Anchor::Reference;
  config.reference_sampling = ControllerConfig::ReferenceSampling::Held;
  config.reference_lead = 1;
  WholeBodyController controller(model, config);
  Sequence seq(model, 6);
  controller.reset(seq.q, seq.v);
  const HandReference hand = testing::hand_reference_near(model, seq.q, seq.v, Eigen::Vector3d::Zero());
  const double dt = 1 / config.control_frequency_hz;
  Eigen::VectorXd v_ref_prev = seq.v.tail(model.nj()), q_ref_prev = seq.q.tail(model.nj());
  for (int i = 0; i < 3; ++i) {
    const StepOutput& out = controller.step(i * dt, seq.q, seq.v, hand);
    EXPECT_TRUE(out.qp_failed);
    EXPECT_NE(out.status, qp::Status::Optimal);
    EXPECT_EQ(out.qp_failures, i + 1);
    EXPECT_TRUE(out.q_ref.allFinite() && out.v_ref.allFinite() && out.tau_ff.allFinite() && out.x.allFinite());
    // The fallback stops the reference velocity within the period.
    EXPECT_LT(out.v_ref.cwiseAbs().maxCoeff(), 1e-12);
    // Reference anchoring: q^u advances by the mean of the old and the new (zero) reference velocity.
    EXPECT_LT((out.q_ref - (q_ref_prev + 0.5 * v_ref_prev * dt)).cwiseAbs().maxCoeff(), 1e-12);
    q_ref_prev = out.q_ref;
    v_ref_prev = out.v_ref;
    seq.advance(dt);
  }

  // With the default (measured) anchoring the fallback decelerates the measured joint velocity to rest.
  ControllerConfig held;
  held.torque_limit_scale = 1e-6;
  held.friction_coefficient = 1e-6;
  held.reference_sampling = ControllerConfig::ReferenceSampling::Held;
  WholeBodyController c1(model, held);
  c1.reset(seq.q, seq.v);
  const double lead = held.reference_lead;
  const StepOutput& o1 = c1.step(0, seq.q, seq.v, hand);
  EXPECT_TRUE(o1.qp_failed);
  EXPECT_LT((o1.v_ref - (1 - lead) * seq.v.tail(model.nj())).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_TRUE(o1.q_ref.allFinite() && o1.tau_ff.allFinite());
  // Sampled at the servo rate (the default), the fallback's reference velocity reaches rest at the period's end.
  ControllerConfig servo = held;
  servo.reference_sampling = ControllerConfig::ReferenceSampling::ServoRate;
  WholeBodyController c3(model, servo);
  c3.reset(seq.q, seq.v);
  EXPECT_TRUE(c3.step(0, seq.q, seq.v, hand).qp_failed);
  Eigen::VectorXd q_s(model.nj()), v_s(model.nj());
  c3.servo_references(1 / servo.control_frequency_hz, q_s, v_s);
  EXPECT_LT(v_s.cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_TRUE(q_s.allFinite());

  // An iteration cap of one active-set change is also a failure, handled the same way.
  ControllerConfig capped;
  capped.qp.max_iterations = 1;
  WholeBodyController c2(model, capped);
  c2.reset(seq.q, seq.v);
  const StepOutput& out = c2.step(0, seq.q, seq.v, hand);
  EXPECT_TRUE(out.qp_failed);
  EXPECT_EQ(out.status, qp::Status::MaxIterations);
  EXPECT_TRUE(out.q_ref.allFinite() && out.v_ref.allFinite());
}

TEST(Controller, ServoRateReferencesAreTheIntegratedPolynomial) {
  const model::Model& model = humanoid();
  ControllerConfig config;
  ASSERT_EQ(config.reference_sampling, ControllerConfig::ReferenceSampling::ServoRate);  // the default
  config.control_frequency_hz = 50;
  WholeBodyController controller(model, config);
  Sequence seq(model, 21);
  controller.reset(seq.q, seq.v);
  const int nj = model.nj();
  Eigen::VectorXd q_s(nj), v_s(nj);
  // Before the first step the servos hold the state at reset.
  controller.servo_references(0, q_s, v_s);
  EXPECT_EQ(q_s, seq.q.tail(nj));
  EXPECT_EQ(v_s, seq.v.tail(nj));

  const HandReference hand = testing::hand_reference_near(model, seq.q, seq.v, Eigen::Vector3d(0, 0.01, 0));
  const double dt = 1 / config.control_frequency_hz;
  const StepOutput& out = controller.step(0, seq.q, seq.v, hand);
  const Eigen::VectorXd qdd = out.qdd.tail(nj), q0 = seq.q.tail(nj), v0 = seq.v.tail(nj);
  ASSERT_GT(qdd.cwiseAbs().maxCoeff(), 1e-3);  // the polynomial really moves
  EXPECT_LT((out.q_ref - q0).cwiseAbs().maxCoeff(), 1e-15);  // StepOutput: the references at s = 0
  EXPECT_LT((out.v_ref - v0).cwiseAbs().maxCoeff(), 1e-15);
  for (double s : {0.0, 0.3 * dt, dt}) {
    controller.servo_references(s, q_s, v_s);
    EXPECT_LT((q_s - (q0 + v0 * s + 0.5 * qdd * s * s)).cwiseAbs().maxCoeff(), 1e-12) << s;
    EXPECT_LT((v_s - (v0 + qdd * s)).cwiseAbs().maxCoeff(), 1e-12) << s;
  }
  EXPECT_THROW(controller.servo_references(-1e-6, q_s, v_s), std::invalid_argument);
  EXPECT_THROW(controller.servo_references(1.01 * dt, q_s, v_s), std::invalid_argument);
  Eigen::VectorXd short_q(3);
  EXPECT_THROW(controller.servo_references(0, short_q, v_s), std::invalid_argument);

  // Held sampling: the same references whatever s, those of StepOutput.
  config.reference_sampling = ControllerConfig::ReferenceSampling::Held;
  WholeBodyController held(model, config);
  held.reset(seq.q, seq.v);
  const StepOutput& h = held.step(0, seq.q, seq.v, hand);
  for (double s : {0.0, 0.7 * dt}) {
    held.servo_references(s, q_s, v_s);
    EXPECT_EQ(q_s, h.q_ref);
    EXPECT_EQ(v_s, h.v_ref);
  }
}

TEST(Controller, MisuseThrows) {
  const model::Model& model = humanoid();
  ControllerConfig bad;
  bad.update_ratio = 0;
  EXPECT_THROW(WholeBodyController(model, bad), std::invalid_argument);
  bad = {};
  bad.force_weight = 0;
  EXPECT_THROW(WholeBodyController(model, bad), std::invalid_argument);
  bad = {};
  bad.damper_security_rad = 0.2;
  EXPECT_THROW(WholeBodyController(model, bad), std::invalid_argument);

  WholeBodyController controller(model, {});
  const HandReference hand;
  Eigen::VectorXd q = model.nominal_q(), v = Eigen::VectorXd::Zero(model.nv());
  EXPECT_THROW(controller.step(0, q.head(10), v, hand), std::invalid_argument);
  EXPECT_THROW(controller.step(0, q, v.head(3), hand), std::invalid_argument);
  q[9] = std::nan("");
  EXPECT_THROW(controller.step(0, q, v, hand), std::invalid_argument);
  EXPECT_THROW(controller.reset(q, v), std::invalid_argument);
}

TEST(Controller, StepDoesNotAllocate) {
  const model::Model& model = humanoid();
  for (int variant = 0; variant < 3; ++variant) {
    ControllerConfig config;
    if (variant == 1) {
      config.update_ratio = 3;
      config.warm_start = true;
      config.noise = 0.01;
      config.feedforward_torque = true;
      config.reference_sampling = ControllerConfig::ReferenceSampling::Held;
    }
    if (variant == 2) {  // the failure path
      config.torque_limit_scale = 1e-6;
      config.friction_coefficient = 1e-6;
    }
    WholeBodyController controller(model, config);
    Sequence seq(model, 13);
    controller.reset(seq.q, seq.v);
    const HandReference hand = testing::hand_reference_near(model, seq.q, seq.v, Eigen::Vector3d(0, 0.01, 0));
    Eigen::VectorXd q_servo(model.nj()), v_servo(model.nj());
    controller.step(0, seq.q, seq.v, hand);  // warm-up outside the scope
    frugal::testing::NoMallocScope scope;
    for (int i = 1; i < 7; ++i) {
      controller.step(i * 0.005, seq.q, seq.v, hand);
      for (int k = 0; k < 5; ++k) controller.servo_references(k * 0.001, q_servo, v_servo);  // the servo loop's reads
      seq.v *= 0.99;
    }
    EXPECT_EQ(scope.allocations(), 0) << "variant " << variant;
  }
}

TEST(Controller, AllocationCounterSeesEigenAllocations) {
  // The no-allocation test above is only as good as its counter: Eigen's own check is compiled out
  // in Release, so the counter must see Eigen's std::malloc.
  frugal::testing::NoMallocScope scope;
  Eigen::internal::set_is_malloc_allowed(true);
  Eigen::VectorXd v = Eigen::VectorXd::Ones(100);
  EXPECT_GT(scope.allocations(), 0);
  EXPECT_EQ(v.sum(), 100);
}

}  // namespace
}  // namespace frugal::control

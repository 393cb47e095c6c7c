// The controller as the orchestrator of its lists: the layout built from them, the objective
// stacked from the tasks' rows, update ratio (frozen G, C), a second frame task from configuration
// alone, contacts switched by vectors, noise reproducibility, the QP-failure path, the servo
// reference it produces, misuse errors and no heap allocation in step().
#include <gtest/gtest.h>

#include <limits>

#include "../common/no_malloc.hpp"
#include "control/controller.hpp"
#include "fixture.hpp"

FRUGAL_DEFINE_ALLOCATION_COUNTER
FRUGAL_DEFINE_MALLOC_COUNTER

namespace frugal::control {
namespace {

using testing::humanoid;
using testing::perturbed_state;
using Sampling = model::ServoReference::Sampling;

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

TEST(Controller, LayoutIsBuiltFromTheLists) {
  const model::Model& model = humanoid();
  WholeBodyController c(model, {});
  const Layout& L = c.layout();
  const int nv = model.nv(), nj = model.nj();
  EXPECT_EQ(L.n, nv + 3 * 8);
  EXPECT_EQ(L.m, 6 + 2 * 6 + 8 * 4 + nj);
  EXPECT_EQ(L.dense_rows, 9);
  EXPECT_EQ(c.G().rows(), L.n);
  EXPECT_EQ(c.C().rows(), L.m);
  // Every row and variable is owned exactly once, in the documented order.
  EXPECT_EQ(c.dynamics().rows(), (Slot{0, 6}));
  EXPECT_EQ(c.contact_acceleration(0).rows(), (Slot{6, 6}));
  EXPECT_EQ(c.contact_acceleration(1).rows(), (Slot{12, 6}));
  EXPECT_EQ(c.friction_pyramids(0).rows(), (Slot{18, 16}));
  EXPECT_EQ(c.friction_pyramids(1).rows(), (Slot{34, 16}));
  EXPECT_EQ(c.torque_limits().rows(), (Slot{50, nj}));
  EXPECT_EQ(c.torque_limits().rows().end(), L.m);
  EXPECT_EQ(c.contact(0).forces(), (Slot{nv, 12}));
  EXPECT_EQ(c.contact(1).forces(), (Slot{nv + 12, 12}));
  EXPECT_EQ(c.posture_task().variables(), (Slot{6, nj}));
  EXPECT_EQ(c.joint_limits().variables(), (Slot{6, nj}));
  EXPECT_EQ(c.force_regularization().variables(), (Slot{nv, 24}));
  EXPECT_EQ(c.frame_task(0).rows(), (Slot{0, 6}));
  EXPECT_EQ(c.com_task().rows(), (Slot{6, 3}));
  EXPECT_EQ(c.frame_task_count(), 1);
  EXPECT_EQ(c.frame_task(0).frame(), model.left_hand());
}

// G and a rebuilt independently from the rows, targets and weights the controller reports.
void expect_objective_from_terms(const WholeBodyController& c) {
  const Layout& L = c.layout();
  const Eigen::MatrixXd& R = c.dense_task_rows();
  Eigen::MatrixXd R_full = Eigen::MatrixXd::Zero(L.dense_rows + L.n, L.n);
  Eigen::VectorXd s_full(R_full.rows()), W_full(R_full.rows());
  R_full.topLeftCorner(L.dense_rows, L.nv) = R;
  s_full.head(L.dense_rows) = c.dense_task_targets();
  W_full.head(L.dense_rows) = c.dense_task_weights();
  for (int i = 0; i < L.n; ++i) {  // the diagonal terms are selection rows
    R_full(L.dense_rows + i, i) = 1;
    s_full[L.dense_rows + i] = c.diagonal_task_targets()[i];
    W_full[L.dense_rows + i] = c.diagonal_task_weights()[i];
  }
  const Eigen::MatrixXd G = R_full.transpose() * W_full.asDiagonal() * R_full;
  const Eigen::VectorXd a = -R_full.transpose() * W_full.asDiagonal() * s_full;
  EXPECT_LT((G - c.G()).cwiseAbs().maxCoeff(), 1e-9 * G.cwiseAbs().maxCoeff());
  EXPECT_LT((a - c.a()).cwiseAbs().maxCoeff(), 1e-9 * (1 + a.cwiseAbs().maxCoeff()));
}

TEST(Controller, ObjectiveIsStackedFromTheTasks) {
  const model::Model& model = humanoid();
  ControllerConfig config;
  WholeBodyController controller(model, config);
  const testing::State state = perturbed_state(model, 7);
  controller.reset(state.q, Eigen::VectorXd::Zero(model.nv()));
  controller.set_frame_target(0, testing::hand_reference_near(model, state.q, state.v, Eigen::Vector3d(0.01, 0, 0)));
  controller.step(state.q, state.v);
  expect_objective_from_terms(controller);
  const Layout& L = controller.layout();
  // The terms are those of the tasks: the hand's and the CoM's rows, the posture and the forces.
  model::Data data(model);
  model::compute_terms(model, data, state.q, state.v);
  model::Matrix6X J(6, model.nv());
  model::frame_jacobian(model, data, model.left_hand(), J);
  EXPECT_EQ(controller.dense_task_rows().topRows(6), J);
  EXPECT_EQ(controller.dense_task_rows().bottomRows(3), data.J_com);
  const Eigen::VectorXd w_post = controller.diagonal_task_weights().segment(L.joint_accelerations.offset, L.nj);
  EXPECT_EQ(w_post, controller.posture_task().weights());
  for (int j : model.group("left_arm")) EXPECT_EQ(w_post[j], config.posture.group_weights.at("left_arm"));
  EXPECT_EQ(w_post[model.joint_index("l_knee")], config.posture.weight);
  EXPECT_EQ(controller.diagonal_task_weights().segment(L.forces.offset, L.forces.size),
            Eigen::VectorXd::Constant(L.forces.size, config.force_regularization.weight));
  EXPECT_EQ(controller.diagonal_task_weights().head(6), Eigen::VectorXd::Zero(6));  // the base: no diagonal term
}

// A second frame task is a few lines of configuration; its rows join G and a, and the QP's
// solution gives the right hand the acceleration its PD target asks for.
TEST(Controller, RightHandTaskIsTracked) {
  const model::Model& model = humanoid();
  ControllerConfig config;
  FrameTaskConfig right_hand;
  right_hand.frame = "right_hand";
  right_hand.gain = 400;
  config.frame_tasks.push_back(right_hand);
  config.posture.group_weights["right_arm"] = 1;  // let the arm move, as for the left one

  Sequence seq(model, 31);
  const FrameReference rh_target =
      testing::hand_reference_near(model, seq.q, seq.v, Eigen::Vector3d(0.02, 0.01, -0.015), model.right_hand());
  auto right_hand_residual = [&](const WholeBodyController& c) {
    // ë − ë* of the right hand at the QP's solution, from the model alone.
    model::Data data(model);
    model::compute_terms(model, data, seq.q, seq.v);
    model::Matrix6X J(6, model.nv());
    model::frame_jacobian(model, data, model.right_hand(), J);
    const Eigen::VectorXd acc = J * c.solver().x().head(model.nv()) + model::frame_drift(model, data, model.right_hand());
    const PoseError err = pose_error(model::frame_pose(model, data, model.right_hand()),
                                     model::frame_velocity(model, data, model.right_hand()), rh_target.pose,
                                     rh_target.velocity);
    const PdGains g = critically_damped(right_hand.gain);
    const model::Vector6 wanted = rh_target.acceleration - g.k * err.e - g.d * err.e_dot;
    return std::pair<double, double>((acc - wanted).norm(), wanted.norm());
  };

  WholeBodyController two_hands(model, config);
  ASSERT_EQ(two_hands.frame_task_count(), 2);
  EXPECT_EQ(two_hands.frame_task(1).frame(), model.right_hand());
  EXPECT_EQ(two_hands.frame_task(1).rows(), (Slot{6, 6}));
  EXPECT_EQ(two_hands.com_task().rows(), (Slot{12, 3}));
  EXPECT_EQ(two_hands.layout().dense_rows, 15);
  two_hands.reset(seq.q, Eigen::VectorXd::Zero(model.nv()));
  two_hands.set_frame_target(1, rh_target);
  const StepOutput& out = two_hands.step(seq.q, seq.v);
  ASSERT_FALSE(out.qp_failed);
  expect_objective_from_terms(two_hands);
  model::Data data(model);
  model::compute_terms(model, data, seq.q, seq.v);
  model::Matrix6X J(6, model.nv());
  model::frame_jacobian(model, data, model.right_hand(), J);
  EXPECT_EQ(two_hands.dense_task_rows().middleRows(6, 6), J);
  EXPECT_EQ(two_hands.dense_task_weights().segment(6, 6),
            (Eigen::VectorXd(6) << 2000, 2000, 2000, 5000, 5000, 5000).finished());
  const auto [tracked, wanted] = right_hand_residual(two_hands);
  ASSERT_GT(wanted, 1.0);  // the target asks for a real motion
  EXPECT_LT(tracked, 0.05 * wanted);

  // Without the task (same posture weights) the right hand does not follow that target.
  ControllerConfig one_hand = config;
  one_hand.frame_tasks.clear();
  WholeBodyController left_only(model, one_hand);
  left_only.reset(seq.q, Eigen::VectorXd::Zero(model.nv()));
  ASSERT_FALSE(left_only.step(seq.q, seq.v).qp_failed);
  const auto [untracked, wanted_again] = right_hand_residual(left_only);
  EXPECT_GT(untracked, 0.5 * wanted_again);
}

TEST(Controller, UpdateRatioFreezesGAndC) {
  const model::Model& model = humanoid();
  ControllerConfig config;
  config.update_ratio = 3;
  WholeBodyController controller(model, config);
  Sequence seq(model, 21);
  controller.reset(seq.q, Eigen::VectorXd::Zero(model.nv()));
  controller.set_frame_target(0, testing::hand_reference_near(model, seq.q, seq.v, Eigen::Vector3d(0.01, 0, 0)));
  Eigen::MatrixXd C_frozen, G_frozen;
  Eigen::VectorXd a_prev, l_prev;
  for (int i = 0; i < 7; ++i) {
    const StepOutput& out = controller.step(seq.q, seq.v);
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
  // Between refreshes a = −R_frozenᵀ W s_now − w_diag ∘ s_diag,now.
  const model::Model& model = humanoid();
  ControllerConfig config;
  config.update_ratio = 2;
  WholeBodyController controller(model, config);
  Sequence seq(model, 4);
  controller.reset(seq.q, Eigen::VectorXd::Zero(model.nv()));
  controller.set_frame_target(0, testing::hand_reference_near(model, seq.q, seq.v, Eigen::Vector3d(0, 0.01, 0)));
  controller.step(seq.q, seq.v);
  const Eigen::MatrixXd R_frozen = controller.dense_task_rows();
  const Eigen::VectorXd s_then = controller.dense_task_targets();
  seq.advance(0.02);
  controller.step(seq.q, seq.v);
  EXPECT_EQ(controller.dense_task_rows(), R_frozen);
  EXPECT_NE(controller.dense_task_targets(), s_then);
  expect_objective_from_terms(controller);
}

// The controller places only the frames it reads (model::TermSelection::frames): in frozen and in
// refreshed periods, every frame task's targets and every contact's acceleration bounds are those
// of a full model pass at the same state, bit for bit.
TEST(Controller, PeriodsReadTheirFramesFresh) {
  const model::Model& model = humanoid();
  ControllerConfig config;
  config.update_ratio = 3;
  config.model_terms = ModelTerms::AtRefresh;
  config.frame_tasks.push_back(FrameTaskConfig{"right_hand", 400, 2000, 5000});
  WholeBodyController controller(model, config);
  Sequence seq(model, 21);
  controller.reset(seq.q, Eigen::VectorXd::Zero(model.nv()));
  controller.set_frame_target(0, testing::hand_reference_near(model, seq.q, seq.v, Eigen::Vector3d(0, 0.01, 0)));
  model::Data full(model);
  int frozen = 0;
  for (int i = 0; i < 7; ++i) {
    const StepOutput& out = controller.step(seq.q, seq.v);
    frozen += out.refactorized ? 0 : 1;
    model::compute_terms(model, full, seq.q, seq.v);
    for (int t = 0; t < controller.frame_task_count(); ++t) {
      const FrameTask& task = controller.frame_task(t);
      Eigen::VectorXd s(FrameTask::kRows);
      task.update_targets(model, full, s);
      EXPECT_EQ(s, controller.dense_task_targets().segment(task.rows().offset, task.rows().size)) << "period " << i << ", task " << t;
    }
    for (int k = 0; k < controller.contact_count(); ++k) {
      const Slot rows = controller.contact_acceleration(k).rows();
      Eigen::VectorXd l(rows.size), u(rows.size);
      controller.contact_acceleration(k).update_bounds(model, full, controller.contact(k), l, u);
      EXPECT_EQ(l, controller.l().segment(rows.offset, rows.size)) << "period " << i << ", contact " << k;
      EXPECT_EQ(u, controller.u().segment(rows.offset, rows.size)) << "period " << i << ", contact " << k;
    }
    seq.advance(0.02);
  }
  EXPECT_GE(frozen, 4);
}

// A contact switched off and on by vectors alone: with G and C frozen, the switch needs no refresh,
// the inactive contact's forces are zero and its rows relaxed, and the QP stays optimal.
TEST(Controller, ContactActivityChangesVectorsOnly) {
  const model::Model& model = humanoid();
  ControllerConfig config;
  config.update_ratio = 1000;
  WholeBodyController controller(model, config);
  Sequence seq(model, 17);
  controller.reset(seq.q, Eigen::VectorXd::Zero(model.nv()));
  ASSERT_TRUE(controller.step(seq.q, seq.v).refactorized);
  const Eigen::MatrixXd G = controller.G(), C = controller.C();
  const Slot rf = controller.contact(1).forces();
  EXPECT_GT(controller.solver().x().segment(rf.offset, rf.size).cwiseAbs().maxCoeff(), 1.0);
  for (const bool active : {false, true}) {
    controller.set_contact_active(1, active);
    EXPECT_EQ(controller.contact(1).active(), active);
    const StepOutput& out = controller.step(seq.q, seq.v);
    EXPECT_FALSE(out.refactorized);
    ASSERT_FALSE(out.qp_failed) << qp::to_string(out.status);
    EXPECT_EQ(controller.G(), G);
    EXPECT_EQ(controller.C(), C);
    const Eigen::VectorXd f = controller.solver().x().segment(rf.offset, rf.size);
    if (!active) EXPECT_LT(f.cwiseAbs().maxCoeff(), 1e-9);  // zero to the solver's accuracy
    else EXPECT_GT(f.cwiseAbs().maxCoeff(), 1.0);
  }
  EXPECT_THROW(controller.set_contact_active(2, false), std::invalid_argument);
}

// What walking will do with these types, at the QP level: a frame task on a foot that is also a
// contact has no effect while the contact holds the foot (its rows are fixed by the equalities),
// and tracks its target once the contact is inactive; the switch changes vectors only.
TEST(Controller, SwingFootTaskTakesOver) {
  const model::Model& model = humanoid();
  ControllerConfig config;
  config.update_ratio = 1000;
  config.posture.group_weights["left_leg"] = 1;  // the swing leg's posture must not hold the foot back
  ControllerConfig with_foot = config;
  with_foot.frame_tasks.push_back(FrameTaskConfig{"left_foot", 400, 1e4, 1e4});
  WholeBodyController plain(model, config), swing(model, with_foot);
  Sequence seq(model, 23);
  for (auto* c : {&plain, &swing}) c->reset(seq.q, Eigen::VectorXd::Zero(model.nv()));
  FrameReference lifted = swing.frame_task(1).target();  // the foot where it stands, 1 cm up
  lifted.pose.p.z() += 0.01;
  swing.set_frame_target(1, lifted);
  const StepOutput& held = swing.step(seq.q, seq.v);
  ASSERT_FALSE(held.qp_failed);
  ASSERT_FALSE(plain.step(seq.q, seq.v).qp_failed);
  // Stance: the same solution with and without the foot task.
  EXPECT_LT((held.x - plain.solver().x()).cwiseAbs().maxCoeff(), 1e-6 * (1 + held.x.cwiseAbs().maxCoeff()));

  swing.set_contact_active(0, false);
  const StepOutput& out = swing.step(seq.q, seq.v);
  EXPECT_FALSE(out.refactorized);
  ASSERT_FALSE(out.qp_failed) << qp::to_string(out.status);
  model::Data data(model);
  model::compute_terms(model, data, seq.q, seq.v);
  model::Matrix6X J(6, model.nv());
  model::frame_jacobian(model, data, model.left_foot(), J);
  const model::Vector6 acc = J * out.x.head(model.nv()) + model::frame_drift(model, data, model.left_foot());
  const PoseError err = pose_error(model::frame_pose(model, data, model.left_foot()),
                                   model::frame_velocity(model, data, model.left_foot()), lifted.pose, lifted.velocity);
  const PdGains g = critically_damped(400);
  const model::Vector6 wanted = lifted.acceleration - g.k * err.e - g.d * err.e_dot;
  ASSERT_GT(wanted.head<3>().norm(), 3.0);  // ≈ k · 1 cm up
  EXPECT_LT((acc - wanted).norm(), 0.05 * wanted.norm()) << acc.transpose() << "\n" << wanted.transpose();
  const Slot lf = swing.contact(0).forces();
  EXPECT_LT(out.x.segment(lf.offset, lf.size).cwiseAbs().maxCoeff(), 1e-9);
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
  const FrameReference hand = testing::hand_reference_near(model, seq.q, seq.v, Eigen::Vector3d(0, 0, 0.01));
  for (auto* c : {&clean, &noisy_a, &noisy_b, &noisy_c}) {
    c->reset(seq.q, Eigen::VectorXd::Zero(model.nv()));
    c->set_frame_target(0, hand);
  }
  for (int i = 0; i < 3; ++i) {
    const Eigen::VectorXd x_clean = clean.step(seq.q, seq.v).x;
    const StepOutput& a = noisy_a.step(seq.q, seq.v);
    const StepOutput& b = noisy_b.step(seq.q, seq.v);
    const StepOutput& c = noisy_c.step(seq.q, seq.v);
    EXPECT_EQ(a.x, b.x);
    EXPECT_EQ(a.servo.qdd, b.servo.qdd);
    EXPECT_NE(a.x, c.x);
    const Eigen::VectorXd sigma = a.x - x_clean;
    EXPECT_LE(sigma.cwiseAbs().maxCoeff(), noisy_config.noise);
    EXPECT_GT(sigma.cwiseAbs().minCoeff(), 0.0);                 // every component is perturbed
    EXPECT_NEAR(sigma.mean(), 0.0, 0.2);                        // 72 samples of U(−0.5, 0.5)
    EXPECT_EQ(a.qdd, a.x.head(model.nv()));                     // the noisy v̇ is what is integrated
    EXPECT_EQ(a.servo.qdd, a.qdd.tail(model.nj()));
    seq.advance(0.005);
  }
}

// The servo reference of a period is the double integration of its v̇ from the anchor: the
// measured joint state, or the previous reference at the end of its period.
TEST(Controller, ServoReferenceIsTheDoubleIntegration) {
  const model::Model& model = humanoid();
  const int nj = model.nj();
  for (auto anchor : {ServoConfig::Anchor::Reference, ServoConfig::Anchor::Measured}) {
    for (auto sampling : {Sampling::ServoRate, Sampling::Held}) {
      ControllerConfig config;
      config.control_frequency_hz = 50;
      config.servo.integration_anchor = anchor;
      config.servo.reference_sampling = sampling;
      config.servo.reference_lead = 0.3;
      WholeBodyController controller(model, config);
      Sequence seq(model, 5);
      controller.reset(seq.q, seq.v);
      controller.set_frame_target(0, testing::hand_reference_near(model, seq.q, seq.v, Eigen::Vector3d(0, 0.01, 0)));
      const double dt = 1 / config.control_frequency_hz;
      // Reference anchoring starts from the state at reset.
      Eigen::VectorXd q_end = seq.q.tail(nj), v_end = seq.v.tail(nj), q_s(nj), v_s(nj);
      for (int i = 0; i < 3; ++i) {
        const Eigen::VectorXd q_meas = seq.q.tail(nj), v_meas = seq.v.tail(nj);
        const StepOutput& out = controller.step(seq.q, seq.v);
        const model::ServoReference& r = out.servo;
        EXPECT_EQ(r.qdd, out.qdd.tail(nj));
        EXPECT_EQ(r.period_s, dt);
        EXPECT_EQ(r.sampling, sampling);
        if (sampling == Sampling::Held) EXPECT_DOUBLE_EQ(r.hold_s, 0.3 * dt);
        if (anchor == ServoConfig::Anchor::Measured) {
          EXPECT_EQ(r.q0, q_meas);
          EXPECT_EQ(r.v0, v_meas);
        } else {
          EXPECT_LT((r.q0 - q_end).cwiseAbs().maxCoeff(), 1e-12);
          EXPECT_LT((r.v0 - v_end).cwiseAbs().maxCoeff(), 1e-12);
        }
        ASSERT_GT(r.qdd.cwiseAbs().maxCoeff(), 1e-3);  // the polynomial really moves
        q_end = r.q0 + r.v0 * dt + 0.5 * r.qdd * dt * dt;
        v_end = r.v0 + r.qdd * dt;
        for (double s : {0.0, 0.3 * dt, dt}) {
          r.sample(s, q_s, v_s);
          const double t = sampling == Sampling::Held ? 0.3 * dt : s;
          EXPECT_LT((q_s - (r.q0 + r.v0 * t + 0.5 * r.qdd * t * t)).cwiseAbs().maxCoeff(), 1e-12) << s;
          EXPECT_LT((v_s - (r.v0 + r.qdd * t)).cwiseAbs().maxCoeff(), 1e-12) << s;
        }
        seq.advance(dt);
        seq.v *= 0.9;  // the measured state differs from the references
      }
    }
  }
}

TEST(Controller, FailureGivesFiniteOutputsAndIsCounted) {
  const model::Model& model = humanoid();
  const int nj = model.nj();
  ControllerConfig config;
  // Nearly no torque and no friction: the passive robot cannot hold both feet in place with vertical
  // forces alone, so the QP is infeasible.
  config.torque_limits.scale = 1e-6;
  config.friction.coefficient = 1e-6;
  config.servo.integration_anchor = ServoConfig::Anchor::Reference;
  WholeBodyController controller(model, config);
  Sequence seq(model, 6);
  controller.reset(seq.q, seq.v);
  const double dt = 1 / config.control_frequency_hz;
  Eigen::VectorXd q_end = seq.q.tail(nj), v_end = seq.v.tail(nj), q_s(nj), v_s(nj);
  for (int i = 0; i < 3; ++i) {
    const StepOutput& out = controller.step(seq.q, seq.v);
    EXPECT_TRUE(out.qp_failed);
    EXPECT_NE(out.status, qp::Status::Optimal);
    EXPECT_EQ(out.qp_failures, i + 1);
    EXPECT_TRUE(out.servo.q0.allFinite() && out.servo.v0.allFinite() && out.servo.qdd.allFinite() &&
                out.servo.tau_ff.allFinite() && out.x.allFinite());
    // The fallback brings the reference velocity to rest within the period, from the anchor.
    EXPECT_LT((out.servo.q0 - q_end).cwiseAbs().maxCoeff(), 1e-12);
    out.servo.sample(dt, q_s, v_s);
    EXPECT_LT(v_s.cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT((q_s - (q_end + 0.5 * v_end * dt)).cwiseAbs().maxCoeff(), 1e-12);
    q_end = q_s;
    v_end = v_s;
    seq.advance(dt);
  }

  // With the measured anchor the fallback decelerates the measured joint velocity to rest.
  ControllerConfig measured = config;
  measured.servo.integration_anchor = ServoConfig::Anchor::Measured;
  WholeBodyController c1(model, measured);
  c1.reset(seq.q, seq.v);
  const StepOutput& o1 = c1.step(seq.q, seq.v);
  EXPECT_TRUE(o1.qp_failed);
  EXPECT_EQ(o1.servo.v0, seq.v.tail(nj));
  o1.servo.sample(dt, q_s, v_s);
  EXPECT_LT(v_s.cwiseAbs().maxCoeff(), 1e-12);

  // An iteration cap of one active-set change is also a failure, handled the same way.
  ControllerConfig capped;
  capped.qp.max_iterations = 1;
  WholeBodyController c2(model, capped);
  c2.reset(seq.q, seq.v);
  const StepOutput& out = c2.step(seq.q, seq.v);
  EXPECT_TRUE(out.qp_failed);
  EXPECT_EQ(out.status, qp::Status::MaxIterations);
  EXPECT_TRUE(out.servo.q0.allFinite() && out.servo.v0.allFinite());
}

TEST(Controller, MisuseThrows) {
  const model::Model& model = humanoid();
  ControllerConfig bad;
  bad.update_ratio = 0;
  bad.force_regularization.weight = 0;
  bad.joint_limits.damper_security_rad = 0.2;
  bad.frame_tasks.push_back(FrameTaskConfig{"no_such_site"});
  try {
    WholeBodyController c(model, bad);
    ADD_FAILURE() << "no error";
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();  // every problem at once, each with its field
    for (const char* field : {"update_ratio", "force_regularization.weight", "joint_limits.damper_influence_rad",
                              "frame_tasks[0].frame"})
      EXPECT_NE(what.find(field), std::string::npos) << field << " in: " << what;
  }

  WholeBodyController controller(model, {});
  Eigen::VectorXd q = model.nominal_q(), v = Eigen::VectorXd::Zero(model.nv());
  EXPECT_THROW(controller.step(q.head(10), v), std::invalid_argument);
  EXPECT_THROW(controller.step(q, v.head(3)), std::invalid_argument);
  EXPECT_THROW(controller.set_frame_target(1, FrameReference{}), std::invalid_argument);
  FrameReference nan_target;
  nan_target.pose.p[1] = std::nan("");
  EXPECT_THROW(controller.set_frame_target(0, nan_target), std::invalid_argument);
  q[9] = std::nan("");
  EXPECT_THROW(controller.step(q, v), std::invalid_argument);
  EXPECT_THROW(controller.reset(q, v), std::invalid_argument);
}

TEST(Controller, StepDoesNotAllocate) {
  const model::Model& model = humanoid();
  for (int variant = 0; variant < 5; ++variant) {
    ControllerConfig config;
    if (variant == 1) {
      config.update_ratio = 3;
      config.warm_start = true;
      config.noise = 0.01;
      config.servo.reference_sampling = Sampling::Held;
    }
    if (variant == 2) {  // the failure path
      config.torque_limits.scale = 1e-6;
      config.friction.coefficient = 1e-6;
    }
    if (variant == 3) {  // a second frame task, a contact switched off and on, frozen matrices
      config.frame_tasks.push_back(FrameTaskConfig{"right_hand", 400, 2000, 5000});
      config.update_ratio = 4;
      config.warm_start = true;
    }
    if (variant == 4) {  // the levers (docs/levers.md), a contact switched as in variant 3
      config.update_ratio = 50;
      config.warm_start = true;
      config.model_terms = ModelTerms::AtRefresh;
      config.bias_update_ratio = 2;
      config.iteration_cap = 2;
      config.refresh_trigger = RefreshTrigger::State;
      config.refresh_threshold = 1e-3;
    }
    WholeBodyController controller(model, config);
    Sequence seq(model, 13);
    controller.reset(seq.q, seq.v);
    const FrameReference hand = testing::hand_reference_near(model, seq.q, seq.v, Eigen::Vector3d(0, 0.01, 0));
    controller.set_frame_target(0, hand);
    controller.step(seq.q, seq.v);  // warm-up outside the scope
    Eigen::VectorXd q_servo(model.nj()), v_servo(model.nj());
    PointReference com = controller.com_task().target();
    frugal::testing::NoMallocScope scope;
    for (int i = 1; i < 7; ++i) {
      controller.set_frame_target(0, hand);
      com.velocity.x() = 0.01 * i;
      controller.set_com_target(com);
      if (variant == 4) controller.set_contact_active(1, i % 3 != 0);
      if (variant == 3) {
        controller.set_frame_target(1, hand);
        controller.set_contact_active(1, i % 3 != 0);
        controller.set_contact_target(0, controller.contact_acceleration(0).target());
      }
      const StepOutput& out = controller.step(seq.q, seq.v);
      for (int k = 0; k < 5; ++k) out.servo.sample(k * 0.001, q_servo, v_servo);  // the servo loop's reads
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

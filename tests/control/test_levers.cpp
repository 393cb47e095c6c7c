// The levers of inexactness (docs/levers.md) on the controller alone: each one off or at its
// neutral setting gives the same x as today's controller period by period; M skipped between
// refreshes changes nothing; held bias forces hold the dynamics' bounds; the iteration cap gives a
// finite iterate that satisfies the equalities and is counted apart from failures; the state
// trigger refreshes at a contact switch and when the state moves, not otherwise.
#include <gtest/gtest.h>

#include <limits>

#include "control/controller.hpp"
#include "fixture.hpp"

namespace frugal::control {
namespace {

using testing::humanoid;

// The x of every period of a short open-loop sequence (the state drifts along v).
std::vector<Eigen::VectorXd> run_sequence(const ControllerConfig& config, int periods, unsigned seed = 17) {
  const model::Model& model = humanoid();
  WholeBodyController controller(model, config);
  testing::State s = testing::perturbed_state(model, seed, 0.03, 0.2);
  controller.reset(s.q, Eigen::VectorXd::Zero(model.nv()));
  controller.set_frame_target(0, testing::hand_reference_near(model, s.q, s.v, Eigen::Vector3d(0.02, 0, 0.01)));
  std::vector<Eigen::VectorXd> xs;
  Eigen::VectorXd q1(model.nq());
  for (int i = 0; i < periods; ++i) {
    const StepOutput& out = controller.step(s.q, s.v);
    EXPECT_FALSE(out.qp_failed) << "period " << i;
    xs.push_back(out.x);
    model::integrate(model, s.q, s.v, 1 / 200.0, q1);
    s.q = q1;
  }
  return xs;
}

void expect_same_x(const std::vector<Eigen::VectorXd>& a, const std::vector<Eigen::VectorXd>& b, const char* what) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a[i], b[i]) << what << ", period " << i;
}

ControllerConfig base_config() {
  ControllerConfig c;
  c.update_ratio = 4;
  c.warm_start = true;
  return c;
}

TEST(Levers, NeutralSettingsReproduceTodaysX) {
  const std::vector<Eigen::VectorXd> today = run_sequence(base_config(), 12);
  {
    // M enters only G and C: skipping it between refreshes leaves every QP as it was.
    ControllerConfig c = base_config();
    c.model_terms = ModelTerms::AtRefresh;
    c.bias_update_ratio = 1;
    expect_same_x(today, run_sequence(c, 12), "model_terms at_refresh");
  }
  {
    ControllerConfig c = base_config();
    c.iteration_cap = 1'000'000;  // never binds
    expect_same_x(today, run_sequence(c, 12), "iteration cap that never binds");
  }
  {
    // The state trigger with a threshold below any motion refreshes every period, as r = 1 does.
    ControllerConfig r1 = base_config();
    r1.update_ratio = 1;
    ControllerConfig c = r1;
    c.refresh_trigger = RefreshTrigger::State;
    c.refresh_threshold = 1e-12;
    c.update_ratio = 1'000'000;
    expect_same_x(run_sequence(r1, 12), run_sequence(c, 12), "state trigger below any motion");
  }
}

TEST(Levers, HeldBiasForcesHoldTheDynamicsBounds) {
  const model::Model& model = humanoid();
  ControllerConfig c;
  c.update_ratio = 6;
  c.model_terms = ModelTerms::AtRefresh;
  c.bias_update_ratio = 3;
  WholeBodyController controller(model, c);
  testing::State s = testing::perturbed_state(model, 5, 0.03, 0.3);
  controller.reset(s.q, Eigen::VectorXd::Zero(model.nv()));
  const Slot rows = controller.dynamics().rows();
  Eigen::VectorXd l_prev, q1(model.nq());
  for (int i = 0; i < 7; ++i) {
    const StepOutput& out = controller.step(s.q, s.v);
    EXPECT_FALSE(out.qp_failed);
    const Eigen::VectorXd l = controller.l().segment(rows.offset, rows.size);
    // h (and so the base rows' bounds −h) recomputed on periods 0, 3, 6 only.
    if (i > 0 && i % 3 != 0) EXPECT_EQ(l, l_prev) << "period " << i;
    if (i > 0 && i % 3 == 0) EXPECT_NE(l, l_prev) << "period " << i;
    l_prev = l;
    model::integrate(model, s.q, s.v, 0.01, q1);
    s.q = q1;
  }
}

TEST(Levers, IterationCapGivesAFiniteIterateCountedApart) {
  const model::Model& model = humanoid();
  // A hand target far away with a stiff gain and low torque limits: the uncapped solve needs
  // several inequality changes.
  ControllerConfig c;
  c.hand.gain = 2e5;
  c.torque_limits.scale = 0.2;
  testing::State s = testing::perturbed_state(model, 9, 0.05, 0.5);
  const FrameReference far = testing::hand_reference_near(model, s.q, s.v, Eigen::Vector3d(0.3, -0.2, 0.3));
  int uncapped_changes = 0;
  {
    WholeBodyController controller(model, c);
    controller.reset(s.q, s.v);
    controller.set_frame_target(0, far);
    const StepOutput& out = controller.step(s.q, s.v);
    ASSERT_EQ(out.status, qp::Status::Optimal);
    int equalities = 0;
    for (const qp::ActiveConstraint& a : controller.solver().active_set()) equalities += a.side == qp::ActiveConstraint::Side::Equal;
    uncapped_changes = out.qp_iterations - equalities;
  }
  ASSERT_GE(uncapped_changes, 2) << "the test needs a QP with active inequalities";
  c.iteration_cap = 1;
  WholeBodyController controller(model, c);
  controller.reset(s.q, s.v);
  controller.set_frame_target(0, far);
  const StepOutput& out = controller.step(s.q, s.v);
  EXPECT_EQ(out.status, qp::Status::MaxIterations);
  EXPECT_TRUE(out.qp_capped);
  EXPECT_FALSE(out.qp_failed);
  EXPECT_EQ(out.qp_failures, 0);
  EXPECT_EQ(out.qp_capped_count, 1);
  ASSERT_TRUE(out.x.allFinite());
  EXPECT_EQ(out.x, controller.solver().x()) << "the capped iterate is used, not the fallback";
  // The iterate satisfies every equality row (the dynamics and the contacts).
  const Eigen::VectorXd Cx = controller.C() * out.x;
  for (Eigen::Index i = 0; i < Cx.size(); ++i)
    if (controller.l()[i] == controller.u()[i])
      EXPECT_NEAR(Cx[i], controller.l()[i], 1e-6 * (1 + std::abs(controller.l()[i]))) << "equality row " << i;
  // Without the cap the same QP is solved.
  EXPECT_GT(uncapped_changes, 1);
}

TEST(Levers, StateTriggerRefreshesOnMotionAndContactSwitchOnly) {
  const model::Model& model = humanoid();
  ControllerConfig c;
  c.refresh_trigger = RefreshTrigger::State;
  c.refresh_threshold = 0.05;
  c.update_ratio = 1'000'000;
  WholeBodyController controller(model, c);
  const testing::State s = testing::perturbed_state(model, 3, 0.03, 0.0);
  controller.reset(s.q, s.v);
  EXPECT_TRUE(controller.step(s.q, s.v).refactorized) << "the first period after reset";
  for (int i = 0; i < 3; ++i) EXPECT_FALSE(controller.step(s.q, s.v).refactorized) << "at rest, period " << i;
  // A small motion of the base's position alone: G and C do not depend on it.
  Eigen::VectorXd q = s.q;
  q[0] += 0.2;
  EXPECT_FALSE(controller.step(q, s.v).refactorized) << "a base translation";
  // A contact switch refreshes once.
  controller.set_contact_active(1, false);
  EXPECT_TRUE(controller.step(q, s.v).refactorized) << "at the contact switch";
  EXPECT_FALSE(controller.step(q, s.v).refactorized) << "after the switch";
  // A joint moved a little (below the threshold), then a lot.
  Eigen::VectorXd dv = Eigen::VectorXd::Zero(model.nv());
  dv.tail(model.nj()).setConstant(1e-4);
  Eigen::VectorXd q1(model.nq());
  model::integrate(model, q, dv, 1.0, q1);
  EXPECT_FALSE(controller.step(q1, s.v).refactorized) << "a motion below the threshold";
  dv.tail(model.nj()).setConstant(0.05);
  model::integrate(model, q, dv, 1.0, q1);
  const StepOutput& out = controller.step(q1, s.v);
  EXPECT_TRUE(out.refactorized) << "a motion above the threshold";
  EXPECT_EQ(out.refreshes, 3);
  EXPECT_FALSE(controller.step(q1, s.v).refactorized) << "at the new reference";
}

TEST(Levers, StateTriggerKeepsTheUpdateRatioAsTheLongestInterval) {
  const model::Model& model = humanoid();
  ControllerConfig c;
  c.refresh_trigger = RefreshTrigger::State;
  c.refresh_threshold = 100;
  c.update_ratio = 5;
  WholeBodyController controller(model, c);
  const testing::State s = testing::perturbed_state(model, 3, 0.03, 0.0);
  controller.reset(s.q, s.v);
  for (int i = 0; i < 11; ++i) EXPECT_EQ(controller.step(s.q, s.v).refactorized, i % 5 == 0) << "period " << i;
}

TEST(Levers, ConfigRangesAreChecked) {
  ControllerConfig c;
  c.bias_update_ratio = 0;
  c.iteration_cap = -1;
  c.refresh_threshold = 0;
  c.qp.primal_check_tol = 0;
  const std::string text = describe(config_problems(c));
  for (const char* field : {"bias_update_ratio", "iteration_cap", "refresh_threshold", "qp.primal_check_tol"})
    EXPECT_NE(text.find(field), std::string::npos) << field << " in: " << text;
}

}  // namespace
}  // namespace frugal::control

// The footstep plan: footprints, timing, supports and the ZMP reference of the default walk, the
// spacing override, and every configuration problem reported with its field.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <limits>

#include "control/walking/footstep_plan.hpp"

namespace frugal::control::walking {
namespace {

struct Start {
  model::Pose left, right;
  Eigen::Vector3d com{0.035, 0.002, 0.93};
  Start() {
    left.p << 0.03, 0.096, 0.001;
    right.p << 0.03, -0.096, -0.001;
  }
};

TEST(FootstepPlan, DefaultWalk) {
  const Start s;
  const FootstepPlan plan(FootstepPlanConfig{}, s.left, s.right, s.com);
  ASSERT_EQ(plan.steps().size(), 8u);
  EXPECT_DOUBLE_EQ(plan.ground_height_m(), 0.0);
  for (int i = 0; i < 8; ++i) {
    const Step& step = plan.steps()[i];
    EXPECT_EQ(step.swing, i % 2 == 0 ? Foot::right : Foot::left) << i;
    const double ahead = (i < 7 ? i + 1 : 7) * 0.2;
    EXPECT_NEAR(step.to.p.x(), 0.03 + ahead, 1e-12) << i;
    EXPECT_NEAR(step.to.p.y(), step.swing == Foot::left ? 0.096 : -0.096, 1e-12) << i;
    EXPECT_NEAR(step.to.p.z(), 0.0, 1e-12);
    EXPECT_TRUE(step.to.R.isIdentity(1e-12));
    EXPECT_NEAR(step.lift_off_s, 1.0 + 0.8 * i, 1e-12);
    EXPECT_NEAR(step.touch_down_s - step.lift_off_s, 0.6, 1e-12);
    EXPECT_NEAR(step.end_s - step.touch_down_s, i < 7 ? 0.2 : 1.0, 1e-12);
    // Each step starts where that foot last landed.
    const model::Pose& before = i < 2 ? (step.swing == Foot::left ? s.left : s.right) : plan.steps()[i - 2].to;
    EXPECT_LT((step.from.p - before.p).norm(), 1e-12);
  }
  EXPECT_NEAR(plan.duration_s(), 1.0 + 7 * 0.8 + 0.6 + 1.0, 1e-12);
  // The last step lands beside the other foot.
  EXPECT_NEAR(plan.final_footprint(Foot::left).p.x(), plan.final_footprint(Foot::right).p.x(), 1e-12);

  // Supports: both feet, then the swing foot is off during single support only.
  EXPECT_TRUE(plan.support(0.5).left && plan.support(0.5).right);
  const Support ss = plan.support(1.3);
  EXPECT_TRUE(ss.left);
  EXPECT_FALSE(ss.right);
  EXPECT_EQ(ss.swing_step, 0);
  EXPECT_EQ(plan.support(1.7).swing_step, -1);
  EXPECT_FALSE(plan.support(1.0 + 0.8 + 0.1).left);
  EXPECT_EQ(plan.support(100).swing_step, -1);

  // ZMP: from under the CoM, to the first stance (left) foot, held there in single support, moved to
  // the landed foot in double support, and to the feet's middle plus the start offset at the end.
  EXPECT_LT((plan.zmp_reference(0) - s.com.head<2>()).norm(), 1e-12);
  EXPECT_LT((plan.zmp_reference(1.3) - s.left.p.head<2>()).norm(), 1e-12);
  const Eigen::Vector2d landed = plan.steps()[0].to.p.head<2>();
  EXPECT_LT((plan.zmp_reference(1.7) - 0.5 * (s.left.p.head<2>() + landed)).norm(), 1e-12);
  EXPECT_LT((plan.zmp_reference(1.8 + 0.3) - landed).norm(), 1e-12);
  const Eigen::Vector2d middle = 0.5 * (plan.final_footprint(Foot::left).p + plan.final_footprint(Foot::right).p).head<2>();
  const Eigen::Vector2d offset = s.com.head<2>() - 0.5 * (s.left.p + s.right.p).head<2>();
  EXPECT_LT((plan.zmp_reference(1e3) - (middle + offset)).norm(), 1e-12);
  // Continuous: no jump larger than one millisecond of the fastest ramp.
  double worst = 0;
  for (double t = 0; t < plan.duration_s() + 0.5; t += 1e-3)
    worst = std::max(worst, (plan.zmp_reference(t + 1e-3) - plan.zmp_reference(t)).norm());
  EXPECT_LT(worst, 0.3 / 0.2 * 1e-3 + 1e-9);
  // Footprints over time.
  EXPECT_LT((plan.footprint(Foot::right, 1.5).p - s.right.p).norm(), 1e-12);
  EXPECT_LT((plan.footprint(Foot::right, 1.6).p.head<2>() - landed).norm(), 1e-12);
}

TEST(FootstepPlan, HeadingSpacingAndFirstFoot) {
  Start s;
  const Eigen::Matrix3d yaw = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  s.left.R = s.right.R = yaw;  // facing +y: the left foot must be at −x
  s.left.p << -0.096, 0, 0;
  s.right.p << 0.096, 0, 0;
  FootstepPlanConfig c;
  c.steps = 3;
  c.foot_spacing_m = 0.3;
  c.first_swing = Foot::left;
  const FootstepPlan plan(c, s.left, s.right, s.com);
  ASSERT_EQ(plan.steps().size(), 3u);
  EXPECT_EQ(plan.steps()[0].swing, Foot::left);
  EXPECT_NEAR(plan.steps()[0].to.p.x(), -0.15, 1e-12);
  EXPECT_NEAR(plan.steps()[0].to.p.y(), 0.2, 1e-12);
  EXPECT_NEAR(plan.steps()[1].to.p.x(), 0.15, 1e-12);
  EXPECT_NEAR(plan.steps()[2].to.p.y(), 0.4, 1e-12);  // beside step 2's foot
  EXPECT_TRUE(plan.steps()[2].to.R.isApprox(yaw, 1e-12));
  // The right foot on the left of the left one is refused.
  EXPECT_THROW(FootstepPlan(FootstepPlanConfig{}, s.right, s.left, s.com), std::invalid_argument);
}

TEST(FootstepPlan, OneStepInPlace) {
  const Start s;
  FootstepPlanConfig c;
  c.steps = 1;
  const FootstepPlan plan(c, s.left, s.right, s.com);
  ASSERT_EQ(plan.steps().size(), 1u);
  EXPECT_NEAR(plan.steps()[0].to.p.x(), 0.03, 1e-12);
}

TEST(FootstepPlan, EveryProblemReported) {
  FootstepPlanConfig c;
  c.steps = 0;
  c.step_length_m = 0.8;
  c.foot_spacing_m = 0.01;
  c.step_duration_s = 0.5;
  c.double_support_s = 0.45;
  c.initial_double_support_s = std::numeric_limits<double>::quiet_NaN();
  c.final_double_support_s = 0;
  std::vector<ConfigProblem> problems;
  check(c, ConfigChecker(problems, "walk"));
  std::vector<std::string> fields;
  for (const auto& p : problems) fields.push_back(p.field);
  EXPECT_EQ(fields, (std::vector<std::string>{"walk.steps", "walk.step_length_m", "walk.foot_spacing_m",
                                               "walk.double_support_s", "walk.initial_double_support_s",
                                               "walk.final_double_support_s"}));
  for (const auto& p : problems) EXPECT_NE(p.message.find("got"), std::string::npos) << p.message;
  const Start s;
  EXPECT_THROW(FootstepPlan(c, s.left, s.right, s.com), std::invalid_argument);
  EXPECT_TRUE([] {
    std::vector<ConfigProblem> none;
    check(FootstepPlanConfig{}, ConfigChecker(none));
    return none.empty();
  }());
}

}  // namespace
}  // namespace frugal::control::walking

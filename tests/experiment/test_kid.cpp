// The second robot in the closed loop: the kid (URDF, mimic grippers, passive toes) stands and
// tracks the square at the reference setting (200 Hz, k = 18000, r = 1), both ways of handling its
// mimic joints give the same motion, and configs/balance_margin.json gives both robots margin on
// every Table I line (the paper's weights leave the CoM at 9.2 of 10 mm on the humanoid and above
// 10 mm on the kid: docs/controller.md, "Balance margin").
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "experiment/io.hpp"
#include "experiment/paper.hpp"
#include "experiment/run.hpp"

namespace frugal::experiment {
namespace {

const std::string kKid = std::string(FRUGAL_SOURCE_DIR) + "/models/kid/robot.json";

RunConfig balance_margin() {
  return run_config_from_json(nlohmann::json::parse(read_file(std::string(FRUGAL_SOURCE_DIR) + "/configs/balance_margin.json")));
}

void print(const char* name, const RunSummary& s) {
  std::printf("[%s] fell %d  e_x %.3e m  e_r %.3e rad  e_com %.3e m  e_post %.3e m  failures %d\n", name, s.fell,
              s.hand_position_m.max, s.hand_orientation_rad.max, s.com_m.max, s.posture_m.max, s.qp_failures);
}

// Stood the whole run without a failed QP, and the hand followed a square it really travelled.
void expect_stands_and_tracks(const RunConfig& c, const RunSummary& s, const std::vector<TrajectorySample>& series) {
  EXPECT_FALSE(s.fell);
  EXPECT_EQ(s.qp_failures, 0);
  EXPECT_EQ(s.control_periods, static_cast<int>(std::lround(c.duration_s * c.controller.control_frequency_hz)));
  double span = 0;
  for (const auto& row : series) span = std::max(span, (row.hand_reference_m - series[0].hand_reference_m).norm());
  EXPECT_NEAR(span, std::sqrt(2.0) * c.square.side_m, 1e-3);
  EXPECT_LT(s.hand_position_m.max, kHandPositionThreshold_m);
  EXPECT_LT(s.hand_orientation_rad.max, kHandOrientationThreshold_rad);
  EXPECT_LT(s.posture_m.max, kPostureThreshold_m);
}

// Every Table I error below `fraction` of its threshold.
void expect_margin(const RunSummary& s, double fraction) {
  EXPECT_TRUE(s.meets_accuracy);
  EXPECT_LT(s.hand_position_m.max, fraction * kHandPositionThreshold_m);
  EXPECT_LT(s.hand_orientation_rad.max, fraction * kHandOrientationThreshold_rad);
  EXPECT_LT(s.com_m.max, fraction * kComThreshold_m);
  EXPECT_LT(s.posture_m.max, fraction * kPostureThreshold_m);
}

// The paper's weights: the kid stands and its hand meets Table I; its CoM is what the balance
// margin configuration is for (reported, not required here).
TEST(KidClosedLoop, StandsAndTracksWithThePapersWeights) {
  RunConfig c;
  c.robot = kKid;
  std::vector<TrajectorySample> series;
  const RunSummary s = run_simulation(c, "", &series);
  print("kid, paper's weights", s);
  expect_stands_and_tracks(c, s, series);
}

// configs/balance_margin.json on each robot: every Table I line below 80 % of its threshold.
class BalanceMargin : public ::testing::TestWithParam<const char*> {};

TEST_P(BalanceMargin, MeetsTableIWithMargin) {
  RunConfig c = balance_margin();
  c.robot = std::string(FRUGAL_SOURCE_DIR) + "/models/" + GetParam() + "/robot.json";
  std::vector<TrajectorySample> series;
  const RunSummary s = run_simulation(c, "", &series);
  print(GetParam(), s);
  expect_stands_and_tracks(c, s, series);
  expect_margin(s, 0.8);
}

INSTANTIATE_TEST_SUITE_P(Robots, BalanceMargin, ::testing::Values("humanoid", "kid"));

// Followers eliminated or kept with equality rows: one problem in two coordinate systems, so the
// closed loops agree (to the solver's accuracy, amplified a little by 2 s of simulation).
TEST(KidClosedLoop, BothMimicMethodsGiveTheSameMotion) {
  RunConfig c;
  c.robot = kKid;
  c.duration_s = 2;
  std::vector<TrajectorySample> eliminated, constrained;
  c.controller.mimic_joints = control::MimicMethod::Eliminate;
  const RunSummary e = run_simulation(c, "", &eliminated);
  c.controller.mimic_joints = control::MimicMethod::Constrain;
  const RunSummary k = run_simulation(c, "", &constrained);
  ASSERT_FALSE(e.fell);
  ASSERT_FALSE(k.fell);
  ASSERT_EQ(eliminated.size(), constrained.size());
  double hand = 0, com = 0;
  for (std::size_t i = 0; i < eliminated.size(); ++i) {
    hand = std::max(hand, (eliminated[i].hand_m - constrained[i].hand_m).norm());
    com = std::max(com, (eliminated[i].com_m - constrained[i].com_m).norm());
  }
  EXPECT_LT(hand, 1e-6);
  EXPECT_LT(com, 1e-6);
  // The constrained QP is larger: 6 more variables and 6 more rows (docs/controller.md).
  EXPECT_GT(k.qp_iterations_mean, e.qp_iterations_mean);
}

}  // namespace
}  // namespace frugal::experiment

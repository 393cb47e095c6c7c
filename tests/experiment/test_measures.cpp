// The Table I measures against known displacements of the reference or of the robot.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "experiment/measures.hpp"
#include "model/model.hpp"

namespace frugal::experiment {
namespace {

class MeasuresTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { model_ = new model::Model(model::Model::load()); }
  static void TearDownTestSuite() {
    delete model_;
    model_ = nullptr;
  }
  // Hand pose and CoM of the robot at q, from an independent Data.
  static void truth(const Eigen::VectorXd& q, model::Pose& hand, Eigen::Vector3d& com) {
    model::Data d(*model_);
    model::compute_terms(*model_, d, q, Eigen::VectorXd::Zero(model_->nv()));
    hand = model::frame_pose(*model_, d, model_->left_hand());
    com = d.com;
  }
  static model::Model* model_;
};
model::Model* MeasuresTest::model_ = nullptr;

TEST_F(MeasuresTest, ZeroAtTheDesiredStateAndKnownOffsets) {
  const model::Model& m = *model_;
  const Eigen::VectorXd q = m.nominal_q();
  const Eigen::VectorXd v = Eigen::VectorXd::Zero(m.nv());
  model::Pose hand;
  Eigen::Vector3d com;
  truth(q, hand, com);
  Measures measures(m, q);
  Errors e = measures.evaluate(q, v, hand, com);
  EXPECT_LT(e.hand_position_m, 1e-14);
  EXPECT_LT(e.hand_orientation_rad, 1e-7);
  EXPECT_LT(e.com_m, 1e-14);
  EXPECT_LT(e.posture_m, 1e-14);
  EXPECT_TRUE(measures.hand_pose().p.isApprox(hand.p));
  EXPECT_TRUE(measures.com().isApprox(com));

  // Offsets of the references by known amounts.
  model::Pose ref = hand;
  ref.p += Eigen::Vector3d(3e-3, -4e-3, 0);  // 5 mm
  const Eigen::Vector3d w(0.01, -0.02, 0.015);
  ref.R = hand.R * model::exp3(w);         // R_lhᵀ R* = exp(w)
  e = measures.evaluate(q, v, ref, com + Eigen::Vector3d(0, 0.02, 0));
  EXPECT_NEAR(e.hand_position_m, 5e-3, 1e-14);
  EXPECT_NEAR(e.hand_orientation_rad, w.norm(), 1e-12);
  EXPECT_NEAR(e.com_m, 0.02, 1e-14);
  EXPECT_LT(e.posture_m, 1e-14);
}

TEST_F(MeasuresTest, PostureIsMeanJointDisplacement) {
  const model::Model& m = *model_;
  const Eigen::VectorXd q_des = m.nominal_q();
  const Eigen::VectorXd v = Eigen::VectorXd::Zero(m.nv());
  model::Pose hand;
  Eigen::Vector3d com;
  truth(q_des, hand, com);
  Measures measures(m, q_des);
  const std::vector<int> left_arm = m.group("left_arm");
  ASSERT_FALSE(left_arm.empty());
  EXPECT_EQ(measures.posture_joints().size(), static_cast<std::size_t>(m.nj()) - left_arm.size());
  for (int j : left_arm)
    EXPECT_EQ(std::count(measures.posture_joints().begin(), measures.posture_joints().end(), j), 0);

  // A rigid translation of the whole robot moves every joint centre by the same vector.
  Eigen::VectorXd q = q_des;
  const Eigen::Vector3d d(0.01, 0.02, -0.02);
  q.head<3>() += d;
  EXPECT_NEAR(measures.evaluate(q, v, hand, com).posture_m, d.norm(), 1e-12);
  EXPECT_NEAR(measures.errors().hand_position_m, d.norm(), 1e-12);

  // Moving the left arm does not count (but the hand moves).
  q = q_des;
  for (int j : left_arm) q[m.joints()[static_cast<std::size_t>(j)].q_index] += 0.1;
  const Errors e = measures.evaluate(q, v, hand, com);
  EXPECT_LT(e.posture_m, 1e-14);
  EXPECT_GT(e.hand_position_m, 1e-3);

  // Moving another joint: its descendants' centres move; compare with the definition evaluated directly.
  const int knee = [&] {
    for (int j : measures.posture_joints())
      if (m.joints()[static_cast<std::size_t>(j)].name.find("knee") != std::string::npos) return j;
    return measures.posture_joints().front();
  }();
  q = q_des;
  q[m.joints()[static_cast<std::size_t>(knee)].q_index] += 0.2;
  model::Data d_data(m);
  model::compute_terms(m, d_data, q, v);
  model::Matrix3X x(3, m.nj());
  model::joint_positions(m, d_data, x);
  double sum = 0;
  for (int j : measures.posture_joints()) sum += (x.col(j) - measures.desired_joint_positions().col(j)).norm();
  const double expected = sum / static_cast<double>(measures.posture_joints().size());
  EXPECT_GT(expected, 1e-3);
  EXPECT_NEAR(measures.evaluate(q, v, hand, com).posture_m, expected, 1e-14);
}

TEST_F(MeasuresTest, RejectsWrongSizes) {
  EXPECT_THROW(Measures(*model_, Eigen::VectorXd::Zero(3)), std::invalid_argument);
}

TEST(RunningStat, MeanMaxAndNaN) {
  RunningStat s;
  EXPECT_EQ(s.stat().mean, 0);
  for (double x : {1.0, 5.0, 3.0}) s.add(x);
  EXPECT_DOUBLE_EQ(s.stat().mean, 3.0);
  EXPECT_EQ(s.stat().max, 5.0);
  EXPECT_EQ(s.count(), 3);
  s.add(std::nan(""));
  EXPECT_TRUE(std::isnan(s.stat().max));
  EXPECT_TRUE(std::isnan(s.stat().mean));
}

}  // namespace
}  // namespace frugal::experiment

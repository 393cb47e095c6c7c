// The controller validates its own configuration: every problem at once, each naming its field
// (JSON path), the value and the valid range; what needs the robot (frames, joint groups) too.
#include <gtest/gtest.h>

#include <algorithm>
#include <limits>

#include "control/controller.hpp"
#include "fixture.hpp"

namespace frugal::control {
namespace {

const ConfigProblem* find(const std::vector<ConfigProblem>& problems, const std::string& field) {
  const auto it = std::find_if(problems.begin(), problems.end(), [&](const ConfigProblem& p) { return p.field == field; });
  return it == problems.end() ? nullptr : &*it;
}

TEST(ControllerConfig, DefaultsAreValid) {
  EXPECT_TRUE(config_problems(ControllerConfig{}).empty());
  EXPECT_TRUE(config_problems(ControllerConfig{}, testing::humanoid()).empty());
}

TEST(ControllerConfig, EveryProblemReported) {
  ControllerConfig c;
  c.control_frequency_hz = 0;
  c.hand.gain = -1;
  c.hand.position_weight = std::numeric_limits<double>::quiet_NaN();
  c.frame_tasks.push_back(FrameTaskConfig{"right_hand", 100, -2, 1});
  c.com.weight_z = -5;
  c.posture.group_weights["left_arm"] = -1;
  c.force_regularization.weight = 0;
  c.contact_acceleration.gain = std::numeric_limits<double>::infinity();
  c.friction.coefficient = 0;
  c.joint_limits.damper_security_rad = 0.2;
  c.torque_limits.scale = -1;
  c.update_ratio = 0;
  c.noise = -1e-3;
  c.servo.reference_lead = 1.5;
  const std::vector<ConfigProblem> problems = config_problems(c);
  const std::pair<const char*, const char*> expected[] = {
      {"control_frequency_hz", "got 0"},
      {"hand.gain", "got -1"},
      {"hand.position_weight", "got nan"},
      {"frame_tasks[0].position_weight", "got -2"},
      {"com.weight_z", "[0, 1e+08], got -5"},
      {"posture.group_weights.left_arm", "got -1"},
      {"force_regularization.weight", "(0, 1e+08]"},
      {"contact_acceleration.gain", "got inf"},
      {"friction.coefficient", "(0, 10]"},
      {"joint_limits.damper_influence_rad", "> damper_security_rad (0.2 rad) and <= pi rad"},
      {"torque_limits.scale", "got -1"},
      {"update_ratio", "integer in [1, 1000000], got 0"},
      {"noise", "got -0.001"},
      {"servo.reference_lead", "[0, 1]"},
  };
  for (const auto& [field, text] : expected) {
    const ConfigProblem* p = find(problems, field);
    ASSERT_NE(p, nullptr) << field << " not reported; got: " << describe(problems);
    EXPECT_NE(p->message.find(text), std::string::npos) << field << ": " << p->message;
  }
  EXPECT_EQ(problems.size(), std::size(expected)) << describe(problems);
  // For the config reader: a prefix per field, for the file and the enclosing object.
  EXPECT_NE(describe(problems, "controller.").find("controller.hand.gain: must be in [0, 1e+07] 1/s^2, got -1"), std::string::npos);
}

// Upper ends: values that keep every term of the QP finite, and solver settings that can work.
TEST(ControllerConfig, EdgeValuesAreReported) {
  ControllerConfig c;
  c.control_frequency_hz = 1e300;
  c.hand.gain = 1e300;
  c.posture.group_weights["left_arm"] = 1e9;
  c.torque_limits.scale = 11;
  c.joint_limits.damper_influence_rad = 4;
  c.update_ratio = 2'000'000;
  c.noise = 1e4;
  c.qp.max_iterations = 0;
  c.qp.feasibility_tol = -1;
  c.qp.proximal_max_outer = -1;
  c.qp.stationarity_check_tol = std::numeric_limits<double>::quiet_NaN();
  const std::vector<ConfigProblem> problems = config_problems(c);
  const std::pair<const char*, const char*> expected[] = {
      {"control_frequency_hz", "(0, 1000] Hz, got 1e+300"},
      {"hand.gain", "[0, 1e+07] 1/s^2, got 1e+300"},
      {"posture.group_weights.left_arm", "got 1e+09"},
      {"torque_limits.scale", "(0, 10]"},
      {"joint_limits.damper_influence_rad", "got 4"},
      {"update_ratio", "got 2000000"},
      {"noise", "[0, 1000]"},
      {"qp.max_iterations", "integer in [1, 10000000], got 0"},
      {"qp.feasibility_tol", "(0, 1), got -1"},
      {"qp.proximal_max_outer", "got -1"},
      {"qp.stationarity_check_tol", "got nan"},
  };
  for (const auto& [field, text] : expected) {
    const ConfigProblem* p = find(problems, field);
    ASSERT_NE(p, nullptr) << field << " not reported; got: " << describe(problems);
    EXPECT_NE(p->message.find(text), std::string::npos) << field << ": " << p->message;
  }
  EXPECT_EQ(problems.size(), std::size(expected)) << describe(problems);
  // The ends themselves are inside.
  ControllerConfig ends;
  ends.control_frequency_hz = 1000;
  ends.hand.gain = kMaxGain;
  ends.com.weight_z = kMaxWeight;
  ends.torque_limits.scale = 10;
  ends.update_ratio = 1'000'000;
  ends.qp.max_iterations = 1;
  EXPECT_TRUE(config_problems(ends).empty()) << describe(config_problems(ends));
}

TEST(ControllerConfig, ZeroGainsAreAllowed) {
  // k = 0 is a task that feeds the reference's acceleration forward without feedback: legal for the
  // controller (whether a study wants it is the study's business).
  ControllerConfig c;
  c.hand.gain = 0;
  c.com.gain = 0;
  c.posture.gain = 0;
  c.contact_acceleration.gain = 0;
  EXPECT_TRUE(config_problems(c).empty()) << describe(config_problems(c));
}

TEST(ControllerConfig, RobotDependentProblems) {
  const model::Model& model = testing::humanoid();
  ControllerConfig c;
  c.hand.frame = "left_hnd";
  c.frame_tasks.push_back(FrameTaskConfig{"rh_palm"});  // an MJCF site: fine
  c.frame_tasks.push_back(FrameTaskConfig{""});
  c.posture.group_weights = {{"left_arm", 1}, {"left_hand", 2}, {"tentacles", 3}};
  const std::vector<ConfigProblem> problems = config_problems(c, model);
  ASSERT_NE(find(problems, "hand.frame"), nullptr) << describe(problems);
  EXPECT_NE(find(problems, "hand.frame")->message.find("left_hnd"), std::string::npos);
  EXPECT_EQ(find(problems, "frame_tasks[0].frame"), nullptr);
  EXPECT_NE(find(problems, "frame_tasks[1].frame"), nullptr);
  ASSERT_NE(find(problems, "posture.group_weights.tentacles"), nullptr) << describe(problems);
  EXPECT_NE(find(problems, "posture.group_weights.tentacles")->message.find("left_arm"), std::string::npos);  // the known groups
  ASSERT_NE(find(problems, "posture.group_weights.left_hand"), nullptr) << describe(problems);  // overlaps left_arm
  EXPECT_NE(find(problems, "posture.group_weights.left_hand")->message.find("l_thumb_yaw"), std::string::npos);
  EXPECT_EQ(problems.size(), 4u) << describe(problems);
  try {
    WholeBodyController controller(model, c);
    ADD_FAILURE() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("hand.frame"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("posture.group_weights.tentacles"), std::string::npos) << e.what();
  }
}

TEST(ControllerConfig, NumbersAreFormattedShortest) {
  EXPECT_EQ(format_number(0.01), "0.01");
  EXPECT_EQ(format_number(-1), "-1");
  EXPECT_EQ(format_number(18000), "18000");
  EXPECT_EQ(format_number(std::numeric_limits<double>::infinity()), "inf");
}

}  // namespace
}  // namespace frugal::control

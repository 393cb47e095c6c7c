// Model::load: what it accepts and the errors it gives for robots the controller cannot handle.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "model/fixtures.hpp"
#include "model/model.hpp"

namespace frugal::model::testing {
namespace {

namespace fs = std::filesystem;

std::string read(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

void replace(std::string& s, const std::string& from, const std::string& to) {
  const auto pos = s.find(from);
  ASSERT_NE(pos, std::string::npos) << from;
  s.replace(pos, from.size(), to);
}

// A copy of the test robot in a scratch directory, to be edited by a test.
struct ScratchRobot {
  fs::path dir;
  nlohmann::json description;
  std::string mjcf;
  ScratchRobot() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir = fs::path(::testing::TempDir()) / (std::string("frugal_model_") + info->name());
    fs::create_directories(dir);
    const fs::path src = fs::path(tiny_path()).parent_path();
    description = nlohmann::json::parse(read(src / "robot.json"));
    mjcf = read(src / "tiny.xml");
  }
  ~ScratchRobot() { fs::remove_all(dir); }
  std::string write() const {
    std::ofstream(dir / "tiny.xml") << mjcf;
    std::ofstream(dir / "robot.json") << description.dump(2);
    return (dir / "robot.json").string();
  }
};

std::string load_error(const std::string& path) {
  try {
    Model::load(path);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

TEST(ModelLoad, UnchangedCopyLoads) {
  ScratchRobot robot;
  const Model model = Model::load(robot.write());
  EXPECT_EQ(model.nj(), 11);
  EXPECT_EQ(model.description().name, "tiny");
  // Values from the test robot's files: group gains, per-joint override, MJCF limits and armature.
  const Joint& knee = model.joints()[model.joint_index("l_knee")];
  EXPECT_EQ(knee.kp, 1500);
  EXPECT_EQ(knee.kv, 20);
  EXPECT_EQ(knee.torque_limit, 90);
  EXPECT_EQ(knee.velocity_limit, 6);
  EXPECT_EQ(knee.lower, 0);
  EXPECT_EQ(knee.upper, 2.2);
  EXPECT_EQ(knee.armature, 0.03);
  const Joint& elbow = model.joints()[model.joint_index("r_elbow")];
  EXPECT_EQ(elbow.kp, 200);
  EXPECT_TRUE(std::isinf(elbow.lower) && elbow.lower < 0);
  EXPECT_TRUE(std::isinf(elbow.upper) && elbow.upper > 0);
  EXPECT_EQ(model.group("left_arm"), (std::vector<int>{6, 7, 8}));
  EXPECT_EQ(model.nominal_q()[2], 0.79);
  EXPECT_NEAR(model.total_mass(), 8 + 2 * (3 + 2.5 + 1) + 1.5 + 1 + 1.5 + 1 + 0.4, 1e-12);
  EXPECT_EQ(model.gravity(), Eigen::Vector3d(0.3, -0.2, -9.81));
}

TEST(ModelLoad, MalformedMjcfReportsMujocosMessage) {
  ScratchRobot robot;
  replace(robot.mjcf, "<body name=\"l_shank\"", "<bodyy name=\"l_shank\"");
  const std::string error = load_error(robot.write());
  EXPECT_NE(error.find("cannot load MJCF"), std::string::npos) << error;
  EXPECT_NE(error.find("bodyy"), std::string::npos) << error;  // MuJoCo's parser names the element
}

TEST(ModelLoad, RejectsJointsOtherThanHinges) {
  ScratchRobot robot;
  replace(robot.mjcf, "<joint name=\"l_ankle\" axis=\"1 0.2 0\" range=\"-0.6 0.6\"", "<joint name=\"l_ankle\" type=\"ball\"");
  robot.mjcf.replace(robot.mjcf.find("-0.3 0.6 -0.3  -0.3"), 14, "-0.3 0.6 1 0 0 0 ");  // the ankle now takes a quaternion
  const std::string error = load_error(robot.write());
  EXPECT_NE(error.find("'l_ankle' is a ball joint"), std::string::npos) << error;
}

TEST(ModelLoad, RejectsAFixedBase) {
  ScratchRobot robot;
  replace(robot.mjcf, "<freejoint name=\"root\"/>", "");
  replace(robot.mjcf, "0.01 0.02 0.79  1 0 0 0   ", "");
  const std::string error = load_error(robot.write());
  EXPECT_NE(error.find("free joint"), std::string::npos) << error;
}

TEST(ModelLoad, UnknownNamesInTheDescription) {
  {
    ScratchRobot robot;
    robot.description["frames"]["left_hand"] = "no_palm";
    const std::string error = load_error(robot.write());
    EXPECT_NE(error.find("left hand site 'no_palm' not found"), std::string::npos) << error;
  }
  {
    ScratchRobot robot;
    robot.description["contacts"]["right_foot"][2] = "rf_c9";
    const std::string error = load_error(robot.write());
    EXPECT_NE(error.find("'rf_c9'"), std::string::npos) << error;
  }
  {
    ScratchRobot robot;
    robot.description["joint_groups"]["legs"].push_back("l_toe");
    const std::string error = load_error(robot.write());
    EXPECT_NE(error.find("unknown joint 'l_toe'"), std::string::npos) << error;
  }
  {
    ScratchRobot robot;
    robot.description["joints"]["r_kne"] = {{"kp", 1}};
    const std::string error = load_error(robot.write());
    EXPECT_NE(error.find("'r_kne'"), std::string::npos) << error;
  }
  {
    ScratchRobot robot;
    robot.description["nominal_keyframe"] = "sit";
    const std::string error = load_error(robot.write());
    EXPECT_NE(error.find("keyframe 'sit'"), std::string::npos) << error;
  }
  {
    ScratchRobot robot;
    robot.description["base_body"] = "l_thigh";
    const std::string error = load_error(robot.write());
    EXPECT_NE(error.find("free joint is not on the base body"), std::string::npos) << error;
  }
}

}  // namespace
}  // namespace frugal::model::testing

// The robot description file (no model compiled here): the shipped robots parse, entries resolve in
// the documented order, and every malformed, missing or old-schema field is reported with the file,
// the field and a fix, all of them in one error.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <unistd.h>

#include "model/robot_description.hpp"

namespace fs = std::filesystem;
using frugal::model::DescriptionError;
using frugal::model::DescriptionProblem;
using frugal::model::load_robot_description;
using frugal::model::ModelFormat;
using frugal::model::RobotDescription;

namespace {

std::string kid_path() { return std::string(FRUGAL_SOURCE_DIR) + "/models/kid/robot.json"; }

// A minimal valid description beside an (empty) model file; tests edit it and write it to a temporary file.
nlohmann::ordered_json minimal() {
  return nlohmann::ordered_json::parse(R"({
    "name": "tiny", "model": "tiny.xml", "base_body": "base", "torso_body": "trunk",
    "frames": {"left_hand": {"body": "hand", "pos": [0, 0, -0.1]}, "left_foot": {"site": "lf"}, "right_foot": {"site": "rf"}},
    "contacts": {"left_foot": {"sites": ["a", "b", "c", "d"]},
                 "right_foot": {"body": "r_foot", "center": [0.03, 0, -0.06], "size": [0.22, 0.12]}},
    "nominal_posture": {"keyframe": "home"},
    "joint_groups": {"left_arm": ["j1", "j2"], "wrist": ["j2"]},
    "joints": {"@default": {"kp": 1, "kv": 2, "torque_limit": 3, "velocity_limit": 4}},
    "fall_height_m": 0.3})");
}

fs::path temp_dir() {
  // One directory per process: ctest runs each test case as its own process, in parallel.
  const fs::path dir = fs::temp_directory_path() / ("frugal_test_robot_description_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::ofstream(dir / "tiny.xml") << "<mujoco/>";
  return dir;
}

std::string write_temp(const nlohmann::ordered_json& j, const std::string& name) {
  const fs::path p = temp_dir() / name;
  std::ofstream(p) << j.dump(2);
  return p.string();
}

std::vector<DescriptionProblem> problems_of(const nlohmann::ordered_json& j, const std::string& name = "bad.json") {
  const std::string path = write_temp(j, name);
  try {
    load_robot_description(path);
  } catch (const DescriptionError& e) {
    for (const auto& p : e.problems()) EXPECT_EQ(p.file, fs::path(path).lexically_normal().string());
    return e.problems();
  }
  return {};
}

// Expects loading to fail with a problem of `field` whose message contains `needle` (and that has a
// fix), and the error message to name the file.
void expect_problem(const nlohmann::ordered_json& j, const std::string& field, const std::string& needle = "") {
  const std::string path = write_temp(j, "bad.json");
  try {
    load_robot_description(path);
    ADD_FAILURE() << "no error for " << field;
  } catch (const DescriptionError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("bad.json"), std::string::npos) << msg;
    bool found = false;
    for (const auto& p : e.problems())
      if (p.field == field && p.message.find(needle) != std::string::npos) {
        found = true;
        EXPECT_FALSE(p.fix.empty()) << field;
      }
    EXPECT_TRUE(found) << "no problem of field \"" << field << "\" containing \"" << needle << "\" in\n" << msg;
  }
}

}  // namespace

TEST(RobotDescription, ShippedHumanoidParses) {
  const RobotDescription d = load_robot_description(frugal::model::default_robot_path());
  EXPECT_EQ(d.name, "frugal_humanoid");
  EXPECT_TRUE(fs::path(d.path).is_absolute());
  EXPECT_TRUE(fs::exists(d.model_path)) << d.model_path;
  EXPECT_EQ(d.format, ModelFormat::mjcf);
  EXPECT_EQ(d.base_body, "pelvis");
  EXPECT_EQ(d.torso_body, "torso");
  EXPECT_EQ(d.left_hand.site, "lh_palm");
  EXPECT_EQ(d.right_foot.site, "rf_sole");
  ASSERT_EQ(d.left_foot_contacts.sites.size(), 4u);
  EXPECT_EQ(d.left_foot_contacts.sites[0], "lf_c0");
  EXPECT_EQ(d.right_foot_contacts.sites[3], "rf_c3");
  EXPECT_EQ(d.nominal.keyframe, "stand");
  EXPECT_GT(d.fall_height_m, 0.2);

  for (const char* g : {"left_arm", "right_arm", "legs", "left_leg", "right_leg", "torso", "head"})
    EXPECT_TRUE(d.joint_groups.count(g)) << g;
  EXPECT_EQ(d.joint_groups.at("legs").size(), 12u);
  EXPECT_EQ(d.joint_groups.at("left_arm").size(), 13u);

  // Every joint named by a group resolves to a complete spec; the 42 joints are the union of the
  // body-part groups, which partition them.
  std::set<std::string> all;
  size_t parts = 0;
  for (const char* g : {"legs", "torso", "head", "left_arm", "right_arm"}) {
    for (const auto& j : d.joint_groups.at(g)) all.insert(j);
    parts += d.joint_groups.at(g).size();
  }
  EXPECT_EQ(all.size(), 42u);
  EXPECT_EQ(parts, 42u);
  for (const auto& j : all) {
    const auto s = d.joint(j);
    EXPECT_GT(s.kp, 0) << j;
    EXPECT_GT(s.kv, 0) << j;
    EXPECT_GT(s.torque_limit, 0) << j;
    EXPECT_GE(s.velocity_limit, 6) << j;
    EXPECT_LE(s.velocity_limit, 10) << j;
    EXPECT_TRUE(std::isnan(s.armature)) << j;  // the MJCF's own armature
  }
  // The published torque limits.
  EXPECT_EQ(d.joint("l_hip_yaw").torque_limit, 35);
  EXPECT_EQ(d.joint("r_hip_pitch").torque_limit, 140);
  EXPECT_EQ(d.joint("r_knee").torque_limit, 100);
  EXPECT_EQ(d.joint("l_ankle_pitch").torque_limit, 65);
  EXPECT_EQ(d.joint("chest_pitch").torque_limit, 120);
  EXPECT_EQ(d.joint("head_yaw").torque_limit, 13);
  EXPECT_GE(d.joint("l_knee").kp, 1000);  // the legs need stiff servos to stand
}

TEST(RobotDescription, ShippedKidParses) {
  const RobotDescription d = load_robot_description(kid_path());
  EXPECT_EQ(d.name, "frugal_kid");
  EXPECT_EQ(d.format, ModelFormat::urdf);
  EXPECT_EQ(fs::path(d.model_path).filename(), "kid.urdf");
  EXPECT_EQ(fs::path(d.mesh_dir).filename(), "meshes");
  EXPECT_EQ(d.left_hand.body, "l_palm");
  EXPECT_EQ(d.left_hand.pos[2], -0.06);
  EXPECT_EQ(d.left_hand.quat, (frugal::model::Quat{1, 0, 0, 0}));
  // The sole rectangles become their 4 corners: (+x, +y), (+x, −y), (−x, −y), (−x, +y).
  ASSERT_EQ(d.left_foot_contacts.points.size(), 4u);
  EXPECT_NEAR(d.left_foot_contacts.points[0][0], 0.015 + 0.075, 1e-15);
  EXPECT_NEAR(d.left_foot_contacts.points[0][1], 0.045, 1e-15);
  EXPECT_NEAR(d.left_foot_contacts.points[2][0], 0.015 - 0.075, 1e-15);
  EXPECT_NEAR(d.left_foot_contacts.points[2][1], -0.045, 1e-15);
  EXPECT_EQ(d.left_foot_contacts.points[3][2], -0.06);
  EXPECT_TRUE(d.nominal.base_on_floor);
  EXPECT_EQ(d.passive_joints, (std::vector<std::string>{"l_toe", "r_toe"}));
  ASSERT_EQ(d.mimic_joints.size(), 6u);
  EXPECT_EQ(d.mimic_joints[2].driver, "l_grip_b");
  EXPECT_EQ(d.mimic_joints[2].multiplier, -0.5);
  EXPECT_EQ(d.mimic_joints[2].offset, 0.1);
  EXPECT_EQ(d.joint("l_knee").armature, 0.03);
  EXPECT_TRUE(std::isnan(d.joint("l_knee").torque_limit));  // the URDF's effort
  EXPECT_EQ(*d.simulation.timestep_s, 0.001);
  EXPECT_EQ(d.simulation.cone, "elliptic");
  EXPECT_FALSE(*d.simulation.self_collision);
  EXPECT_EQ(d.simulation.sole_contact->solref[0], 0.004);
  EXPECT_EQ((*d.simulation.mimic_solref)[0], 0.002);
}

TEST(RobotDescription, ResolutionOrderDefaultThenGroupsThenJoint) {
  auto j = minimal();
  // The joint's own entry comes first in the file, yet it wins; groups apply in file order.
  j["joints"] = nlohmann::ordered_json::parse(R"({
    "j2":       {"kv": 20},
    "@default": {"kp": 1, "kv": 2, "torque_limit": 3, "velocity_limit": 4},
    "@wrist":   {"kp": 30, "kv": 30, "armature": 0.01},
    "@left_arm":{"kp": 10, "torque_limit": 11}})");
  const RobotDescription d = load_robot_description(write_temp(j, "order.json"));
  ASSERT_EQ(d.joint_entries.size(), 4u);
  EXPECT_EQ(d.joint_entries[0].first, "j2");  // file order kept
  EXPECT_TRUE(std::isnan(d.joint_entries[0].second.kp));  // absent field -> NaN
  EXPECT_EQ(d.joint_entries[0].second.kv, 20);

  const auto j1 = d.joint("j1");  // default, then @left_arm
  EXPECT_EQ(j1.kp, 10);
  EXPECT_EQ(j1.kv, 2);
  EXPECT_EQ(j1.torque_limit, 11);
  EXPECT_EQ(j1.velocity_limit, 4);
  EXPECT_TRUE(std::isnan(j1.armature));
  std::map<std::string, std::string> set_by;
  const auto j2 = d.joint("j2", &set_by);  // default, @wrist, then @left_arm (file order), then its own entry
  EXPECT_EQ(j2.kp, 10);
  EXPECT_EQ(j2.kv, 20);
  EXPECT_EQ(j2.torque_limit, 11);
  EXPECT_EQ(j2.armature, 0.01);
  EXPECT_EQ(set_by["kp"], "joints.@left_arm");
  EXPECT_EQ(set_by["kv"], "joints.j2");
  EXPECT_EQ(set_by["armature"], "joints.@wrist");
  EXPECT_EQ(set_by["velocity_limit"], "joints.@default");
  const auto j3 = d.joint("j3");  // in no group: default only
  EXPECT_EQ(j3.kp, 1);
  EXPECT_EQ(j3.velocity_limit, 4);
}

TEST(RobotDescription, PathsAreAbsoluteAndRelativeToTheFile) {
  const RobotDescription d = load_robot_description(write_temp(minimal(), "paths.json"));
  EXPECT_TRUE(fs::path(d.path).is_absolute());
  EXPECT_EQ(fs::path(d.model_path), fs::path(d.path).parent_path() / "tiny.xml");
  EXPECT_EQ(fs::path(d.mesh_dir), fs::path(d.path).parent_path());  // default: the model's directory
  EXPECT_EQ(d.fall_height_m, 0.3);
}

TEST(RobotDescription, FramesAndRectanglesTakeRpyAsInUrdf) {
  auto j = minimal();
  j["frames"]["left_hand"]["rpy"] = {0.3, -0.2, 0.5};
  j["contacts"]["right_foot"]["rpy"] = {0, 0, M_PI / 2};
  const RobotDescription d = load_robot_description(write_temp(j, "rpy.json"));
  // R = Rz(0.5) Ry(−0.2) Rx(0.3), from its quaternion, against the product of the three rotations.
  const auto& q = d.left_hand.quat;
  const double w = q[0], x = q[1], y = q[2], z = q[3];
  const double R20 = 2 * (x * z - w * y), R21 = 2 * (y * z + w * x), R10 = 2 * (x * y + w * z);
  EXPECT_NEAR(R20, -std::sin(-0.2), 1e-15);                        // −sin(pitch)
  EXPECT_NEAR(R21, std::cos(-0.2) * std::sin(0.3), 1e-15);         // cos(pitch) sin(roll)
  EXPECT_NEAR(R10, std::sin(0.5) * std::cos(-0.2), 1e-15);         // sin(yaw) cos(pitch)
  EXPECT_NEAR(w * w + x * x + y * y + z * z, 1, 1e-15);
  // A rectangle turned by 90° about z: its +x corner side now lies along +y.
  const auto& c = d.right_foot_contacts.points;
  ASSERT_EQ(c.size(), 4u);
  EXPECT_NEAR(c[0][0], 0.03 - 0.06, 1e-15);
  EXPECT_NEAR(c[0][1], 0.11, 1e-15);
}

TEST(RobotDescription, OldSchemaFieldsSayWhereTheyWent) {
  auto j = minimal();
  j.erase("model");
  j["mjcf"] = "tiny.xml";
  j.erase("nominal_posture");
  j["nominal_keyframe"] = "home";
  j["frames"]["left_foot"] = "lf";
  j["contacts"]["left_foot"] = {"a", "b", "c", "d"};
  const auto problems = problems_of(j);
  ASSERT_EQ(problems.size(), 4u);
  std::map<std::string, std::string> fix;
  for (const auto& p : problems) fix[p.field] = p.fix;
  EXPECT_NE(fix["mjcf"].find("\"model\": \"tiny.xml\""), std::string::npos) << fix["mjcf"];
  EXPECT_NE(fix["nominal_keyframe"].find("\"nominal_posture\": {\"keyframe\": \"home\"}"), std::string::npos);
  EXPECT_NE(fix["frames.left_foot"].find("{\"site\": \"lf\"}"), std::string::npos);
  EXPECT_NE(fix["contacts.left_foot"].find("{\"sites\": [\"a\",\"b\",\"c\",\"d\"]}"), std::string::npos) << fix["contacts.left_foot"];
}

TEST(RobotDescription, MissingLeftArmGroupNamesTheFileAndTheScenario) {
  auto j = minimal();
  j["joint_groups"].erase("left_arm");
  j["joint_groups"]["arm"] = {"j1"};
  const std::string path = write_temp(j, "no_left_arm.json");
  try {
    load_robot_description(path);
    ADD_FAILURE() << "no error";
  } catch (const DescriptionError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(fs::path(path).lexically_normal().string()), std::string::npos) << msg;
    EXPECT_NE(msg.find("joint_groups.left_arm"), std::string::npos) << msg;
    EXPECT_NE(msg.find("the scenario needs the group \"left_arm\""), std::string::npos) << msg;
    EXPECT_NE(msg.find("posture"), std::string::npos) << msg;
    ASSERT_EQ(e.problems().size(), 1u);
  }
}

TEST(RobotDescription, EveryProblemIsReportedAtOnce) {
  auto j = minimal();
  j.erase("name");                                      // 1: missing
  j["base_body"] = 3;                                   // 2: wrong type
  j["frames"].erase("right_foot");                      // 3: missing scenario frame
  j["contacts"]["right_foot"]["size"] = {0.2, -0.1};    // 4: negative size
  j["joints"]["j1"] = {{"kp", -1}, {"stiffness", 2}};   // 5, 6: negative gain, unknown field
  j["joints"]["@legs"] = {{"kp", 1}};                   // 7: unknown group
  j["simulation"] = {{"cone", "round"}};                // 8: unknown value
  j["fall_hieght_m"] = 0.2;                             // 9: unknown top-level field (a typo)
  const auto problems = problems_of(j);
  std::set<std::string> fields;
  for (const auto& p : problems) fields.insert(p.field);
  EXPECT_EQ(problems.size(), 9u);
  for (const char* f : {"name", "base_body", "frames.right_foot", "contacts.right_foot.size", "joints.j1.kp",
                        "joints.j1.stiffness", "joints.@legs", "simulation.cone", "fall_hieght_m"})
    EXPECT_TRUE(fields.count(f)) << f;
  // One message lists them all, numbered.
  try {
    load_robot_description(write_temp(j, "bad.json"));
  } catch (const DescriptionError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("9 problems"), std::string::npos) << msg;
    EXPECT_NE(msg.find("\n  9. "), std::string::npos) << msg;
    EXPECT_NE(msg.find("fix: "), std::string::npos) << msg;
  }
}

TEST(RobotDescription, MissingOrMalformedFieldsAreReported) {
  for (const char* key : {"name", "model", "base_body", "torso_body", "frames", "contacts", "nominal_posture", "joint_groups", "joints"}) {
    auto j = minimal();
    j.erase(key);
    expect_problem(j, key, "missing");
  }
  using J = nlohmann::ordered_json;
  struct Case {
    std::function<void(J&)> edit;
    const char* field;
    const char* needle;
  };
  const Case cases[] = {
      {[](J& j) { j["frames"].erase("left_hand"); }, "frames.left_hand", "missing"},
      {[](J& j) { j["frames"]["left_hand"] = {{"site", "x"}, {"body", "y"}}; }, "frames.left_hand", "both"},
      {[](J& j) { j["frames"]["left_hand"]["quat"] = {1, 0, 0, 0.5}; }, "frames.left_hand.quat", "unit quaternion"},
      {[](J& j) { j["contacts"]["right_foot"] = {{"body", "r_foot"}}; }, "contacts.right_foot", "no contact points"},
      {[](J& j) { j["contacts"]["right_foot"] = {{"body", "r_foot"}, {"points", {{0, 0}}}}; }, "contacts.right_foot.points[0]", "3 finite numbers"},
      {[](J& j) { j["joint_groups"]["left_arm"] = {"j1", 3}; }, "joint_groups.left_arm[1]", ""},
      {[](J& j) { j["joints"]["@default"]["kp"] = "stiff"; }, "joints.@default.kp", "finite number"},
      {[](J& j) { j["joints"]["j1"] = {{"torque_limit", 0}}; }, "joints.j1.torque_limit", "> 0"},
      {[](J& j) { j["model"] = "tiny.sdf"; }, "model", "format"},
      {[](J& j) { j["model"] = "nothere.xml"; }, "model", "no such file"},
      {[](J& j) { j["mesh_dir"] = "no_meshes_here"; }, "mesh_dir", "no such directory"},
      {[](J& j) { j["nominal_posture"] = {{"keyframe", "home"}, {"joints", {{"j1", 0.1}}}}; }, "nominal_posture", "both"},
      {[](J& j) { j["mimic_joints"] = {{{"joint", "j1"}, {"driver", "j1"}}}; }, "mimic_joints[0]", "follows itself"},
      {[](J& j) { j["floor"] = "none"; }, "floor", "unknown value"},
      {[](J& j) { j["simulation"] = {{"timestep_s", 0}}; }, "simulation.timestep_s", "> 0"},
      {[](J& j) { j["schema"] = "frugal-robot/1"; }, "schema", "unknown schema"},
      {[](J& j) { j["fall_height_m"] = "low"; }, "fall_height_m", "finite number"},
      {[](J& j) { j["base_body"] = ""; }, "base_body", "non-empty string"},
  };
  for (const Case& c : cases) {
    auto j = minimal();
    c.edit(j);
    expect_problem(j, c.field, c.needle);
  }
}

TEST(RobotDescription, UnreadableOrInvalidFile) {
  EXPECT_THROW(load_robot_description("/nonexistent/robot.json"), DescriptionError);
  const fs::path p = temp_dir() / "broken.json";
  std::ofstream(p) << "{\"name\": ";
  try {
    load_robot_description(p.string());
    ADD_FAILURE() << "no error";
  } catch (const DescriptionError& e) {
    EXPECT_NE(std::string(e.what()).find("broken.json"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("invalid JSON"), std::string::npos) << e.what();
  }
}

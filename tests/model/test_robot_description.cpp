// The robot description file: the shipped humanoid parses, entries resolve in the documented order,
// and every malformed or missing field is reported with the file and the field.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <string>

#include "model/robot_description.hpp"

namespace fs = std::filesystem;
using frugal::model::load_robot_description;
using frugal::model::RobotDescription;

namespace {

// A minimal valid description; tests edit it and write it to a temporary file.
nlohmann::ordered_json minimal() {
  return nlohmann::ordered_json::parse(R"({
    "name": "tiny", "mjcf": "tiny.xml", "base_body": "base", "torso_body": "trunk",
    "frames": {"left_hand": "lh", "right_hand": "rh", "left_foot": "lf", "right_foot": "rf"},
    "contacts": {"left_foot": ["a", "b", "c", "d"], "right_foot": ["e", "f", "g", "h"]},
    "nominal_keyframe": "home",
    "joint_groups": {"arm": ["j1", "j2"], "wrist": ["j2"]},
    "joints": {"@default": {"kp": 1, "kv": 2, "torque_limit": 3, "velocity_limit": 4}},
    "fall_height_m": 0.3})");
}

std::string write_temp(const nlohmann::ordered_json& j, const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / "frugal_test_robot_description";
  fs::create_directories(dir);
  const fs::path p = dir / name;
  std::ofstream(p) << j.dump(2);
  return p.string();
}

// Expects loading to throw a message that names the file and contains `needle`.
void expect_error(const nlohmann::ordered_json& j, const std::string& needle) {
  const std::string path = write_temp(j, "bad.json");
  try {
    load_robot_description(path);
    ADD_FAILURE() << "no error for " << needle;
  } catch (const std::runtime_error& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("bad.json"), std::string::npos) << msg;
    EXPECT_NE(msg.find(needle), std::string::npos) << msg;
  }
}

}  // namespace

TEST(RobotDescription, ShippedHumanoidParses) {
  const RobotDescription d = load_robot_description(frugal::model::default_robot_path());
  EXPECT_EQ(d.name, "frugal_humanoid");
  EXPECT_TRUE(fs::path(d.path).is_absolute());
  EXPECT_TRUE(fs::exists(d.mjcf_path)) << d.mjcf_path;
  EXPECT_EQ(fs::path(d.mjcf_path).parent_path(), fs::path(d.path).parent_path());
  EXPECT_EQ(d.base_body, "pelvis");
  EXPECT_EQ(d.torso_body, "torso");
  EXPECT_EQ(d.left_hand, "lh_palm");
  EXPECT_EQ(d.right_foot, "rf_sole");
  ASSERT_EQ(d.left_foot_contacts.size(), 4u);
  EXPECT_EQ(d.left_foot_contacts[0], "lf_c0");
  EXPECT_EQ(d.right_foot_contacts[3], "rf_c3");
  EXPECT_EQ(d.nominal_keyframe, "stand");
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
  }
  // The published torque limits.
  EXPECT_EQ(d.joint("l_hip_yaw").torque_limit, 35);
  EXPECT_EQ(d.joint("r_hip_pitch").torque_limit, 140);
  EXPECT_EQ(d.joint("l_hip_roll").torque_limit, 100);
  EXPECT_EQ(d.joint("r_knee").torque_limit, 100);
  EXPECT_EQ(d.joint("l_ankle_pitch").torque_limit, 65);
  EXPECT_EQ(d.joint("r_ankle_roll").torque_limit, 45);
  EXPECT_EQ(d.joint("chest_pitch").torque_limit, 120);
  EXPECT_EQ(d.joint("l_shoulder_roll").torque_limit, 50);
  EXPECT_EQ(d.joint("r_elbow_yaw").torque_limit, 40);
  EXPECT_EQ(d.joint("l_wrist_pitch").torque_limit, 30);
  EXPECT_EQ(d.joint("head_yaw").torque_limit, 13);
  EXPECT_GE(d.joint("l_knee").kp, 1000);  // the legs need stiff servos to stand
}

TEST(RobotDescription, ResolutionOrderDefaultThenGroupsThenJoint) {
  auto j = minimal();
  // The joint's own entry comes first in the file, yet it wins; groups apply in file order.
  j["joints"] = nlohmann::ordered_json::parse(R"({
    "j2":       {"kv": 20},
    "@default": {"kp": 1, "kv": 2, "torque_limit": 3, "velocity_limit": 4},
    "@wrist":   {"kp": 30, "kv": 30},
    "@arm":     {"kp": 10, "torque_limit": 11}})");
  const RobotDescription d = load_robot_description(write_temp(j, "order.json"));
  ASSERT_EQ(d.joint_entries.size(), 4u);
  EXPECT_EQ(d.joint_entries[0].first, "j2");  // file order kept
  EXPECT_TRUE(std::isnan(d.joint_entries[0].second.kp));  // absent field -> NaN
  EXPECT_EQ(d.joint_entries[0].second.kv, 20);

  const auto j1 = d.joint("j1");  // default, then @arm
  EXPECT_EQ(j1.kp, 10);
  EXPECT_EQ(j1.kv, 2);
  EXPECT_EQ(j1.torque_limit, 11);
  EXPECT_EQ(j1.velocity_limit, 4);
  const auto j2 = d.joint("j2");  // default, @wrist, then @arm (file order), then its own entry
  EXPECT_EQ(j2.kp, 10);
  EXPECT_EQ(j2.kv, 20);
  EXPECT_EQ(j2.torque_limit, 11);
  const auto j3 = d.joint("j3");  // in no group: default only
  EXPECT_EQ(j3.kp, 1);
  EXPECT_EQ(j3.velocity_limit, 4);
}

TEST(RobotDescription, PathsAreAbsoluteAndRelativeToTheFile) {
  const RobotDescription d = load_robot_description(write_temp(minimal(), "paths.json"));
  EXPECT_TRUE(fs::path(d.path).is_absolute());
  EXPECT_EQ(fs::path(d.mjcf_path), fs::path(d.path).parent_path() / "tiny.xml");
  EXPECT_EQ(d.fall_height_m, 0.3);
}

TEST(RobotDescription, UnsetFieldNamesJointAndField) {
  auto j = minimal();
  j["joints"] = nlohmann::ordered_json::parse(R"({"@default": {"kp": 1, "kv": 2, "torque_limit": 3},
                                                   "j1": {"velocity_limit": 5}})");
  const RobotDescription d = load_robot_description(write_temp(j, "unset.json"));
  EXPECT_EQ(d.joint("j1").velocity_limit, 5);
  try {
    d.joint("j2");
    ADD_FAILURE() << "no error";
  } catch (const std::runtime_error& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("unset.json"), std::string::npos) << msg;
    EXPECT_NE(msg.find("j2"), std::string::npos) << msg;
    EXPECT_NE(msg.find("velocity_limit"), std::string::npos) << msg;
  }
}

TEST(RobotDescription, MissingOrMalformedFieldsAreReported) {
  for (const char* key : {"name", "mjcf", "base_body", "torso_body", "frames", "contacts", "nominal_keyframe",
                          "joint_groups", "joints"}) {
    auto j = minimal();
    j.erase(key);
    expect_error(j, std::string("\"") + key + "\"");
  }
  {
    auto j = minimal();
    j["frames"].erase("left_hand");
    expect_error(j, "frames.left_hand");
  }
  {
    auto j = minimal();
    j["contacts"]["right_foot"] = {"a", "b", "c"};
    expect_error(j, "contacts.right_foot");
  }
  {
    auto j = minimal();
    j["joint_groups"]["arm"] = {"j1", 3};
    expect_error(j, "joint_groups.arm");
  }
  {
    auto j = minimal();
    j["joints"]["@default"]["kp"] = "stiff";
    expect_error(j, "joints.@default.kp");
  }
  {
    auto j = minimal();
    j["joints"]["j1"] = {{"kp", -1}};
    expect_error(j, "joints.j1.kp");
  }
  {
    auto j = minimal();
    j["joints"]["j1"] = {{"stiffness", 1}};
    expect_error(j, "joints.j1.stiffness");
  }
  {
    auto j = minimal();
    j["joints"]["@legs"] = {{"kp", 1}};  // no such group
    expect_error(j, "joints.@legs");
  }
  {
    auto j = minimal();
    j["fall_height_m"] = "low";
    expect_error(j, "fall_height_m");
  }
  {
    auto j = minimal();
    j["base_body"] = "";
    expect_error(j, "base_body");
  }
}

TEST(RobotDescription, UnreadableOrInvalidFile) {
  EXPECT_THROW(load_robot_description("/nonexistent/robot.json"), std::runtime_error);
  const fs::path p = fs::temp_directory_path() / "frugal_test_robot_description" / "broken.json";
  fs::create_directories(p.parent_path());
  std::ofstream(p) << "{\"name\": ";
  try {
    load_robot_description(p.string());
    ADD_FAILURE() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("broken.json"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("invalid JSON"), std::string::npos) << e.what();
  }
}

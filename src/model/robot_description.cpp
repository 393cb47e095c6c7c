#include "model/robot_description.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <stdexcept>

namespace frugal::model {
namespace {

using Json = nlohmann::ordered_json;  // keeps "joints" entries in file order (they override in order)
constexpr double kUnset = std::numeric_limits<double>::quiet_NaN();

[[noreturn]] void fail(const std::string& file, const std::string& field, const std::string& what) {
  throw std::runtime_error("robot description " + file + ": field \"" + field + "\": " + what);
}

const Json& member(const Json& obj, const std::string& key, const std::string& file, const std::string& where) {
  const std::string field = where.empty() ? key : where + "." + key;
  if (!obj.is_object()) fail(file, where, "expected an object");
  auto it = obj.find(key);
  if (it == obj.end()) fail(file, field, "missing");
  return *it;
}

std::string string_member(const Json& obj, const std::string& key, const std::string& file, const std::string& where = "") {
  const Json& v = member(obj, key, file, where);
  const std::string field = where.empty() ? key : where + "." + key;
  if (!v.is_string() || v.get<std::string>().empty()) fail(file, field, "expected a non-empty string");
  return v.get<std::string>();
}

std::vector<std::string> string_list(const Json& v, const std::string& file, const std::string& field) {
  if (!v.is_array()) fail(file, field, "expected an array of strings");
  std::vector<std::string> out;
  for (const Json& e : v) {
    if (!e.is_string() || e.get<std::string>().empty()) fail(file, field, "expected an array of non-empty strings");
    out.push_back(e.get<std::string>());
  }
  return out;
}

JointSpec parse_spec(const Json& v, const std::string& file, const std::string& field) {
  if (!v.is_object()) fail(file, field, "expected an object with kp, kv, torque_limit, velocity_limit");
  JointSpec s{kUnset, kUnset, kUnset, kUnset};
  for (auto it = v.begin(); it != v.end(); ++it) {
    const std::string f = field + "." + it.key();
    if (!it->is_number()) fail(file, f, "expected a number");
    const double x = it->get<double>();
    if (!std::isfinite(x) || x < 0) fail(file, f, "expected a finite non-negative number");
    if (it.key() == "kp") s.kp = x;
    else if (it.key() == "kv") s.kv = x;
    else if (it.key() == "torque_limit") s.torque_limit = x;
    else if (it.key() == "velocity_limit") s.velocity_limit = x;
    else fail(file, f, "unknown field (expected kp, kv, torque_limit, velocity_limit)");
  }
  return s;
}

void override_with(JointSpec& s, const JointSpec& e) {
  if (!std::isnan(e.kp)) s.kp = e.kp;
  if (!std::isnan(e.kv)) s.kv = e.kv;
  if (!std::isnan(e.torque_limit)) s.torque_limit = e.torque_limit;
  if (!std::isnan(e.velocity_limit)) s.velocity_limit = e.velocity_limit;
}

}  // namespace

JointSpec RobotDescription::joint(const std::string& joint_name) const {
  JointSpec s{kUnset, kUnset, kUnset, kUnset};
  auto in_group = [&](const std::string& group) {
    auto g = joint_groups.find(group);
    if (g == joint_groups.end()) return false;
    for (const auto& j : g->second)
      if (j == joint_name) return true;
    return false;
  };
  // Precedence: @default < @group (in file order) < the joint's own entry, whatever the file order.
  for (const auto& [key, e] : joint_entries)
    if (key == "@default") override_with(s, e);
  for (const auto& [key, e] : joint_entries)
    if (key.size() > 1 && key[0] == '@' && key != "@default" && in_group(key.substr(1))) override_with(s, e);
  for (const auto& [key, e] : joint_entries)
    if (key == joint_name) override_with(s, e);
  const char* missing = std::isnan(s.kp) ? "kp"
                        : std::isnan(s.kv) ? "kv"
                        : std::isnan(s.torque_limit) ? "torque_limit"
                        : std::isnan(s.velocity_limit) ? "velocity_limit"
                                                       : nullptr;
  if (missing)
    throw std::runtime_error("robot description " + path + ": joint \"" + joint_name + "\": field \"" + missing +
                             "\" is set by neither \"@default\", one of its \"@group\" entries, nor its own entry");
  return s;
}

RobotDescription load_robot_description(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path file = fs::absolute(path, ec);
  const std::string name = ec ? path : file.lexically_normal().string();
  std::ifstream in(name);
  if (!in) throw std::runtime_error("robot description " + name + ": cannot open the file");
  Json j;
  try {
    j = Json::parse(in, nullptr, true, /*ignore_comments=*/true);
  } catch (const nlohmann::json::parse_error& e) {
    throw std::runtime_error("robot description " + name + ": invalid JSON: " + e.what());
  }
  if (!j.is_object()) throw std::runtime_error("robot description " + name + ": expected a JSON object at top level");

  RobotDescription d;
  d.path = name;
  d.name = string_member(j, "name", name);
  const fs::path mjcf = fs::path(string_member(j, "mjcf", name));
  d.mjcf_path = (mjcf.is_absolute() ? mjcf : fs::path(name).parent_path() / mjcf).lexically_normal().string();
  d.base_body = string_member(j, "base_body", name);
  d.torso_body = string_member(j, "torso_body", name);

  const Json& frames = member(j, "frames", name, "");
  d.left_hand = string_member(frames, "left_hand", name, "frames");
  d.right_hand = string_member(frames, "right_hand", name, "frames");
  d.left_foot = string_member(frames, "left_foot", name, "frames");
  d.right_foot = string_member(frames, "right_foot", name, "frames");

  const Json& contacts = member(j, "contacts", name, "");
  d.left_foot_contacts = string_list(member(contacts, "left_foot", name, "contacts"), name, "contacts.left_foot");
  d.right_foot_contacts = string_list(member(contacts, "right_foot", name, "contacts"), name, "contacts.right_foot");
  if (d.left_foot_contacts.size() != 4) fail(name, "contacts.left_foot", "expected 4 sole-corner sites");
  if (d.right_foot_contacts.size() != 4) fail(name, "contacts.right_foot", "expected 4 sole-corner sites");

  d.nominal_keyframe = string_member(j, "nominal_keyframe", name);

  const Json& groups = member(j, "joint_groups", name, "");
  if (!groups.is_object()) fail(name, "joint_groups", "expected an object of name -> [joint names]");
  for (auto it = groups.begin(); it != groups.end(); ++it) {
    if (it.key().empty() || it.key()[0] == '@') fail(name, "joint_groups." + it.key(), "a group name must not be empty or start with '@'");
    d.joint_groups[it.key()] = string_list(*it, name, "joint_groups." + it.key());
  }

  const Json& joints = member(j, "joints", name, "");
  if (!joints.is_object()) fail(name, "joints", "expected an object of entries");
  for (auto it = joints.begin(); it != joints.end(); ++it) {
    const std::string& key = it.key();
    if (key.size() > 1 && key[0] == '@' && key != "@default" && !d.joint_groups.count(key.substr(1)))
      fail(name, "joints." + key, "no joint group \"" + key.substr(1) + "\" in joint_groups");
    d.joint_entries.emplace_back(key, parse_spec(*it, name, "joints." + key));
  }

  if (auto fall = j.find("fall_height_m"); fall != j.end()) {  // optional, default in the header
    if (!fall->is_number() || !std::isfinite(fall->get<double>())) fail(name, "fall_height_m", "expected a number (m)");
    d.fall_height_m = fall->get<double>();
  }
  return d;
}

std::string default_robot_path() { return FRUGAL_MODELS_DIR "/humanoid/robot.json"; }

}  // namespace frugal::model

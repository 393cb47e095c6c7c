#pragma once
// The small robot description file that sits beside a robot's MJCF (models/<robot>/robot.json).
// Everything robot-specific that frugal needs lives here, so that another MJCF humanoid is
// controlled by writing this file alone. Parsing needs no MuJoCo.
//
// Schema (JSON; paths relative to the file):
// {
//   "name": "frugal_humanoid",
//   "mjcf": "humanoid.xml",
//   "base_body": "pelvis",            // the floating-base body (free joint)
//   "torso_body": "torso",            // where pushes are applied
//   "frames": {"left_hand": "lh_palm", "right_hand": "rh_palm",
//              "left_foot": "lf_sole", "right_foot": "rf_sole"},   // MJCF site names
//   "contacts": {"left_foot": ["lf_c0","lf_c1","lf_c2","lf_c3"],    // sole-corner sites, 4 per foot
//                "right_foot": ["rf_c0","rf_c1","rf_c2","rf_c3"]},
//   "nominal_keyframe": "stand",      // MJCF <key> holding the nominal standing posture
//   "joint_groups": {"left_arm": ["l_shoulder_pitch", ...], "legs": [...], ...},
//   "joints": {                        // per joint, or per group with "@group"; later entries override
//     "@default":  {"kp": 300, "kv": 10, "torque_limit": 50, "velocity_limit": 8},
//     "@legs":     {"kp": 3000, "kv": 30},
//     "l_knee":    {"torque_limit": 100}
//   },
//   "fall_height_m": 0.5              // base below this height counts as fallen
// }
// Position limits and armature come from the MJCF joints themselves.
#include <map>
#include <string>
#include <vector>

namespace frugal::model {

struct JointSpec {
  double kp = 0;               // servo position gain [N·m/rad]
  double kv = 0;               // servo velocity gain [N·m·s/rad]
  double torque_limit = 0;     // |τ| ≤ torque_limit [N·m]
  double velocity_limit = 0;   // |q̇| ≤ velocity_limit [rad/s]
};

struct RobotDescription {
  std::string path;            // the description file itself (absolute)
  std::string name;
  std::string mjcf_path;       // absolute path of the MJCF
  std::string base_body, torso_body;
  std::string left_hand, right_hand, left_foot, right_foot;      // site names
  std::vector<std::string> left_foot_contacts, right_foot_contacts;  // site names
  std::string nominal_keyframe;
  std::map<std::string, std::vector<std::string>> joint_groups;  // group name -> joint names
  // The "joints" entries in file order: key is "@default", "@<group>" or a joint name;
  // a field absent from an entry is NaN there.
  std::vector<std::pair<std::string, JointSpec>> joint_entries;
  double fall_height_m = 0.5;
  // Spec of one joint: "@default", then every "@group" that contains it (file order), then its own
  // entry. Throws std::runtime_error (naming the file and joint) when a field stays unset.
  JointSpec joint(const std::string& joint_name) const;
};

// Throws std::runtime_error naming the file and the field for a missing or malformed entry.
RobotDescription load_robot_description(const std::string& path);

// Default robot shipped with frugal: FRUGAL_MODELS_DIR/humanoid/robot.json
std::string default_robot_path();

}  // namespace frugal::model

#pragma once
// The robot description file (models/<robot>/robot.json): everything frugal needs beyond the robot's
// own model file, which is an MJCF or a URDF taken as published and never edited. The schema, field by
// field (required, default, unit, what it replaced), is docs/robot_description.md; this header holds the
// parsed form. Parsing needs no MuJoCo: it checks types, units and ranges; the names are checked against
// the compiled model by Model::load / the Simulator (model/robot_build.hpp).
//
// Every problem is collected and reported at once: one DescriptionError lists them all, each with the
// file, the field and a fix.
#include <array>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace frugal::model {

// ---------------------------------------------------------------------------------------------
// Problems

struct DescriptionProblem {
  std::string file;     // the description file (absolute)
  std::string field;    // e.g. "joints.@legs.kp"; empty for the file as a whole
  std::string message;  // what is wrong
  std::string fix;      // what to do about it
};

// Thrown by load_robot_description, Model::load and the Simulator for a description (or its model file)
// frugal cannot use; what() lists every problem, numbered, each with file, field and fix.
class DescriptionError : public std::runtime_error {
 public:
  explicit DescriptionError(std::vector<DescriptionProblem> problems);
  const std::vector<DescriptionProblem>& problems() const { return problems_; }

 private:
  std::vector<DescriptionProblem> problems_;
};

// Collects problems of one description file; throw_if_any() raises them all as one DescriptionError.
class ProblemList {
 public:
  explicit ProblemList(std::string file) : file_(std::move(file)) {}
  void add(std::string field, std::string message, std::string fix);
  bool empty() const { return list_.empty(); }
  size_t size() const { return list_.size(); }
  const std::string& file() const { return file_; }
  const std::vector<DescriptionProblem>& list() const { return list_; }
  void throw_if_any() const;

 private:
  std::string file_;
  std::vector<DescriptionProblem> list_;
};

// ---------------------------------------------------------------------------------------------
// The parsed description

using Vec3 = std::array<double, 3>;
using Quat = std::array<double, 4>;  // (w, x, y, z)

enum class ModelFormat { mjcf, urdf };

// A frame of the scenario: an MJCF site, or a body plus a pose offset in the body's frame.
struct FrameSpec {
  std::string site;                 // non-empty: the frame is this site
  std::string body;                 // otherwise: this body ...
  Vec3 pos{0, 0, 0};                // ... with this offset [m, body frame]
  Quat quat{1, 0, 0, 0};            // ... and this rotation (from "rpy" or "quat"), frame → body
  bool given() const { return !site.empty() || !body.empty(); }
};

// One foot's contact points: MJCF sites, or points on a body (a rectangle's 4 corners, or a list).
struct ContactSpec {
  std::vector<std::string> sites;
  std::string body;
  std::vector<Vec3> points;         // [m, body frame]; a rectangle is expanded to its corners here
};

struct NominalPostureSpec {
  std::string keyframe;                               // an MJCF <key>, or:
  std::vector<std::pair<std::string, double>> joints; // joint values [rad]; unlisted joints 0
  bool base_on_floor = true;                          // upright over the origin, lowest contact at z = 0
  Vec3 base_pos{0, 0, 0};                             // otherwise this base pose [m, world]
  Quat base_quat{1, 0, 0, 0};
};

struct MimicSpec {                  // joint = offset + multiplier · driver  [rad]
  std::string joint, driver;
  double multiplier = 1, offset = 0;
};

// One "joints" entry; a field it does not set is NaN.
struct JointSpec {
  double kp;                        // servo position gain [N·m/rad]
  double kv;                        // servo velocity gain [N·m·s/rad]
  double armature;                  // [kg·m²], replaces the model file's
  double torque_limit;              // |τ| ≤ torque_limit [N·m]
  double velocity_limit;            // |q̇| ≤ velocity_limit [rad/s]
};

struct SoleContactSpec {
  Vec3 friction{1, 0.005, 0.0001};  // sliding, torsional, rolling
  std::array<double, 2> solref{0.02, 1};
  Vec3 solimp{0.9, 0.95, 0.001};
};

struct SimulationSpec {             // each unset field keeps the model file's (or MuJoCo's) value
  std::optional<double> timestep_s;
  std::string integrator;           // "Euler", "RK4", "implicit"; empty: the file's
  std::string cone;                 // "pyramidal", "elliptic"; empty: the file's
  std::optional<double> impratio;
  std::optional<bool> self_collision;           // set: frugal sets the collision filters
  std::optional<SoleContactSpec> sole_contact;  // floor and floor-contact bodies
  std::optional<std::array<double, 2>> mimic_solref;
  bool joint_friction = true;       // false: the model's joint friction (URDF <dynamics friction>) is dropped
};

enum class FloorMode { automatic, add, model };

struct RobotDescription {
  std::string path;                 // the description file itself (absolute)
  std::string name;
  std::string model_path;           // absolute path of the MJCF or URDF
  ModelFormat format = ModelFormat::mjcf;
  std::string mesh_dir;             // absolute; where URDF meshes are looked up
  std::string base_body, torso_body;
  FloorMode floor = FloorMode::automatic;
  FrameSpec left_hand, right_hand, left_foot, right_foot;  // right_hand optional
  FrameSpec torso;  // optional: the walk's torso orientation task frame (frames.torso)
  ContactSpec left_foot_contacts, right_foot_contacts;
  std::vector<std::string> floor_contact_bodies;           // empty: the contact bodies
  NominalPostureSpec nominal;
  std::map<std::string, std::vector<std::string>> joint_groups;  // group name -> joint names
  std::vector<std::string> passive_joints;
  std::vector<MimicSpec> mimic_joints;
  // The "joints" entries in file order: key "@default", "@<group>" or a joint name.
  std::vector<std::pair<std::string, JointSpec>> joint_entries;
  std::vector<std::pair<std::string, std::string>> compiler;  // extra MuJoCo <compiler> attributes
  SimulationSpec simulation;
  double fall_height_m = 0.5;

  // The spec of one joint: "@default", then every "@group" entry whose group contains it (file order),
  // then its own entry. Fields no entry sets stay NaN; set_by (if given) receives, per field name, the
  // entry that set it ("joints.@legs"), for error messages.
  JointSpec joint(const std::string& joint_name, std::map<std::string, std::string>* set_by = nullptr) const;
  bool in_group(const std::string& group, const std::string& joint_name) const;
};

// Joint groups and frames the scenario (controller, measures) needs; see docs/robot_description.md.
inline constexpr const char* kScenarioGroups[] = {"left_arm"};

// Reads and checks the file; throws DescriptionError listing every problem found.
RobotDescription load_robot_description(const std::string& path);
// The same, adding the problems to `problems` instead of throwing (what could be parsed is returned).
RobotDescription parse_robot_description(const std::string& path, ProblemList& problems);

// Default robot shipped with frugal: models_dir()/humanoid/robot.json (model/models_dir.hpp)
std::string default_robot_path();

}  // namespace frugal::model

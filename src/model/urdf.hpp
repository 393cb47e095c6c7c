#pragma once
// What frugal reads from a URDF itself, because MuJoCo 2.2.2's URDF compiler drops it silently:
// <mimic> (no equality is made), <limit effort velocity> (no mjModel field), <transmission> (no
// actuator). And the in-memory copy MuJoCo compiles: the file with a <mujoco><compiler …/></mujoco>
// element (fusestatic="false": fixed links keep their bodies and the root link its mass; see
// models/kid/README.md). Pure XML (tinyxml2); no MuJoCo here.
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace frugal::model::urdf {

struct Joint {
  std::string name, type;             // revolute, continuous, prismatic, fixed, floating, planar
  std::string parent, child;          // link names
  std::optional<double> effort;       // <limit effort> [N·m]
  std::optional<double> velocity;     // <limit velocity> [rad/s]
  std::optional<double> friction;     // <dynamics friction> [N·m] (MuJoCo: frictionloss)
  bool has_mimic = false;
  std::string mimic_joint;            // <mimic joint>: the driver
  double mimic_multiplier = 1, mimic_offset = 0;
  bool has_transmission = false;      // named by a <transmission>
};

struct MeshRef {
  std::string filename;               // as written: package://…, file://…, relative or absolute
  std::string link;
  bool collision = false;             // <collision> (else <visual>)
};

struct Robot {
  std::string name;
  std::vector<std::string> links;
  std::vector<Joint> joints;          // in file order
  std::vector<MeshRef> meshes;
  std::string root_link;              // the link that is no joint's child
  const Joint* joint(const std::string& name) const;
};

// Parses URDF text; returns an error message (empty if fine) in *error.
Robot parse(const std::string& text, std::string* error);

// The URDF text with <mujoco><compiler …/></mujoco> as the first child of <robot> (an existing
// <mujoco> element is kept and its <compiler> gets the attributes, overriding the file's).
std::string with_mujoco_compiler(const std::string& text, const std::vector<std::pair<std::string, std::string>>& attributes,
                                 std::string* error);

// The mesh file a URDF filename refers to, looked up on disk: an absolute path (or file://…) as is;
// package://<pkg>/<path> and relative names under mesh_dir (by their path, then by file name), then
// beside the URDF (and, for package://, in the URDF directory's parent, the usual ROS layout).
// Empty if none exists; *tried receives the paths looked at.
std::string resolve_mesh(const std::string& filename, const std::string& urdf_dir, const std::string& mesh_dir,
                         std::vector<std::string>* tried);

}  // namespace frugal::model::urdf

#pragma once
// Internal to src/model and src/sim: the ONE function that turns a robot description and its model
// file (an MJCF or a URDF, never edited) into the mjModel frugal uses. The controller's Model and the
// Simulator each call it for a model of their own.
//
//   URDF: frugal reads what MuJoCo 2.2.2 drops (<mimic>, <limit effort velocity>, <transmission>;
//         model/urdf.hpp); MuJoCo compiles an in-memory copy with <mujoco><compiler fusestatic="false"
//         discardvisual="false"/></mujoco> from a VFS holding it and its meshes; mj_saveLastXML gives
//         that model as MJCF, which is edited (below) and compiled again from the VFS.
//   MJCF: compiled as it is; when something must be added, its text (includes expanded) is edited
//         and compiled from a VFS standing in for the file (meshes and textures come from the disk,
//         relative to the file, as for the file itself).
//   Edits (model/mjcf_edit.hpp): a free joint on the base body if it has none, a floor if the file
//         has none, a site per frame or contact point given as body + offset, a joint equality per
//         mimic joint the file does not couple itself (solref of simulation.mimic_solref), the
//         description's armature and physics options.
//   Then, on the compiled model: collision filters (for a URDF, or when simulation.self_collision
//   is set), sole contact parameters, joint friction; every joint resolved (kind, gains, limits),
//   frames, contacts and the nominal posture; and every check, with all problems reported at once.
#include <Eigen/Core>
#include <vector>

#include "model/model.hpp"
#include "model/mujoco_loader.hpp"
#include "model/robot_description.hpp"

namespace frugal::model {

struct BuiltRobot {
  MjModelPtr m;                                   // null if the model could not be compiled
  std::vector<Joint> joints;                      // every hinge in model order
  std::vector<int> joint_mj_id;                   // MuJoCo joint id of joints[j]
  std::vector<int> servoed, passive, mimic;       // indices into joints by kind
  int base_body = -1, torso_body = -1;            // MuJoCo body ids
  FrameId left_hand = -1, right_hand = -1, left_foot = -1, right_foot = -1, torso = -1;  // site ids
  std::vector<FrameId> left_contacts, right_contacts;                        // site ids
  std::vector<int> floor_contact_bodies;          // bodies that may touch the floor (no fall)
  std::vector<int> floor_geoms;                   // the world's planes
  Eigen::VectorXd nominal_q;                      // = MuJoCo qpos (free joint first)
};

// Compiles and resolves; adds every problem found to `problems`. The result is complete only when
// no problem was added.
BuiltRobot build_robot(const RobotDescription& d, ProblemList& problems);

// Loads the description file and builds it; throws DescriptionError with every problem of both.
BuiltRobot load_and_build_robot(const std::string& description_path, RobotDescription* description);

// The explicit servo (τ from the state at the start of the step, then a semi-implicit Euler step)
// is stable for kp h²/I ≤ 1 and kv h/I ≤ 1, I the joint's inertia (M's diagonal at the nominal
// posture, armature included). Adds a problem per gain that breaks this at step h [s].
void check_servo_stiffness(const RobotDescription& d, const BuiltRobot& robot, double h, ProblemList& problems);

}  // namespace frugal::model

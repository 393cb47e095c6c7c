#pragma once
// frugal::model — the controller's view of the robot: an immutable Model plus per-thread Data,
// and free functions f(const Model&, Data&, …). MuJoCo is used underneath but never shows here.
//
// Conventions (frugal's own, used everywhere above this layer):
//   q  ∈ SE(3) × R^nj, size nq = 7 + nj:  [p_base (world, m); quat_base (w, x, y, z), base→world; joints (rad)]
//   v  ∈ R^(6+nj),     size nv = 6 + nj:  [v_base (world frame, m/s); ω_base (base frame, rad/s); q̇_joints (rad/s)]
//   (this is MuJoCo's free-joint layout; conventions.hpp holds the conversions and their tests)
//   Frame Jacobians J (6×nv) map v to [ṗ_frame (world, m/s); ω_frame (world, rad/s)],
//   and drifts are J̇v in the same rows, so that [p̈; ω̇] = J v̇ + J̇v (p̈ is the classical acceleration
//   of the frame origin). Poses are frame→world.
//   Joint order: every hinge of the compiled model in MuJoCo's (depth-first tree) order; joint j has
//   q index 7+j and v index 6+j. Each joint has a kind (servoed, passive, mimic follower); see Joint.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "model/robot_description.hpp"

namespace frugal::model {

using Matrix6X = Eigen::Matrix<double, 6, Eigen::Dynamic>;
using Matrix3X = Eigen::Matrix<double, 3, Eigen::Dynamic>;
using Vector6 = Eigen::Matrix<double, 6, 1>;

struct Pose {                        // frame → world
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p = Eigen::Vector3d::Zero();  // m
};

enum class JointKind {
  servoed,                           // driven by frugal's servo (kp, kv, torque_limit)
  passive,                           // no motor: zero torque (description's passive_joints)
  mimic,                             // follows another joint (URDF <mimic>, MJCF joint equality, description)
};
const char* to_string(JointKind kind);

struct Joint {
  std::string name;
  int q_index = 0, v_index = 0;      // into q and v
  JointKind kind = JointKind::servoed;
  // Mimic followers: q = offset + multiplier · q[driver's q_index], with driver the index (into
  // Model::joints()) of a servoed or passive joint: chains (a mimic of a mimic) are resolved.
  int driver = -1;
  double multiplier = 0, offset = 0; // [1], [rad]
  double lower = 0, upper = 0;       // position limits [rad]; ±inf when the joint has none
  double velocity_limit = 0;         // [rad/s]; +inf for a passive or mimic joint whose model gives none
  double torque_limit = 0;           // [N·m] frugal's servo applies at most; 0 for passive and mimic joints
  double kp = 0, kv = 0;             // low-level servo gains; 0 for passive and mimic joints
  double armature = 0;               // [kg·m²], as in the compiled model (the description's if it sets one)
};

// Index of a frame: a site of the compiled model. The description's frames and contact points given as
// a body plus an offset are sites frugal adds to the model it compiles (the robot's file is untouched).
using FrameId = int;

struct ModelImpl;                    // MuJoCo model, hidden

class Model {
 public:
  // Loads the robot description file and compiles its MJCF or URDF (model/robot_build.hpp). Throws
  // DescriptionError (a std::runtime_error) listing every problem of the description and the model.
  static Model load(const std::string& robot_description_path = default_robot_path());
  Model(Model&&) noexcept;
  Model& operator=(Model&&) noexcept;
  ~Model();

  int nq() const;
  int nv() const;
  int nj() const;
  const RobotDescription& description() const;
  const std::vector<Joint>& joints() const;              // every hinge, see Joint
  const std::vector<int>& servoed_joints() const;        // indices into joints() by kind, ascending
  const std::vector<int>& passive_joints() const;
  const std::vector<int>& mimic_joints() const;
  int joint_index(std::string_view name) const;          // throws std::invalid_argument if unknown
  std::vector<int> group(std::string_view group) const;  // joint indices of a joint group; throws if unknown
  FrameId frame(std::string_view site_name) const;       // throws std::invalid_argument if unknown
  // The description's frames; right_hand() is -1 when the description gives none.
  FrameId left_hand() const, right_hand() const, left_foot() const, right_foot() const;
  FrameId torso() const;  // the description's frames.torso; -1 when it gives none
  const std::vector<FrameId>& contact_points() const;    // the left foot's points, then the right foot's
  const std::vector<FrameId>& left_foot_contacts() const;   // the left foot's part of contact_points()
  const std::vector<FrameId>& right_foot_contacts() const;  // the right foot's part
  std::string frame_name(FrameId frame) const;           // the site's name; throws if out of range
  // Nominal standing configuration (nq): the description's posture (joint values, mimic followers
  // from their drivers, base on the floor; or the keyframe as it is).
  const Eigen::VectorXd& nominal_q() const;
  double timestep() const;                               // the compiled model's physics step [s]
  double total_mass() const;                             // kg
  Eigen::Vector3d gravity() const;                       // m/s², world
  const ModelImpl& impl() const { return *impl_; }

 private:
  Model() = default;
  std::unique_ptr<ModelImpl> impl_;
};

struct DataImpl;

// Per-thread scratch and results. All buffers are allocated in the constructor.
class Data {
 public:
  explicit Data(const Model& model);
  Data(Data&&) noexcept;
  ~Data();
  // Results of compute_terms():
  Eigen::MatrixXd M;                 // nv×nv joint-space inertia, symmetric positive definite
  Eigen::VectorXd h;                 // nv, nonlinear effects (Coriolis, centrifugal, gravity, passive)
                                     // h = C(q,v)v + g(q) − τ_passive(q,v) (joint damping/springs of
                                     // the MJCF), so that M v̇ + h = Sᵀτ + J_cᵀ f holds for the robot
                                     // as MuJoCo simulates it (= mj_inverse's qfrc_inverse without
                                     // contacts). M includes the joints' armature.
  Eigen::Vector3d com;               // m, world
  Matrix3X J_com;                    // 3×nv
  Eigen::Vector3d com_drift;         // J̇_com v, m/s²
  DataImpl& impl() { return *impl_; }
  const DataImpl& impl() const { return *impl_; }

 private:
  std::unique_ptr<DataImpl> impl_;
};

// Everything the controller needs at one state: kinematics, M, h, CoM with Jacobian and drift,
// and what frame_jacobian/frame_drift read. No heap allocation. No collision, constraints or
// actuation are evaluated (the controller's model has contacts disabled). Throws
// std::invalid_argument for wrong sizes, non-finite entries, a base quaternion whose norm is off 1
// by more than 1e-3 (it is normalized internally), or a Data made for another Model.
void compute_terms(const Model& model, Data& data, const Eigen::Ref<const Eigen::VectorXd>& q,
                   const Eigen::Ref<const Eigen::VectorXd>& v);

// The parts of compute_terms that may be skipped: a skipped part keeps the value of the last call
// that computed it (for another state). Whatever the selection, the bodies' kinematics (what the
// frames' velocities, drifts and Jacobians read), the CoM with its Jacobian and the drifts are
// computed: they are the cheap part. A controller whose G and C are frozen needs M only when it
// refreshes them, may hold h for a few periods (docs/levers.md), and reads the poses of a few
// frames only.
struct TermSelection {
  bool mass_matrix = true;  // M: MuJoCo's composite rigid body pass and its dense copy
  bool bias_forces = true;  // h: the passive forces and the recursive Newton–Euler pass
  // The frames to place (frame_pose, and the origin of every frame_* and point_* function); null:
  // every frame. A frame left out keeps its pose of the last call that placed it, for another
  // state: read none of its functions. Throws std::invalid_argument for an id out of range.
  const std::vector<FrameId>* frames = nullptr;
};
void compute_terms(const Model& model, Data& data, const Eigen::Ref<const Eigen::VectorXd>& q,
                   const Eigen::Ref<const Eigen::VectorXd>& v, TermSelection parts);

// Valid after compute_terms() on the same state (a new Data holds the nominal posture at rest).
// O(chain length) or O(1) each; no heap allocation. Throw std::invalid_argument for a frame id
// out of range or a J with the wrong number of columns.
Pose frame_pose(const Model& model, const Data& data, FrameId frame);
void frame_jacobian(const Model& model, Data& data, FrameId frame, Eigen::Ref<Matrix6X> J);  // J is 6×nv
Vector6 frame_velocity(const Model& model, Data& data, FrameId frame);                        // J v
Vector6 frame_drift(const Model& model, Data& data, FrameId frame);                           // J̇ v
// Translational rows only (3×nv, world): for points such as the sole corners, whose contact forces
// enter as J_cᵀ f. Same cost as one column walk of the kinematic chain; no heap allocation.
void point_jacobian(const Model& model, Data& data, FrameId frame, Eigen::Ref<Matrix3X> J);
Eigen::Vector3d point_velocity(const Model& model, Data& data, FrameId frame);  // ṗ, m/s, world
Eigen::Vector3d point_drift(const Model& model, Data& data, FrameId frame);     // J̇v, m/s², world
// World positions of the joint centers (anchors) of all actuated joints, 3×nj. For the posture measure.
void joint_positions(const Model& model, const Data& data, Eigen::Ref<Matrix3X> out);

// Split of the equations of motion M v̇ + h = Sᵀτ + J_cᵀ f into floating-base rows (first 6) and joint rows.
inline auto base_rows(const Eigen::MatrixXd& M) { return M.topRows(6); }
inline auto joint_rows(const Eigen::MatrixXd& M) { return M.bottomRows(M.rows() - 6); }

// Configuration space: q1 = q0 ⊕ v·dt (SE(3) × R^nj), and v = (q1 ⊖ q0)/dt. No heap allocation.
void integrate(const Model& model, const Eigen::Ref<const Eigen::VectorXd>& q0,
               const Eigen::Ref<const Eigen::VectorXd>& v, double dt, Eigen::Ref<Eigen::VectorXd> q1);
void difference(const Model& model, const Eigen::Ref<const Eigen::VectorXd>& q0,
                const Eigen::Ref<const Eigen::VectorXd>& q1, double dt, Eigen::Ref<Eigen::VectorXd> v);

// Small SO(3) helpers used by tasks and measures (radians).
Eigen::Vector3d log3(const Eigen::Matrix3d& R);  // rotation vector of R
Eigen::Matrix3d exp3(const Eigen::Vector3d& w);

}  // namespace frugal::model

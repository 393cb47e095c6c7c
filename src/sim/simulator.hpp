#pragma once
// frugal::sim — the dynamic simulation: the robot on a flat floor, every joint servoed by its
// low-level controller τ = clamp(kp (q^u − q) + kv (q̇^u − q̇) + τ_ff, ±τ_max), which reads the
// servo reference (model/servo_reference.hpp) at the start of every physics step. Owns its own
// MuJoCo model and data (never shared with the controller's). States are in frugal's convention (model.hpp).
#include <Eigen/Core>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "model/robot_description.hpp"
#include "model/servo_reference.hpp"

namespace frugal::sim {

struct Settings {
  double timestep_s = 0.001;   // physics step (1 kHz)
  double friction = 0.9;       // foot–floor sliding friction of the simulated contact
};

struct Push {                  // external force on a body, applied at its center of mass
  Eigen::Vector3d force_world_N = Eigen::Vector3d::Zero();
  double start_s = 0, duration_s = 0;
  std::string body;            // empty: the description's torso_body
};

// What the floor exerts on one foot during the last physics step: the sum of MuJoCo's contact
// forces between the floor and the foot's bodies (the description's floor-contact bodies, each
// assigned to the nearer foot frame), world frame, ground on robot.
struct FootWrench {
  Eigen::Vector3d force_N = Eigen::Vector3d::Zero();    // Σ f
  Eigen::Vector3d moment_Nm = Eigen::Vector3d::Zero();  // Σ p × f (+ contact torques), about the world origin
  int contacts = 0;                                     // MuJoCo contacts that carried it
  bool in_contact() const { return contacts > 0 && force_N.z() > 0; }
};
// The centre of pressure of a wrench (or of a sum of them) on the plane z = h [m]: the point about
// which the horizontal moment vanishes, x = (h F_x − M_y)/F_z, y = (h F_y + M_x)/F_z. NaN when
// F_z ≤ 0.
Eigen::Vector2d centre_of_pressure(const FootWrench& w, double h);
enum class FootSide { left = 0, right = 1 };

struct SimImpl;

class Simulator {
 public:
  explicit Simulator(const model::RobotDescription& robot, const Settings& settings = {});
  Simulator(Simulator&&) noexcept;
  ~Simulator();

  int nq() const;
  int nv() const;
  int nj() const;
  // Sets the state (frugal convention) and a servo reference that holds it (no τ_ff); time restarts at 0.
  void reset(const Eigen::Ref<const Eigen::VectorXd>& q, const Eigen::Ref<const Eigen::VectorXd>& v);
  // The nominal standing state: keyframe posture, feet flat on the floor, zero velocity.
  void reset_to_nominal();
  // The servo reference of the coming control period (a copy is kept; no heap allocation): the
  // i-th physics step from now reads it at s = i·timestep() (model::ServoReference::sample).
  // Throws std::invalid_argument for a reference of the wrong size or with NaN/Inf.
  void set_servo_reference(const model::ServoReference& reference);
  const model::ServoReference& servo_reference() const;
  void add_push(const Push& push);   // kept across reset(); pushes are scheduled in simulated time
  void step();                 // one physics step; no heap allocation
  double time() const;         // s since reset(), counted by the simulator (a MuJoCo reset does not set it back)
  double timestep() const;     // s
  const Eigen::VectorXd& q() const;   // measured configuration (nq)
  const Eigen::VectorXd& v() const;   // measured velocity (nv)
  const Eigen::VectorXd& applied_torque() const;  // last servo torques (nj), after clamping
  const Eigen::VectorXd& nominal_q() const;       // what reset_to_nominal() starts from (nq)
  // True once the base fell below the description's fall height or a body other than a foot touched the floor.
  bool fallen() const;
  // True once a step raised one of MuJoCo's warnings after which the state is no longer physics
  // (mjData.warning, read after every step): a NaN, Inf or huge value in qpos, qvel, qacc or ctrl
  // (MuJoCo then silently resets the state to the model's qpos0 and its clock to 0), or a full
  // contact or constraint buffer (contacts were dropped). Cleared by reset().
  bool diverged() const;
  // When diverged(): the simulated time at the end of the step that raised it [s], on this
  // simulator's own clock (time(), which a MuJoCo reset does not set back), and MuJoCo's warning,
  // e.g. "Nan, Inf or huge value in QACC at DOF 2". Otherwise −1 and "".
  double divergence_time() const;
  std::string divergence() const;
  // World positions of the sole-corner sites, in description order (left 4, right 4).
  std::vector<Eigen::Vector3d> contact_points() const;
  // The floor's wrench on a foot over the last physics step (zero before the first one). No heap
  // allocation.
  FootWrench foot_wrench(FootSide foot) const;
  // World position of a body's center of mass, where a Push on it acts (empty: the torso_body) [m].
  // Throws std::invalid_argument for an unknown body.
  Eigen::Vector3d body_com(const std::string& body = "") const;
  const SimImpl& impl() const { return *impl_; }
  SimImpl& impl() { return *impl_; }   // MuJoCo objects, for src/sim, its tests and benchmarks

 private:
  std::unique_ptr<SimImpl> impl_;
};

// Headless snapshot (EGL surfaceless, Mesa) of the robot at configuration q (frugal convention),
// with an optional polyline in world coordinates (m) drawn over it, written to a PNG.
struct RenderOptions {
  int width = 960, height = 720;
  double azimuth_deg = 150, elevation_deg = -15, distance_m = 3.0;
  Eigen::Vector3d lookat = Eigen::Vector3d(0, 0, 0.9);
  std::vector<Eigen::Vector3d> polyline;   // e.g. the square the hand should track
  std::vector<Eigen::Vector3d> trace;      // e.g. the hand's measured path
};
// Throws std::runtime_error with a clear message when EGL or the file fails.
void render_png(const model::RobotDescription& robot, const Eigen::Ref<const Eigen::VectorXd>& q,
                const RenderOptions& options, const std::string& png_path);
// The frames of several configurations (e.g. a step) side by side in one PNG, left to right, each
// options.width × options.height with the same camera and overlays.
void render_png_sequence(const model::RobotDescription& robot, const std::vector<Eigen::VectorXd>& qs,
                         const RenderOptions& options, const std::string& png_path);

}  // namespace frugal::sim

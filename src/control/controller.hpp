#pragma once
// frugal::control — the whole-body QP controller of the paper's section II. It orchestrates lists
// of tasks and constraints, each a value type in its own file that owns its rows, its slot in the
// QP, its gains, weights and targets, in two parts: the matrix part (rows, recomputed only when G
// and C are refreshed, every update_ratio-th period) and the vector part (targets and bounds,
// every period, consistent with the possibly frozen rows):
//   tasks (objective ½‖R x − s‖²_W plus diagonal terms):
//     frame tasks (tasks/frame_task: the hand, more from the configuration), the CoM
//     (tasks/com_task), the posture (tasks/posture_task), the contact forces
//     (tasks/force_regularization);
//   constraints: the floating-base equations of motion (constraints/floating_base_dynamics), per
//     contact its acceleration rows and friction pyramids (constraints/contact_acceleration,
//     constraints/friction_pyramids; contacts in contact.hpp), the joint acceleration limits with
//     velocity dampers (constraints/joint_acceleration_limits), the torque limits
//     (constraints/torque_limits).
// Then the double integration of v̇ into the servo reference of the coming period
// (servo_integrator.hpp, model/servo_reference.hpp). Knows nothing of the simulator.
#include <Eigen/Core>
#include <memory>
#include <vector>

#include "control/constraints/contact_acceleration.hpp"
#include "control/constraints/floating_base_dynamics.hpp"
#include "control/constraints/friction_pyramids.hpp"
#include "control/constraints/joint_acceleration_limits.hpp"
#include "control/constraints/mimic_coupling.hpp"
#include "control/constraints/torque_limits.hpp"
#include "control/contact.hpp"
#include "control/controller_config.hpp"
#include "control/joint_coordinates.hpp"
#include "control/layout.hpp"
#include "control/tasks/com_task.hpp"
#include "control/tasks/force_regularization.hpp"
#include "control/tasks/frame_task.hpp"
#include "control/tasks/posture_task.hpp"
#include "model/model.hpp"
#include "model/servo_reference.hpp"
#include "qp/solver.hpp"

namespace frugal::control {

// Where one period went, stage by stage [µs, steady clock], when WholeBodyController::
// set_stage_timing(true) asked for it (all zero otherwise). The stages follow step()'s order; their
// sum is controller_us less the clock reads between them.
struct StageTimes {
  double refresh_check = 0;  // the state check and whether G and C are refreshed
  double model_terms = 0;    // model::compute_terms (kinematics, h; M only when refreshed)
  double matrices = 0;       // refreshed periods only: R, W, G, the Jacobians, C
  double task_targets = 0;   // the tasks' targets s (frame tasks, CoM, posture, forces)
  double objective = 0;      // a = −RᵀW s − w_diag ∘ s_diag
  double bounds = 0;         // l, u, xl, xu of every constraint
  double solve = 0;          // the factorization when refreshed, and the solve (= qp_solve_us)
  double result = 0;         // x, the warm set (or the fallback), noise, v̇ in the model's coordinates
  double torque = 0;         // the feed-forward torque from the torque rows
  double servo = 0;          // the double integration into the servo reference
};

struct StepOutput {
  model::ServoReference servo;  // what the joint servos follow over the coming period
  Eigen::VectorXd qdd;          // the model's nv: the (possibly noisy) v̇ that was integrated
  qp::Status status = qp::Status::Optimal;
  bool qp_failed = false;       // status != Optimal and not capped: the fallback was used (docs/controller.md)
  // The iteration cap (ControllerConfig::iteration_cap) stopped the solve: its iterate was used, not
  // the fallback (status MaxIterations, x finite). Never counted as a failure.
  bool qp_capped = false;
  bool refactorized = false;    // this period refreshed G, C and the factorization
  int qp_iterations = 0;
  double qp_solve_us = 0;       // time inside the solver: factorization (when refreshed) + solve
  double controller_us = 0;     // the whole period: model terms, assembly, solve, integration
  Eigen::VectorXd x;            // the QP solution actually used, [v̇ (the QP's coordinates); f_c] (noisy; the fallback after a failure)
  int qp_failures = 0;          // failed periods since reset()
  int qp_capped_count = 0;      // capped periods since reset()
  long refreshes = 0;           // periods that refreshed G and C since reset()
  long period = 0;              // control period index since reset()
  StageTimes stages;            // set_stage_timing(true) only
};

struct ControllerImpl;

class WholeBodyController {
 public:
  // Builds the configuration's tasks and constraints on the robot, with one contact per spec (by
  // default the description's feet with their points; any number of contacts and points works).
  // Throws std::invalid_argument listing every problem of the configuration at once
  // (config_problems).
  WholeBodyController(const model::Model& model, const ControllerConfig& config);
  WholeBodyController(const model::Model& model, const ControllerConfig& config, std::vector<ContactSpec> contacts);
  WholeBodyController(WholeBodyController&&) noexcept;
  ~WholeBodyController();

  // Starts from a measured state: every frame task, the CoM and every contact hold where they are
  // (targets at rest), all contacts active, the integrator anchored to the state.
  void reset(const Eigen::Ref<const Eigen::VectorXd>& q, const Eigen::Ref<const Eigen::VectorXd>& v);
  // One control period from the measured state, with the targets set since. No heap allocation.
  const StepOutput& step(const Eigen::Ref<const Eigen::VectorXd>& q, const Eigen::Ref<const Eigen::VectorXd>& v);

  // Targets and contact activity: vectors only, they take effect at the next step whether or not
  // G and C are refreshed. Throw std::invalid_argument for an index out of range or NaN/Inf.
  int frame_task_count() const;
  const FrameTask& frame_task(int i) const;  // 0: config.hand; 1 + i: config.frame_tasks[i]
  void set_frame_target(int task, const FrameReference& target);
  const ComTask& com_task() const;
  void set_com_target(const PointReference& target);
  const PostureTask& posture_task() const;
  int contact_count() const;
  const Contact& contact(int k) const;
  void set_contact_active(int k, bool active);
  // Makes the next step refresh G, C and the factorization whatever the update ratio says (e.g. at a
  // contact switch, if the frozen matrices should not outlive it).
  void request_refresh();
  // Times every stage of step() into StepOutput::stages (a few clock reads more per period); off by
  // default.
  void set_stage_timing(bool on);
  const ContactAcceleration& contact_acceleration(int k) const;
  void set_contact_target(int k, const FrameReference& target);  // the pose its acceleration rows hold
  const FrictionPyramids& friction_pyramids(int k) const;
  const ForceRegularization& force_regularization() const;
  const FloatingBaseDynamics& dynamics() const;
  const MimicCoupling& mimic_coupling() const;
  const JointCoordinates& coordinates() const;
  const JointAccelerationLimits& joint_limits() const;
  const TorqueLimits& torque_limits() const;
  const ControllerConfig& config() const;

  // The QP of the last period in canonical form (for recording, KKT checks and tests).
  const Eigen::MatrixXd& G() const;
  const Eigen::VectorXd& a() const;
  const Eigen::MatrixXd& C() const;
  const Eigen::VectorXd& l() const;
  const Eigen::VectorXd& u() const;
  const Eigen::VectorXd& xl() const;
  const Eigen::VectorXd& xu() const;
  const qp::Solver& solver() const;
  const Layout& layout() const;
  // The objective's terms: dense rows R (dense_rows × nv: the frame tasks', then the CoM's; frozen
  // with C between refreshes), their targets s from the current state and weights W (frozen); the
  // diagonal terms over x (n: the posture on the joint v̇, the force regularization on f_c, zero
  // elsewhere), targets and weights. G = RᵀWR + diag(w_diag), a = −RᵀW s − w_diag ∘ s_diag.
  const Eigen::MatrixXd& dense_task_rows() const;
  const Eigen::VectorXd& dense_task_targets() const;
  const Eigen::VectorXd& dense_task_weights() const;
  const Eigen::VectorXd& diagonal_task_targets() const;
  const Eigen::VectorXd& diagonal_task_weights() const;

 private:
  std::unique_ptr<ControllerImpl> impl_;
};

}  // namespace frugal::control

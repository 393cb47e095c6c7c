#pragma once
// The whole-body controller's configuration, grouped as the QP is: one group per task and
// constraint (its gains, weights and limits sit in the type's own file), then the update ratio,
// the solver, the noise of Fig. 2b and the servo reference. The JSON --config schema follows the
// same grouping (docs/controller.md).
#include <cstdint>
#include <vector>

#include "control/config_problem.hpp"
#include "control/constraints/contact_acceleration.hpp"
#include "control/constraints/friction_pyramids.hpp"
#include "control/constraints/joint_acceleration_limits.hpp"
#include "control/constraints/torque_limits.hpp"
#include "control/joint_coordinates.hpp"
#include "control/servo_integrator.hpp"
#include "control/tasks/com_task.hpp"
#include "control/tasks/force_regularization.hpp"
#include "control/tasks/frame_task.hpp"
#include "control/tasks/posture_task.hpp"
#include "model/model.hpp"
#include "qp/solver.hpp"

namespace frugal::control {

// Levers of inexactness beyond the update ratio (docs/levers.md); each one's default is today's
// exact controller.
// What the model computes in a period that does not refresh G and C: everything (every_period), or
// everything but the mass matrix M (at_refresh: M enters only G and C, which are frozen then, so
// the QP is the same; a refresh computes it).
enum class ModelTerms { EveryPeriod, AtRefresh };
const char* to_string(ModelTerms terms);  // "every_period", "at_refresh"
// When G and C are refreshed: every update_ratio-th period (period), or when the state has moved
// by more than refresh_threshold in the mass-matrix metric since the last refresh or a contact
// has switched (state; update_ratio then bounds the periods between two refreshes).
enum class RefreshTrigger { Period, State };
const char* to_string(RefreshTrigger trigger);  // "period", "state"

struct ControllerConfig {
  double control_frequency_hz = 200;
  // Tasks. The hand is the scenario's tracked frame (frame task 0); frame_tasks are further ones
  // (frame tasks 1, 2, …: a second hand, a swing foot, …), each with its own frame, gain and weights.
  FrameTaskConfig hand;
  std::vector<FrameTaskConfig> frame_tasks;
  ComTaskConfig com;
  PostureTaskConfig posture;
  ForceRegularizationConfig force_regularization;
  // Constraints (the floating-base dynamics have no parameter).
  ContactAccelerationConfig contact_acceleration;
  FrictionConfig friction;
  JointLimitsConfig joint_limits;
  TorqueLimitsConfig torque_limits;
  // Mimic joints (followers of a driver): eliminated from the QP's coordinates, or kept as variables
  // with one equality row each (joint_coordinates.hpp; the measured choice in docs/controller.md).
  // Nothing changes for a robot without them.
  MimicMethod mimic_joints = MimicMethod::Eliminate;
  // Update ratio r: G and C (and their factorization) refreshed every r-th control period; the
  // vectors every period.
  int update_ratio = 1;
  bool warm_start = false;  // warm start the QP from the previous period's active set
  ModelTerms model_terms = ModelTerms::EveryPeriod;
  // The bias forces h recomputed every bias_update_ratio-th period and at every refresh, held in
  // between (the dynamics' and torque limits' bounds then use an h that is up to that old).
  int bias_update_ratio = 1;
  // Iteration cap: 0 off (qp.max_iterations alone, reaching it is a QP failure); k ≥ 1: each solve
  // stops after k active-set changes beyond the period's equality rows and its iterate is used
  // (StepOutput::qp_capped), which satisfies the equalities and the active inequalities.
  int iteration_cap = 0;
  RefreshTrigger refresh_trigger = RefreshTrigger::Period;
  // The state trigger's threshold on sqrt(Δᵀ M Δ), Δ the base orientation's and joints' change
  // since the last refresh [rad], M the joint-space inertia at that refresh: [√kg·m].
  double refresh_threshold = 0.05;
  qp::Settings qp;          // solver settings (iteration cap, tolerances), validated by the solver
  // Uniform noise U(−I, +I) added to every component of the QP solution (paper Fig. 2b).
  double noise = 0;
  std::uint64_t seed = 0;
  ServoConfig servo;
};

// The solver's settings as a configuration may set them (controller.qp.*): an iteration cap of at
// least 1 and tolerances in (0, 1).
void check(const qp::Settings& settings, ConfigChecker checker);

// Every problem of the configuration's ranges, each with its field's JSON path (e.g. "hand.gain",
// "frame_tasks[0].frame") and a message giving the valid range and the value found. Empty: valid.
std::vector<ConfigProblem> config_problems(const ControllerConfig& config);
// The same, plus what only the robot can tell: frames and joint groups that it does not have.
std::vector<ConfigProblem> config_problems(const ControllerConfig& config, const model::Model& model);

}  // namespace frugal::control

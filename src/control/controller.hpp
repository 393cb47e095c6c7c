#pragma once
// frugal::control — the whole-body QP controller of the paper's section II:
// x = [v̇ (nv); f_c (3·8)], tasks with critically damped PD targets ë* = −k e − 2√k ė, the
// floating-base equations of motion, feet held by acceleration equalities, friction pyramids,
// joint acceleration limits with velocity dampers, torque limits; then the double integration
// of v̇ into the servo references (q^u, q̇^u). Knows nothing of the simulator.
#include <Eigen/Core>
#include <cstdint>

#include "control/layout.hpp"
#include "model/model.hpp"
#include "qp/solver.hpp"

namespace frugal::control {

struct ControllerConfig {
  double control_frequency_hz = 200;
  // Left hand (pose task); gain per Table III, weights per Table II.
  double hand_gain = 18000;              // k [1/s²]
  double hand_position_weight = 2000;
  double hand_orientation_weight = 5000;
  // CoM held at its initial point above the support polygon.
  double com_gain = 100;
  double com_weight_xy = 1000;
  double com_weight_z = 200;
  // Posture toward the nominal configuration.
  double posture_gain = 50;
  double posture_weight_left_arm = 1;
  double posture_weight_other = 5000;
  // Contact-force regularization toward weight sharing.
  double force_weight = 0.01;
  // Feet acceleration equalities: PD on the foot pose error.
  double foot_gain = 100;
  double friction_coefficient = 0.7;
  // The torque rows use torque_limit_scale × the model's torque limits (< 1 keeps a margin below the
  // servos' clamp).
  double torque_limit_scale = 1.0;
  // Velocity damper for joint limits (Vaillant et al.): influence distance [rad] and safety margin [rad].
  double damper_influence_rad = 0.1;
  double damper_security_rad = 0.01;
  double damper_xi = 1.0;
  // Update ratio r: G and C (and their factorization) refreshed every r-th control period.
  int update_ratio = 1;
  bool warm_start = false;               // warm start the QP from the previous period's active set
  qp::Settings qp;                       // solver settings (iteration cap, tolerances)
  // Uniform noise U(−I, +I) added to every component of the QP solution (paper Fig. 2b).
  double noise = 0;
  std::uint64_t seed = 0;
  // Also output τ from equation (12) for the servos. On by default: with the humanoid's servo gains the
  // reference case does not stand without it (docs/controller.md).
  bool feedforward_torque = true;
  // Where the double integration of v̇ into (q^u, q̇^u) starts each period (docs/controller.md):
  //   Reference: from the previous references (integral action against servo sag under gravity);
  //   Measured:  from the measured joint state.
  enum class Anchor { Reference, Measured };
  Anchor integration_anchor = Anchor::Measured;
  // The references sent for the coming period are the integrated state at t + reference_lead·dt
  // (1: the end of the period; 0.5: its middle, where the servo's PD error averages to zero over
  // the period when the robot follows v̇). The integrator itself always advances by a full period.
  double reference_lead = 0.5;
  // How the servos see the references between two control periods (docs/controller.md):
  //   Held:      (q^u, q̇^u) at t + reference_lead·dt, held for the whole period (zero-order hold);
  //   ServoRate: the double integration itself, q^u(s) = q0 + q̇0 s + ½v̇ s², q̇^u(s) = q̇0 + v̇ s, read
  //              by the servo loop at every physics step through servo_references(s). The servo's PD
  //              error then stays zero while the robot follows v̇, so no lead is needed and nothing
  //              scales with the period; it costs a polynomial per joint per servo tick, no QP.
  enum class ReferenceSampling { Held, ServoRate };
  ReferenceSampling reference_sampling = ReferenceSampling::ServoRate;
};

// Desired left-hand motion at one instant (world frame).
struct HandReference {
  model::Pose pose;
  model::Vector6 velocity = model::Vector6::Zero();      // [ṗ (m/s); ω (rad/s)]
  model::Vector6 acceleration = model::Vector6::Zero();  // [p̈; ω̇]
};

struct StepOutput {
  // Servo references for the nj joints [rad], [rad/s]: with ReferenceSampling::Held the ones to hold
  // for the period; with ServoRate those at the period's start (servo_references(0)).
  Eigen::VectorXd q_ref;
  Eigen::VectorXd v_ref;
  Eigen::VectorXd tau_ff;      // feed-forward torques [N·m] (zeros unless feedforward_torque)
  Eigen::VectorXd qdd;         // the (possibly noisy) v̇ that was integrated
  qp::Status status = qp::Status::Optimal;
  bool qp_failed = false;      // status != Optimal: the previous good v̇ was reused, damped (see README)
  bool refactorized = false;   // this period refreshed G, C and the factorization
  int qp_iterations = 0;
  double qp_solve_us = 0;      // time inside the solver: factorization (when refreshed) + solve
  double controller_us = 0;    // the whole period: model terms, assembly, solve, integration
  Eigen::VectorXd x;           // the QP solution actually used, [v̇; f_c] (noisy; the fallback after a failure)
  int qp_failures = 0;         // failed periods since reset()
  long period = 0;             // control period index since reset()
};

struct ControllerImpl;

class WholeBodyController {
 public:
  WholeBodyController(const model::Model& model, const ControllerConfig& config);
  WholeBodyController(WholeBodyController&&) noexcept;
  ~WholeBodyController();
  // Starts from a measured state: feet and CoM targets are taken from it, the integrator is anchored to it.
  void reset(const Eigen::Ref<const Eigen::VectorXd>& q, const Eigen::Ref<const Eigen::VectorXd>& v);
  // One control period at time t [s] from the measured state. No heap allocation.
  const StepOutput& step(double t, const Eigen::Ref<const Eigen::VectorXd>& q,
                         const Eigen::Ref<const Eigen::VectorXd>& v, const HandReference& hand);
  // The servo references s seconds into the current period (0 ≤ s ≤ dt, after step()): the held ones
  // (StepOutput::q_ref, v_ref) with ReferenceSampling::Held, the integrated polynomial with ServoRate.
  // Before the first step: the state at reset(). Writes nj values each; no heap allocation.
  void servo_references(double s, Eigen::Ref<Eigen::VectorXd> q_ref, Eigen::Ref<Eigen::VectorXd> v_ref) const;
  const ControllerConfig& config() const;
  model::Pose hand_pose_at_reset() const;
  Eigen::Vector3d com_target() const;    // m, world
  // The QP of the last period in canonical form (for recording, KKT checks and tests).
  const Eigen::MatrixXd& G() const;
  const Eigen::VectorXd& a() const;
  const Eigen::MatrixXd& C() const;
  const Eigen::VectorXd& l() const;
  const Eigen::VectorXd& u() const;
  const Eigen::VectorXd& xl() const;
  const Eigen::VectorXd& xu() const;
  const qp::Solver& solver() const;
  const Layout& layout() const;          // where v̇, f_c and each constraint block sit in x and C
  // The objective's terms (for tests and inspection): dense rows R_d (9×nv: left hand [p̈; ω̇], CoM),
  // frozen with C between refreshes; their targets s_d from the current state and weights W_d;
  // the posture's per-joint targets s_j (rad/s²) and weights. G = R_dᵀW_dR_d + diag(posture; force).
  const Eigen::MatrixXd& dense_task_rows() const;
  const Eigen::VectorXd& dense_task_targets() const;
  const Eigen::VectorXd& dense_task_weights() const;
  const Eigen::VectorXd& posture_targets() const;
  const Eigen::VectorXd& posture_weights() const;

 private:
  std::unique_ptr<ControllerImpl> impl_;
};

}  // namespace frugal::control

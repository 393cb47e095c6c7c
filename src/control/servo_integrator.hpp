#pragma once
// The double integration of the QP's joint accelerations into the servo reference of the coming
// period (model/servo_reference.hpp): q^u(s) = q0 + q̇0 s + ½ q̈ s², q̇^u(s) = q̇0 + q̈ s, where
// (q0, q̇0) — the anchor — is the measured joint state or the previous period's reference at its end.
// Why these choices (feed-forward torque on, measured anchor, servo-rate sampling): docs/controller.md.
#include "control/config_problem.hpp"
#include "model/model.hpp"
#include "model/servo_reference.hpp"

namespace frugal::control {

struct ServoConfig {
  // Send τ from equation (12) with the references. On by default: with the humanoid's servo gains
  // the reference case does not stand without it.
  bool feedforward_torque = true;
  // Where each period's polynomial starts:
  //   Reference: the previous period's reference at its end (integral action against servo sag);
  //   Measured:  the measured joint state (the QP already closes the loop on it, and the noise of
  //              Fig. 2b is not integrated into a random walk of the references).
  enum class Anchor { Reference, Measured };
  Anchor integration_anchor = Anchor::Measured;
  // How the servos read the reference between two control periods:
  //   ServoRate: the polynomial at every servo tick (the PD error stays zero while the robot follows q̈);
  //   Held:      the polynomial at s = reference_lead·dt for the whole period.
  model::ServoReference::Sampling reference_sampling = model::ServoReference::Sampling::ServoRate;
  double reference_lead = 0.5;  // Held only: 0 the period's start, 1 its end
};

// Ranges: reference_lead in [0, 1].
void check(const ServoConfig& config, ConfigChecker checker);

class ServoIntegrator {
 public:
  ServoIntegrator(const model::Model& model, const ServoConfig& config, double dt);

  const ServoConfig& config() const { return config_; }
  // Anchors to the joint state of (q, v); out becomes the reference that holds it (q̈ = 0, τ_ff = 0).
  void reset(const Eigen::Ref<const Eigen::VectorXd>& q, const Eigen::Ref<const Eigen::VectorXd>& v,
             model::ServoReference& out);
  // q̇0 of joint j for the coming period (what a fallback must bring to rest).
  double start_velocity(int j, const Eigen::Ref<const Eigen::VectorXd>& v) const;
  // The coming period's q0, q̇0, q̈ (joint_qdd: nj), period and sampling into out; τ_ff is left as it
  // is. No heap allocation.
  void integrate(const Eigen::Ref<const Eigen::VectorXd>& q, const Eigen::Ref<const Eigen::VectorXd>& v,
                 const Eigen::Ref<const Eigen::VectorXd>& joint_qdd, model::ServoReference& out);

 private:
  const model::Model& model_;
  ServoConfig config_;
  double dt_;
  Eigen::VectorXd q_end_, v_end_;  // the last reference at its period's end (Reference anchoring)
};

}  // namespace frugal::control

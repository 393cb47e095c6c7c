#include "control/servo_integrator.hpp"

namespace frugal::control {

void check(const ServoConfig& c, ConfigChecker checker) {
  checker.in_range("reference_lead", c.reference_lead, 0.0, 1.0, "(fraction of the period)");
}

ServoIntegrator::ServoIntegrator(const model::Model& model, const ServoConfig& config, double dt)
    : model_(model), config_(config), dt_(dt), q_end_(Eigen::VectorXd::Zero(model.nj())), v_end_(q_end_) {}

void ServoIntegrator::reset(const Eigen::Ref<const Eigen::VectorXd>& q, const Eigen::Ref<const Eigen::VectorXd>& v,
                            model::ServoReference& out) {
  const auto& joints = model_.joints();
  for (int j = 0; j < model_.nj(); ++j) {
    q_end_[j] = q[joints[j].q_index];
    v_end_[j] = v[joints[j].v_index];
  }
  out = model::ServoReference::hold(q_end_, v_end_, Eigen::VectorXd::Zero(model_.nj()));
}

double ServoIntegrator::start_velocity(int j, const Eigen::Ref<const Eigen::VectorXd>& v) const {
  return config_.integration_anchor == ServoConfig::Anchor::Reference ? v_end_[j] : v[model_.joints()[j].v_index];
}

void ServoIntegrator::integrate(const Eigen::Ref<const Eigen::VectorXd>& q, const Eigen::Ref<const Eigen::VectorXd>& v,
                                const Eigen::Ref<const Eigen::VectorXd>& joint_qdd, model::ServoReference& out) {
  const auto& joints = model_.joints();
  const double dt = dt_;
  for (int j = 0; j < model_.nj(); ++j) {
    const double qdd = joint_qdd[j];
    double q0 = q_end_[j], v0 = v_end_[j];
    if (config_.integration_anchor == ServoConfig::Anchor::Measured) {
      q0 = q[joints[j].q_index];
      v0 = v[joints[j].v_index];
    }
    // Exact for q̈ constant over the period.
    q_end_[j] = q0 + v0 * dt + 0.5 * qdd * dt * dt;
    v_end_[j] = v0 + qdd * dt;
    out.q0[j] = q0;
    out.v0[j] = v0;
    out.qdd[j] = qdd;
  }
  out.period_s = dt;
  out.sampling = config_.reference_sampling;
  out.hold_s = config_.reference_sampling == model::ServoReference::Sampling::Held ? config_.reference_lead * dt : 0.0;
}

}  // namespace frugal::control

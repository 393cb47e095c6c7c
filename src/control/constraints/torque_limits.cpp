#include "control/constraints/torque_limits.hpp"

#include <limits>

#include "control/constraints/joint_acceleration_limits.hpp"

namespace frugal::control {

void check(const TorqueLimitsConfig& c, ConfigChecker checker) { checker.in_range("scale", c.scale, 0, 10, "(times the model's limits)", ConfigChecker::End::Open); }

TorqueLimits::TorqueLimits(const model::Model& model, const JointCoordinates& coordinates, const TorqueLimitsConfig& config,
                           double limit_rest_rad)
    : model_(&model), config_(config), limit_rest_rad_(limit_rest_rad), joints_(coordinates.torque_joints()) {
  const int rows = static_cast<int>(joints_.size());
  limit_.resize(rows);
  passive_.resize(joints_.size());
  for (int i = 0; i < rows; ++i) {
    const model::Joint& joint = model.joints()[joints_[i]];
    passive_[i] = joint.kind == model::JointKind::passive;
    limit_[i] = passive_[i] ? 0.0 : config.scale * joint.torque_limit;
  }
}

void TorqueLimits::update_rows(const Eigen::Ref<const Eigen::MatrixXd>& M, const std::vector<Contact>& contacts,
                               Eigen::Ref<Eigen::MatrixXd> rows) const {
  const auto n = limit_.size();
  rows.leftCols(M.cols()) = M.bottomRows(n);
  for (const Contact& c : contacts)
    rows.middleCols(c.forces().offset, c.forces().size) = -c.force_jacobian_transpose().bottomRows(n);
}

void TorqueLimits::update_bounds(const Eigen::Ref<const Eigen::VectorXd>& h, const Eigen::Ref<const Eigen::VectorXd>& q,
                                 Eigen::Ref<Eigen::VectorXd> lower, Eigen::Ref<Eigen::VectorXd> upper) const {
  const auto n = limit_.size();
  lower = -limit_ - h.tail(n);
  upper = limit_ - h.tail(n);
  constexpr double inf = std::numeric_limits<double>::infinity();
  for (Eigen::Index i = 0; i < n; ++i) {
    if (!passive_[static_cast<std::size_t>(i)]) continue;
    const model::Joint& joint = model_->joints()[joints_[static_cast<std::size_t>(i)]];
    const LimitRest rest = limit_rest(joint, q[joint.q_index], limit_rest_rad_);
    if (rest.upper) lower[i] = -inf;  // the upper limit pushes down: τ ≤ 0
    if (rest.lower) upper[i] = inf;   // the lower limit pushes up: τ ≥ 0
  }
}

void TorqueLimits::joint_torques(const Eigen::Ref<const Eigen::MatrixXd>& rows, const Eigen::VectorXd& x,
                                 const Eigen::Ref<const Eigen::VectorXd>& h, Eigen::Ref<Eigen::VectorXd> tau) const {
  tau.noalias() = rows * x;
  tau += h.tail(limit_.size());
}

}  // namespace frugal::control

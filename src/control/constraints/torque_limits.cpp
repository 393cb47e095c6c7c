#include "control/constraints/torque_limits.hpp"

namespace frugal::control {

void check(const TorqueLimitsConfig& c, ConfigChecker checker) { checker.positive("scale", c.scale, ""); }

TorqueLimits::TorqueLimits(const model::Model& model, const TorqueLimitsConfig& config) : config_(config) {
  limit_.resize(model.nj());
  for (int j = 0; j < model.nj(); ++j) limit_[j] = config.scale * model.joints()[j].torque_limit;
}

void TorqueLimits::update_rows(const model::Data& data, const std::vector<Contact>& contacts,
                               Eigen::Ref<Eigen::MatrixXd> rows) const {
  const auto nj = limit_.size(), nv = data.M.cols();
  rows.leftCols(nv) = data.M.bottomRows(nj);
  for (const Contact& c : contacts)
    rows.middleCols(c.forces().offset, c.forces().size) = -c.force_jacobian_transpose().bottomRows(nj);
}

void TorqueLimits::update_bounds(const model::Data& data, Eigen::Ref<Eigen::VectorXd> lower,
                                 Eigen::Ref<Eigen::VectorXd> upper) const {
  const auto nj = limit_.size();
  lower = -limit_ - data.h.tail(nj);
  upper = limit_ - data.h.tail(nj);
}

void TorqueLimits::joint_torques(const Eigen::Ref<const Eigen::MatrixXd>& rows, const Eigen::VectorXd& x,
                                 const model::Data& data, Eigen::Ref<Eigen::VectorXd> tau) const {
  tau.noalias() = rows * x;
  tau += data.h.tail(limit_.size());
}

}  // namespace frugal::control

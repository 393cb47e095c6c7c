#include "control/constraints/mimic_coupling.hpp"

namespace frugal::control {

MimicCoupling::MimicCoupling(const JointCoordinates& coordinates) {
  if (coordinates.method() == MimicMethod::Constrain) rows_of_ = coordinates.followers();
}

void MimicCoupling::update_rows(Eigen::Ref<Eigen::MatrixXd> rows) const {
  rows.setZero();
  for (int i = 0; i < row_count(); ++i) {
    const JointCoordinates::Follower& f = rows_of_[static_cast<std::size_t>(i)];
    rows(i, f.variable) = 1;
    rows(i, f.driver_variable) = -f.multiplier;
  }
}

void MimicCoupling::update_bounds(Eigen::Ref<Eigen::VectorXd> lower, Eigen::Ref<Eigen::VectorXd> upper) const {
  lower.setZero();
  upper.setZero();
}

}  // namespace frugal::control

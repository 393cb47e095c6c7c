#include "control/constraints/floating_base_dynamics.hpp"

namespace frugal::control {

void FloatingBaseDynamics::update_rows(const model::Data& data, const std::vector<Contact>& contacts,
                                       Eigen::Ref<model::Matrix6X> rows) const {
  const auto nv = data.M.cols();
  rows.leftCols(nv) = data.M.topRows<kRows>();
  for (const Contact& c : contacts)
    rows.middleCols(c.forces().offset, c.forces().size) = -c.force_jacobian_transpose().topRows<kRows>();
}

void FloatingBaseDynamics::update_bounds(const model::Data& data, Eigen::Ref<Eigen::VectorXd> lower,
                                         Eigen::Ref<Eigen::VectorXd> upper) const {
  lower = -data.h.head<kRows>();
  upper = -data.h.head<kRows>();
}

}  // namespace frugal::control

#include "control/constraints/floating_base_dynamics.hpp"

namespace frugal::control {

void FloatingBaseDynamics::update_rows(const Eigen::Ref<const Eigen::MatrixXd>& M, const std::vector<Contact>& contacts,
                                       Eigen::Ref<model::Matrix6X> rows) const {
  rows.leftCols(M.cols()) = M.topRows<kRows>();
  for (const Contact& c : contacts)
    rows.middleCols(c.forces().offset, c.forces().size) = -c.force_jacobian_transpose().topRows<kRows>();
}

void FloatingBaseDynamics::update_bounds(const Eigen::Ref<const Eigen::VectorXd>& h, Eigen::Ref<Eigen::VectorXd> lower,
                                         Eigen::Ref<Eigen::VectorXd> upper) const {
  lower = -h.head<kRows>();
  upper = -h.head<kRows>();
}

}  // namespace frugal::control

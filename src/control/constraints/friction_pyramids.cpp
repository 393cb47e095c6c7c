#include "control/constraints/friction_pyramids.hpp"

#include <limits>

namespace frugal::control {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();

// Each facet is one-sided: the "≤ 0" rows have no lower bound, the "≥ 0" ones no upper bound.
void facet_bounds(Eigen::Ref<Eigen::Vector4d> lower, Eigen::Ref<Eigen::Vector4d> upper) {
  lower << -kInf, 0, -kInf, 0;
  upper << 0, kInf, 0, kInf;
}
}  // namespace

void check(const FrictionConfig& c, ConfigChecker checker) { checker.in_range("coefficient", c.coefficient, 0, 10, "", ConfigChecker::End::Open); }

void friction_pyramid_rows(double mu, Eigen::Ref<Eigen::Matrix<double, 4, 3>> rows, Eigen::Ref<Eigen::Vector4d> lower,
                           Eigen::Ref<Eigen::Vector4d> upper) {
  rows << 1, 0, -mu,  //
      1, 0, mu,       //
      0, 1, -mu,      //
      0, 1, mu;
  facet_bounds(lower, upper);
}

void FrictionPyramids::update_rows(const Contact& contact, Eigen::Ref<Eigen::MatrixXd> rows) const {
  Eigen::Vector4d lo, hi;
  for (int i = 0; i < contact.point_count(); ++i)
    friction_pyramid_rows(config_.coefficient,
                          rows.block<kRowsPerPoint, 3>(kRowsPerPoint * i, contact.forces().offset + Layout::kForceDim * i), lo,
                          hi);
}

void FrictionPyramids::update_bounds(const Contact& contact, Eigen::Ref<Eigen::VectorXd> lower,
                                     Eigen::Ref<Eigen::VectorXd> upper, Eigen::Ref<Eigen::VectorXd> force_lower,
                                     Eigen::Ref<Eigen::VectorXd> force_upper) const {
  if (!contact.active()) {
    lower.setConstant(-kInf);
    upper.setConstant(kInf);
    force_lower.setZero();
    force_upper.setZero();
    return;
  }
  for (int i = 0; i < contact.point_count(); ++i) {
    facet_bounds(lower.segment<kRowsPerPoint>(kRowsPerPoint * i), upper.segment<kRowsPerPoint>(kRowsPerPoint * i));
    force_lower.segment<3>(Layout::kForceDim * i) << -kInf, -kInf, 0;  // f_z >= 0
    force_upper.segment<3>(Layout::kForceDim * i).setConstant(kInf);
  }
}

}  // namespace frugal::control

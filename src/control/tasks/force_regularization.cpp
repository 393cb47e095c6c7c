#include "control/tasks/force_regularization.hpp"

namespace frugal::control {

void check(const ForceRegularizationConfig& c, ConfigChecker checker) {
  checker.in_range("weight", c.weight, 0, kMaxWeight, "(> 0: it makes the QP strictly convex in the forces)",
                   ConfigChecker::End::Open);
}

ForceRegularization::ForceRegularization(const model::Model& model, const ForceRegularizationConfig& config)
    : config_(config), weight_force_(-model.total_mass() * model.gravity()) {}

void ForceRegularization::update_targets(const std::vector<Contact>& contacts, Eigen::Ref<Eigen::VectorXd> s) const {
  int active_points = 0;
  for (const Contact& c : contacts) active_points += c.active() ? c.point_count() : 0;
  const Eigen::Vector3d share = active_points > 0 ? Eigen::Vector3d(weight_force_ / active_points) : Eigen::Vector3d::Zero();
  for (const Contact& c : contacts) {
    const int offset = c.forces().offset - variables_.offset;
    for (int i = 0; i < c.point_count(); ++i)
      s.segment<Layout::kForceDim>(offset + Layout::kForceDim * i) = c.active() ? share : Eigen::Vector3d::Zero();
  }
}

}  // namespace frugal::control

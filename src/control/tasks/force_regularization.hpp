#pragma once
// Contact-force regularization: every contact force component toward an even share of the
// robot's weight over the active contact points,
//     f_i = −m g / p_active  (active contacts),   f_i = 0  (inactive ones; their bounds fix that anyway)
// one diagonal term per force component with weight ε: it makes the QP strictly convex in the
// forces, which the equations of motion alone leave undetermined when several points touch.
//   matrix part: the weights;  vector part: the targets from the contacts' activity.
#include <vector>

#include "control/config_problem.hpp"
#include "control/contact.hpp"
#include "control/layout.hpp"
#include "model/model.hpp"

namespace frugal::control {

struct ForceRegularizationConfig {
  double weight = 0.01;  // ε per force component (paper Table II); > 0 keeps G positive definite
};

// Ranges: weight finite and > 0.
void check(const ForceRegularizationConfig& config, ConfigChecker checker);

class ForceRegularization {
 public:
  ForceRegularization(const model::Model& model, const ForceRegularizationConfig& config);

  const ForceRegularizationConfig& config() const { return config_; }
  // Its variables: every contact force (assigned by the controller).
  Slot variables() const { return variables_; }
  void place(Slot variables) { variables_ = variables; }

  // Matrix part: the weights (one per force component).
  void update_weights(Eigen::Ref<Eigen::VectorXd> weights) const { weights.setConstant(config_.weight); }
  // Vector part: the targets (one per force component of variables()) for the contacts' activity.
  void update_targets(const std::vector<Contact>& contacts, Eigen::Ref<Eigen::VectorXd> s) const;

 private:
  ForceRegularizationConfig config_;
  Slot variables_;
  Eigen::Vector3d weight_force_;  // −m g [N]: the force the ground must carry at rest
};

}  // namespace frugal::control

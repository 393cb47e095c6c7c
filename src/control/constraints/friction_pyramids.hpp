#pragma once
// Friction pyramids: what forces a contact's points may take. Per point, with a world-vertical
// normal (flat floor), four one-sided rows of C on its force (f_x, f_y, f_z),
//     f_x − μ f_z ≤ 0,   f_x + μ f_z ≥ 0,   f_y − μ f_z ≤ 0,   f_y + μ f_z ≥ 0,
// and the bound f_z ≥ 0 (the ground pushes, never pulls). An inactive contact's forces are bounded
// to zero and its rows relaxed to (−∞, +∞): vectors only, the rows of C stay.
//   matrix part: the 4×3 blocks (constant for a given μ);  vector part: row and force bounds.
#include "control/config_problem.hpp"
#include "control/contact.hpp"
#include "control/layout.hpp"

namespace frugal::control {

struct FrictionConfig {
  double coefficient = 0.7;  // μ of the pyramid (inner approximation of the cone)
};

// Ranges: coefficient finite and > 0.
void check(const FrictionConfig& config, ConfigChecker checker);

// The 4×3 rows of one point's pyramid and their bounds (the rows above, in that order).
void friction_pyramid_rows(double mu, Eigen::Ref<Eigen::Matrix<double, 4, 3>> rows, Eigen::Ref<Eigen::Vector4d> lower,
                           Eigen::Ref<Eigen::Vector4d> upper);

class FrictionPyramids {
 public:
  static constexpr int kRowsPerPoint = 4;

  explicit FrictionPyramids(const FrictionConfig& config) : config_(config) {}

  const FrictionConfig& config() const { return config_; }
  static int row_count(const Contact& contact) { return kRowsPerPoint * contact.point_count(); }
  Slot rows() const { return rows_; }
  void place(Slot rows) { rows_ = rows; }

  // Matrix part: its rows of C (4p×n), on the contact's force columns.
  void update_rows(const Contact& contact, Eigen::Ref<Eigen::MatrixXd> rows) const;
  // Vector part: its row bounds (4p each) and the contact's force bounds (3p each).
  void update_bounds(const Contact& contact, Eigen::Ref<Eigen::VectorXd> lower, Eigen::Ref<Eigen::VectorXd> upper,
                     Eigen::Ref<Eigen::VectorXd> force_lower, Eigen::Ref<Eigen::VectorXd> force_upper) const;

 private:
  FrictionConfig config_;
  Slot rows_;
};

}  // namespace frugal::control

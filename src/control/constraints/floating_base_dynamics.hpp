#pragma once
// The floating base's equations of motion (the first 6 rows of M v̇ + h = Sᵀτ + J_cᵀ f_c, where the
// base is not actuated), as 6 equality rows of C:
//     M_b v̇ − J_c,bᵀ f_c = −h_b
//   matrix part: M_b (6×nv) and −J_c,bᵀ on every contact's force columns;  vector part: −h_b.
#include <vector>

#include "control/contact.hpp"
#include "control/layout.hpp"
#include "model/model.hpp"

namespace frugal::control {

class FloatingBaseDynamics {
 public:
  static constexpr int kRows = Layout::kBaseDofs;

  Slot rows() const { return rows_; }
  void place(Slot rows) { rows_ = rows; }

  // Matrix part: its rows of C (6×n).
  void update_rows(const model::Data& data, const std::vector<Contact>& contacts, Eigen::Ref<model::Matrix6X> rows) const;
  // Vector part: its bounds (6 each), l = u.
  void update_bounds(const model::Data& data, Eigen::Ref<Eigen::VectorXd> lower, Eigen::Ref<Eigen::VectorXd> upper) const;

 private:
  Slot rows_;
};

}  // namespace frugal::control

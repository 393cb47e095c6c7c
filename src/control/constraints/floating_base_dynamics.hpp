#pragma once
// The floating base's equations of motion (the first 6 rows of M v̇ + h = Sᵀτ + J_cᵀ f_c, where the
// base is not actuated), as 6 equality rows of C:
//     M_b v̇ − J_c,bᵀ f_c = −h_b
//   matrix part: M_b (6×nv) and −J_c,bᵀ on every contact's force columns;  vector part: −h_b.
// M, h and J_c are in the QP's coordinates (joint_coordinates.hpp): with mimic joints eliminated, M
// is Tᵀ M T; the base rows of Tᵀ are the model's own.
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

  // Matrix part: its rows of C (6×n), from M (rows: the base first; columns: the QP's accelerations).
  void update_rows(const Eigen::Ref<const Eigen::MatrixXd>& M, const std::vector<Contact>& contacts,
                   Eigen::Ref<model::Matrix6X> rows) const;
  // Vector part: its bounds (6 each), l = u, from h (the base first).
  void update_bounds(const Eigen::Ref<const Eigen::VectorXd>& h, Eigen::Ref<Eigen::VectorXd> lower,
                     Eigen::Ref<Eigen::VectorXd> upper) const;

 private:
  Slot rows_;
};

}  // namespace frugal::control

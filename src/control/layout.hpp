#pragma once
// The one place that owns the layout of the controller's QP (paper eq. (13), torques eliminated
// with eq. (12)). Everything else indexes x, the rows of C and the task rows through this struct.
//
//   x = [ v̇ (nv) ; f_c (24) ]      f_c: 8 sole corners × [f_x f_y f_z], world frame, the force
//                                    exerted BY the ground ON the robot (N); v̇ in frugal's v layout.
//
//   rows of C (l ≤ C x ≤ u):
//     [dynamics]  6 floating-base rows of M v̇ + h = Sᵀτ + J_cᵀ f_c      (equalities)
//     [feet]     12 rows: J_f v̇ = −k e − 2√k ė − J̇_f v, left foot then right (equalities)
//     [friction] 32 rows: per corner f_x − μf_z ≤ 0, f_x + μf_z ≥ 0, f_y − μf_z ≤ 0, f_y + μf_z ≥ 0
//     [torque]   nj rows: τ = M_l v̇ + h_l − J_c,lᵀ f_c ∈ [−τ_max, τ_max]
//   variable bounds: joint v̇ (velocity damper + velocity limits), f_z ≥ 0, the rest free.
//
//   dense task rows (R_d x = s_d, weights W_d; only the v̇ columns are non-zero):
//     [hand] 6 rows [p̈; ω̇] of the left hand (world),  [com] 3 rows.
//   The posture task (one row per joint on v̇_j) and the force regularization (one row per force
//   component) are selections, so they are kept as diagonals instead of rows of R.
#include "model/model.hpp"

namespace frugal::control {

struct Layout {
  static constexpr int kContacts = 8;          // sole corners: left foot's 4, then right foot's 4
  static constexpr int kContactsPerFoot = 4;
  static constexpr int kForceDim = 3;
  static constexpr int kFacetsPerContact = 4;  // friction pyramid facets
  static constexpr int kBaseDofs = 6;

  int nv = 0;  // generalized velocities (6 + nj)
  int nj = 0;  // actuated joints

  // --- variables ---
  constexpr int acc_offset() const { return 0; }
  constexpr int acc_size() const { return nv; }
  constexpr int joint_acc_offset() const { return kBaseDofs; }  // v̇ of joint j is x[joint_acc_offset() + j]
  constexpr int force_offset() const { return nv; }
  static constexpr int force_size() { return kContacts * kForceDim; }
  constexpr int force_index(int contact, int axis) const { return nv + kForceDim * contact + axis; }
  constexpr int n() const { return nv + force_size(); }

  // --- rows of C ---
  static constexpr int dynamics_offset() { return 0; }
  static constexpr int dynamics_size() { return kBaseDofs; }
  static constexpr int feet_offset() { return dynamics_offset() + dynamics_size(); }
  static constexpr int feet_size() { return 12; }
  static constexpr int friction_offset() { return feet_offset() + feet_size(); }
  static constexpr int friction_size() { return kContacts * kFacetsPerContact; }
  static constexpr int torque_offset() { return friction_offset() + friction_size(); }
  constexpr int torque_size() const { return nj; }
  constexpr int m() const { return torque_offset() + torque_size(); }

  // --- dense task rows ---
  static constexpr int hand_row() { return 0; }
  static constexpr int com_row() { return 6; }
  static constexpr int dense_task_rows() { return 9; }
};

inline Layout make_layout(const model::Model& model) {
  Layout layout;
  layout.nv = model.nv();
  layout.nj = model.nj();
  return layout;
}

}  // namespace frugal::control

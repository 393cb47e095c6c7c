#pragma once
// The layout of the controller's QP (paper eq. (13), torques eliminated with eq. (12)):
//
//   x = [ v̇ (nv) ; f_c ]   f_c: every contact's points in order, each [f_x f_y f_z] (world frame,
//                            the force exerted BY the ground ON the robot, N); v̇ in frugal's v layout.
//
// Nothing here is fixed in advance: each task and constraint owns a Slot (the variables or rows
// it occupies), which the controller assigns when it builds the QP from its lists
// (WholeBodyController, controller.cpp: place()). The rows of C come in this order:
//     [dynamics]             6 floating-base rows                         (equalities)
//     [contact acceleration] 6 per contact, in contact order               (equalities while active)
//     [friction]             4 per contact point, in contact order         (one-sided)
//     [torque]               nj rows
// and the dense task rows (R x = s, weighted; only v̇ columns) as: the frame tasks in list order,
// 6 each, then the CoM's 3. The posture (one term per joint v̇) and the force regularization (one
// per force component) are diagonal and add to diag(G) instead of rows of R.
namespace frugal::control {

// A contiguous range: of variables of x, rows of C, or dense task rows.
struct Slot {
  int offset = 0;
  int size = 0;
  constexpr int end() const { return offset + size; }
  friend constexpr bool operator==(const Slot&, const Slot&) = default;
};

// The sizes the controller built (see the slots of its tasks and constraints for the pieces).
struct Layout {
  static constexpr int kBaseDofs = 6;
  static constexpr int kForceDim = 3;   // f_x, f_y, f_z per contact point
  int nv = 0;                            // generalized velocities (6 + nj)
  int nj = 0;                            // actuated joints
  int n = 0;                             // variables
  int m = 0;                             // rows of C
  int dense_rows = 0;                    // rows of R (frame tasks, CoM)
  Slot accelerations;                    // v̇: [0, nv)
  Slot joint_accelerations;              // v̇ of the joints: [6, nv); joint j at offset + j
  Slot forces;                           // every contact force: [nv, n)
};

}  // namespace frugal::control

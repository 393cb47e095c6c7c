#pragma once
// A contact: a body touching the ground through a set of points (a foot through its sole corners).
// It owns the force variables of its points, whether it is active, and the two Jacobians that its
// constraints and the equations of motion share, computed at each refresh of G and C:
//   J    (6×nv) of its frame, for its acceleration rows (constraints/contact_acceleration);
//   J_cᵀ (nv×3p) = Jᵀ A, mapping its point forces to generalized forces, where A (6×3p) maps the
//        point forces to the wrench at the frame origin p_o, [Σ f_i; Σ (p_i − p_o) × f_i]. A point is
//        rigidly attached to the frame, so its point Jacobian is J_lin − [p_i − p_o]× J_ang, hence
//        Σ J_iᵀ f_i = Jᵀ A f: no point Jacobian is formed.
// Both in the QP's coordinates (joint_coordinates.hpp): J T and Tᵀ Jᵀ A with mimic joints (the
// model's own without).
//
// Activity is a run-time switch that changes vectors only (so that frozen G and C survive it): an
// inactive contact's forces are bounded to zero and its acceleration and friction rows are relaxed
// to (−∞, +∞) (constraints/friction_pyramids, constraints/contact_acceleration); its columns of C
// stay where they are.
#include <string>
#include <vector>

#include "control/joint_coordinates.hpp"
#include "control/layout.hpp"
#include "model/model.hpp"

namespace frugal::control {

struct ContactSpec {
  std::string name;                     // e.g. "left_foot"
  model::FrameId frame = -1;            // the frame held by the acceleration rows; origin of the wrench
  std::vector<model::FrameId> points;   // where the ground pushes (at least one)
};

// The robot description's feet: left, then right, each with its contact points in file order.
std::vector<ContactSpec> foot_contacts(const model::Model& model);

class Contact {
 public:
  // coordinates: those of the QP (nullptr: the model's, for a robot without mimic joints); kept by pointer.
  Contact(const model::Model& model, ContactSpec spec, const JointCoordinates* coordinates = nullptr);

  const std::string& name() const { return spec_.name; }
  model::FrameId frame() const { return spec_.frame; }
  const std::vector<model::FrameId>& points() const { return spec_.points; }
  int point_count() const { return static_cast<int>(spec_.points.size()); }
  // Its force variables: [f_x f_y f_z] per point, world frame (assigned by the controller).
  Slot forces() const { return forces_; }
  void place(Slot forces) { forces_ = forces; }

  bool active() const { return active_; }
  void set_active(bool active) { active_ = active; }

  // Matrix part: J and J_cᵀ at the state in data.
  void update_jacobians(const model::Model& model, model::Data& data);
  const model::Matrix6X& frame_jacobian() const { return J_; }              // 6 × the QP's accelerations
  const Eigen::MatrixXd& force_jacobian_transpose() const { return JcT_; }  // reduced nv × 3p

 private:
  ContactSpec spec_;
  const JointCoordinates* coordinates_;
  Slot forces_;
  bool active_ = true;
  model::Matrix6X J_;
  Eigen::Matrix<double, 6, Eigen::Dynamic> A_;
  Eigen::MatrixXd JcT_;
  model::Matrix6X J_model_;      // in the model's coordinates, when they differ from the QP's
  Eigen::MatrixXd JcT_model_;
};

// A (6×3p) of the points at positions p_i about the origin p_o (see above). No allocation when A
// already has 3p columns.
void contact_wrench_map(const Eigen::Vector3d& origin, const Eigen::Vector3d* points, int count,
                        Eigen::Ref<Eigen::Matrix<double, 6, Eigen::Dynamic>> A);

}  // namespace frugal::control

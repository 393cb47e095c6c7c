#include "control/contact.hpp"

#include <stdexcept>

namespace frugal::control {

std::vector<ContactSpec> foot_contacts(const model::Model& model) {
  return {{"left_foot", model.left_foot(), model.left_foot_contacts()},
          {"right_foot", model.right_foot(), model.right_foot_contacts()}};
}

Contact::Contact(const model::Model& model, ContactSpec spec, const JointCoordinates* coordinates)
    : spec_(std::move(spec)), coordinates_(coordinates && !coordinates->identity() ? coordinates : nullptr) {
  if (spec_.points.empty()) throw std::invalid_argument("frugal::control: contact '" + spec_.name + "' has no points");
  model.frame_name(spec_.frame);  // throws for a frame id the robot does not have
  for (model::FrameId p : spec_.points) model.frame_name(p);
  const int p = point_count();
  A_ = Eigen::Matrix<double, 6, Eigen::Dynamic>::Zero(6, Layout::kForceDim * p);
  J_ = model::Matrix6X::Zero(6, coordinates_ ? coordinates_->nv() : model.nv());
  JcT_ = Eigen::MatrixXd::Zero(coordinates_ ? coordinates_->reduced_nv() : model.nv(), Layout::kForceDim * p);
  if (coordinates_) {
    J_model_ = model::Matrix6X::Zero(6, model.nv());
    JcT_model_ = Eigen::MatrixXd::Zero(model.nv(), Layout::kForceDim * p);
  }
}

void contact_wrench_map(const Eigen::Vector3d& origin, const Eigen::Vector3d* points, int count,
                        Eigen::Ref<Eigen::Matrix<double, 6, Eigen::Dynamic>> A) {
  for (int i = 0; i < count; ++i) {
    const Eigen::Vector3d r = points[i] - origin;
    A.block<3, 3>(0, 3 * i).setIdentity();
    // [r]×: the moment of f about the origin.
    A.block<3, 3>(3, 3 * i) << 0, -r.z(), r.y(), r.z(), 0, -r.x(), -r.y(), r.x(), 0;
  }
}

void Contact::update_jacobians(const model::Model& model, model::Data& data) {
  const Eigen::Vector3d origin = model::frame_pose(model, data, spec_.frame).p;
  for (int i = 0; i < point_count(); ++i) {
    const Eigen::Vector3d p = model::frame_pose(model, data, spec_.points[i]).p;
    contact_wrench_map(origin, &p, 1, A_.middleCols<3>(3 * i));
  }
  if (!coordinates_) {
    model::frame_jacobian(model, data, spec_.frame, J_);
    JcT_.noalias() = J_.transpose() * A_;
    return;
  }
  model::frame_jacobian(model, data, spec_.frame, J_model_);
  JcT_model_.noalias() = J_model_.transpose() * A_;
  coordinates_->to_variables(J_model_, J_);
  coordinates_->to_reduced_rows(JcT_model_, JcT_);
}

}  // namespace frugal::control

#include "control/joint_coordinates.hpp"

#include <stdexcept>

namespace frugal::control {

const char* to_string(MimicMethod method) { return method == MimicMethod::Eliminate ? "eliminate" : "constrain"; }

JointCoordinates::JointCoordinates(const model::Model& model, MimicMethod method)
    : method_(method), model_nv_(model.nv()) {
  const auto& joints = model.joints();
  std::vector<int> reduced_of(joints.size(), -1);
  for (int i = 0; i < 6; ++i) reduced_v_.push_back(i);
  for (int j = 0; j < static_cast<int>(joints.size()); ++j) {
    if (joints[j].kind == model::JointKind::mimic) continue;
    reduced_of[j] = static_cast<int>(reduced_v_.size());
    torque_joints_.push_back(j);
    reduced_v_.push_back(joints[j].v_index);
  }
  const bool keep_followers = method == MimicMethod::Constrain;
  std::vector<int> variable_of(joints.size(), -1);
  for (int j = 0; j < static_cast<int>(joints.size()); ++j) {
    if (joints[j].kind == model::JointKind::mimic && !keep_followers) continue;
    variable_of[j] = 6 + static_cast<int>(variable_joints_.size());
    variable_joints_.push_back(j);
  }
  for (int i = 0; i < 6; ++i) variable_v_.push_back(i);
  for (int j : variable_joints_) variable_v_.push_back(joints[j].v_index);
  for (int j = 0; j < static_cast<int>(joints.size()); ++j) {
    const model::Joint& f = joints[j];
    if (f.kind != model::JointKind::mimic) continue;
    if (f.driver < 0 || joints[f.driver].kind == model::JointKind::mimic)
      throw std::invalid_argument("frugal::control: mimic joint '" + f.name + "' has no resolved driver");
    followers_.push_back({j, f.v_index, f.driver, reduced_of[f.driver], variable_of[f.driver], variable_of[j], f.multiplier});
  }
}

void JointCoordinates::to_variables(const Eigen::Ref<const Eigen::MatrixXd>& X, Eigen::Ref<Eigen::MatrixXd> out) const {
  if (!eliminated()) {
    out = X;
    return;
  }
  for (int i = 0; i < nv(); ++i) out.col(i) = X.col(variable_v_[i]);
  for (const Follower& f : followers_) out.col(f.driver_variable) += f.multiplier * X.col(f.v);
}

void JointCoordinates::to_reduced_rows(const Eigen::Ref<const Eigen::MatrixXd>& X, Eigen::Ref<Eigen::MatrixXd> out) const {
  if (identity()) {
    out = X;
    return;
  }
  for (int i = 0; i < reduced_nv(); ++i) out.row(i) = X.row(reduced_v_[i]);
  for (const Follower& f : followers_) out.row(f.driver_reduced) += f.multiplier * X.row(f.v);
}

void JointCoordinates::to_reduced_vector(const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> out) const {
  if (identity()) {
    out = x;
    return;
  }
  for (int i = 0; i < reduced_nv(); ++i) out[i] = x[reduced_v_[i]];
  for (const Follower& f : followers_) out[f.driver_reduced] += f.multiplier * x[f.v];
}

void JointCoordinates::to_model(const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> v) const {
  if (!eliminated()) {
    v = x;
    return;
  }
  for (int i = 0; i < nv(); ++i) v[variable_v_[i]] = x[i];
  for (const Follower& f : followers_) v[f.v] = f.multiplier * x[f.driver_variable];
}

}  // namespace frugal::control

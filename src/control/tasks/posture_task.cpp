#include "control/tasks/posture_task.hpp"

#include <cmath>
#include <stdexcept>
#include <vector>

namespace frugal::control {

void check(const PostureTaskConfig& c, ConfigChecker checker) {
  checker.in_range("gain", c.gain, 0, kMaxGain, "1/s^2");
  checker.in_range("weight", c.weight, 0, kMaxWeight, "");
  ConfigChecker groups = checker.sub("group_weights");
  for (const auto& [group, w] : c.group_weights) groups.in_range(group, w, 0, kMaxWeight, "(times posture.weight)");
}

void check(const PostureTaskConfig& c, const model::Model& model, ConfigChecker checker) {
  ConfigChecker groups = checker.sub("group_weights");
  std::vector<const std::string*> owner(static_cast<std::size_t>(model.nj()), nullptr);
  for (const auto& [group, w] : c.group_weights) {
    std::vector<int> joints;
    try {
      joints = model.group(group);
    } catch (const std::invalid_argument&) {
      std::string known;
      for (const auto& [name, members] : model.description().joint_groups) known += (known.empty() ? "" : ", ") + name;
      groups.fail(group, "no joint group '" + group + "' in " + model.description().path + " (its groups: " + known + ")");
      continue;
    }
    std::map<std::string, std::string> conflicts;  // other group -> its joints shared with this one
    for (int j : joints) {
      const std::string*& first = owner[static_cast<std::size_t>(j)];
      if (first && c.group_weights.at(*first) != w) {
        std::string& list = conflicts[*first];
        list += (list.empty() ? "'" : ", '") + model.joints()[j].name + "'";
      }
      if (!first) first = &group;
    }
    for (const auto& [other, list] : conflicts)
      groups.fail(group, "joints " + list + " are also in group '" + other + "', whose weight " +
                             format_number(c.group_weights.at(other)) + " differs from " + format_number(w));
  }
}

PostureTask::PostureTask(const model::Model& model, const JointCoordinates& coordinates, const PostureTaskConfig& config)
    : config_(config), gains_(critically_damped(config.gain)), target_(model.nominal_q()), joints_(coordinates.variable_joints()) {
  std::vector<ConfigProblem> problems;
  check(config, model, ConfigChecker(problems, "posture"));
  if (!problems.empty()) throw std::invalid_argument("frugal::control: " + describe(problems));
  joint_weights_ = Eigen::VectorXd::Constant(model.nj(), config.weight);
  for (const auto& [group, w] : config.group_weights)
    for (int j : model.group(group)) joint_weights_[j] = w;
  weights_.resize(static_cast<Eigen::Index>(joints_.size()));
  for (std::size_t i = 0; i < joints_.size(); ++i) weights_[static_cast<Eigen::Index>(i)] = joint_weights_[joints_[i]];
  has_followers_.assign(joints_.size(), 0);
  if (coordinates.eliminated())
    for (const JointCoordinates::Follower& f : coordinates.followers()) {
      const int i = f.driver_variable - Layout::kBaseDofs;
      followers_.push_back({f.joint, i, f.multiplier});
      weights_[i] += joint_weights_[f.joint] * f.multiplier * f.multiplier;
      has_followers_[static_cast<std::size_t>(i)] = 1;
    }
}

void PostureTask::set_target(const Eigen::Ref<const Eigen::VectorXd>& q_target) {
  if (q_target.size() != target_.size() || !q_target.allFinite())
    throw std::invalid_argument("frugal::control: the posture target must be a finite configuration of " +
                                std::to_string(target_.size()) + " entries");
  target_ = q_target;
}

void PostureTask::update_targets(const model::Model& model, const Eigen::Ref<const Eigen::VectorXd>& q,
                                 const Eigen::Ref<const Eigen::VectorXd>& v, Eigen::Ref<Eigen::VectorXd> s) const {
  const auto& joints = model.joints();
  const auto joint_target = [&](const model::Joint& joint) {
    return -gains_.k * (q[joint.q_index] - target_[joint.q_index]) - gains_.d * v[joint.v_index];
  };
  for (int i = 0; i < static_cast<int>(joints_.size()); ++i) s[i] = joint_target(joints[joints_[static_cast<std::size_t>(i)]]);
  if (followers_.empty()) return;
  // The folded targets: (w_d s_d + Σ w_f m s_f) / (w_d + Σ w_f m²).
  for (int i = 0; i < static_cast<int>(joints_.size()); ++i)
    if (has_followers_[static_cast<std::size_t>(i)]) s[i] *= joint_weights_[joints_[static_cast<std::size_t>(i)]];
  for (const Follower& f : followers_) s[f.variable] += joint_weights_[f.joint] * f.multiplier * joint_target(joints[f.joint]);
  for (int i = 0; i < static_cast<int>(joints_.size()); ++i)
    if (has_followers_[static_cast<std::size_t>(i)]) {
      if (weights_[i] > 0) s[i] /= weights_[i];
      else s[i] = joint_target(joints[joints_[static_cast<std::size_t>(i)]]);
    }
}

}  // namespace frugal::control

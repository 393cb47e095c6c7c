#include "control/tasks/posture_task.hpp"

#include <cmath>
#include <stdexcept>
#include <vector>

namespace frugal::control {

void check(const PostureTaskConfig& c, ConfigChecker checker) {
  checker.non_negative("gain", c.gain, "1/s^2");
  checker.non_negative("weight", c.weight, "");
  ConfigChecker groups = checker.sub("group_weights");
  for (const auto& [group, w] : c.group_weights) groups.non_negative(group, w, "");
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

PostureTask::PostureTask(const model::Model& model, const PostureTaskConfig& config)
    : config_(config), gains_(critically_damped(config.gain)), target_(model.nominal_q()) {
  std::vector<ConfigProblem> problems;
  check(config, model, ConfigChecker(problems, "posture"));
  if (!problems.empty()) throw std::invalid_argument("frugal::control: " + describe(problems));
  weights_ = Eigen::VectorXd::Constant(model.nj(), config.weight);
  for (const auto& [group, w] : config.group_weights)
    for (int j : model.group(group)) weights_[j] = w;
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
  for (int j = 0; j < static_cast<int>(joints.size()); ++j) {
    const int iq = joints[j].q_index, iv = joints[j].v_index;
    s[j] = -gains_.k * (q[iq] - target_[iq]) - gains_.d * v[iv];
  }
}

}  // namespace frugal::control

#include "control/controller_config.hpp"

#include <string>

namespace frugal::control {

std::vector<ConfigProblem> config_problems(const ControllerConfig& c) {
  std::vector<ConfigProblem> out;
  ConfigChecker k(out);
  k.positive("control_frequency_hz", c.control_frequency_hz, "Hz");
  check(c.hand, k.sub("hand"));
  for (std::size_t i = 0; i < c.frame_tasks.size(); ++i)
    check(c.frame_tasks[i], k.sub("frame_tasks").sub("[" + std::to_string(i) + "]"));
  check(c.com, k.sub("com"));
  check(c.posture, k.sub("posture"));
  check(c.force_regularization, k.sub("force_regularization"));
  check(c.contact_acceleration, k.sub("contact_acceleration"));
  check(c.friction, k.sub("friction"));
  check(c.joint_limits, k.sub("joint_limits"));
  check(c.torque_limits, k.sub("torque_limits"));
  k.at_least("update_ratio", c.update_ratio, 1);
  k.non_negative("noise", c.noise, "(amplitude of the uniform noise on the QP solution)");
  check(c.servo, k.sub("servo"));
  return out;
}

std::vector<ConfigProblem> config_problems(const ControllerConfig& c, const model::Model& model) {
  std::vector<ConfigProblem> out = config_problems(c);
  ConfigChecker k(out);
  check(c.hand, model, k.sub("hand"));
  for (std::size_t i = 0; i < c.frame_tasks.size(); ++i)
    check(c.frame_tasks[i], model, k.sub("frame_tasks").sub("[" + std::to_string(i) + "]"));
  check(c.posture, model, k.sub("posture"));
  return out;
}

}  // namespace frugal::control

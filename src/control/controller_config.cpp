#include "control/controller_config.hpp"

#include <string>

namespace frugal::control {

const char* to_string(ModelTerms terms) { return terms == ModelTerms::AtRefresh ? "at_refresh" : "every_period"; }
const char* to_string(RefreshTrigger trigger) { return trigger == RefreshTrigger::State ? "state" : "period"; }

void check(const qp::Settings& s, ConfigChecker checker) {
  // Tolerances are relative (scaled by row norms or the problem's terms): 1 or more accepts anything.
  using End = ConfigChecker::End;
  checker.integer_in_range("max_iterations", s.max_iterations, 1, 10'000'000);
  checker.in_range("feasibility_tol", s.feasibility_tol, 0, 1, "", End::Open, End::Open);
  checker.in_range("zero_row_tol", s.zero_row_tol, 0, 1, "", End::Closed, End::Open);
  checker.in_range("dependency_tol", s.dependency_tol, 0, 1, "", End::Open, End::Open);
  checker.in_range("dependent_residual_tol", s.dependent_residual_tol, 0, 1, "", End::Closed, End::Open);
  checker.in_range("stationarity_check_tol", s.stationarity_check_tol, 0, 1, "", End::Open);
  checker.in_range("primal_check_tol", s.primal_check_tol, 0, 1, "", End::Open);
  checker.in_range("proximal_epsilon", s.proximal_epsilon, 0, 1e3, "", End::Open);
  checker.integer_in_range("proximal_max_outer", s.proximal_max_outer, 1, 1'000'000);
  checker.in_range("proximal_tol", s.proximal_tol, 0, 1, "", End::Open, End::Open);
  checker.in_range("proximal_stationarity_tol", s.proximal_stationarity_tol, 0, 1, "", End::Open, End::Open);
}

std::vector<ConfigProblem> config_problems(const ControllerConfig& c) {
  std::vector<ConfigProblem> out;
  ConfigChecker k(out);
  k.in_range("control_frequency_hz", c.control_frequency_hz, 0, 1000, "Hz", ConfigChecker::End::Open);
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
  k.integer_in_range("update_ratio", c.update_ratio, 1, 1'000'000);
  k.integer_in_range("bias_update_ratio", c.bias_update_ratio, 1, 1'000'000);
  k.integer_in_range("iteration_cap", c.iteration_cap, 0, 1'000'000);
  k.in_range("refresh_threshold", c.refresh_threshold, 0, 1e3, "sqrt(kg)*m", ConfigChecker::End::Open);
  check(c.qp, k.sub("qp"));
  k.in_range("noise", c.noise, 0, 1e3, "(amplitude of the uniform noise on the QP solution)");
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

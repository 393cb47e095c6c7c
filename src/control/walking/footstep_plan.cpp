#include "control/walking/footstep_plan.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace frugal::control::walking {

const char* to_string(Foot f) { return f == Foot::left ? "left" : "right"; }

void check(const FootstepPlanConfig& c, ConfigChecker k) {
  if (c.steps < 1 || c.steps > 100) k.fail("steps", "must be in [1, 100], got " + std::to_string(c.steps));
  k.in_range("step_length_m", c.step_length_m, -0.5, 0.5, "m");
  if (c.foot_spacing_m != 0) k.in_range("foot_spacing_m", c.foot_spacing_m, 0.05, 1.0, "m (or 0: the start stance's)");
  k.in_range("step_duration_s", c.step_duration_s, 0.2, 10, "s");
  if (std::isfinite(c.step_duration_s))
    k.in_range("double_support_s", c.double_support_s, 0.01, std::max(0.01, c.step_duration_s - 0.1),
               "s (step_duration_s minus a single support of at least 0.1 s)");
  k.in_range("initial_double_support_s", c.initial_double_support_s, 0.1, 10, "s");
  k.in_range("final_double_support_s", c.final_double_support_s, 0.1, 10, "s");
}

namespace {

Eigen::Vector2d xy(const Eigen::Vector3d& p) { return p.head<2>(); }

Eigen::Vector2d lerp(const Eigen::Vector2d& a, const Eigen::Vector2d& b, double t0, double t1, double t) {
  const double s = std::clamp((t - t0) / (t1 - t0), 0.0, 1.0);
  return a + s * (b - a);
}

}  // namespace

FootstepPlan::FootstepPlan(const FootstepPlanConfig& config, const model::Pose& left_start,
                           const model::Pose& right_start, const Eigen::Vector3d& com_start)
    : config_(config) {
  std::vector<ConfigProblem> problems;
  check(config, ConfigChecker(problems));
  if (!problems.empty()) throw std::invalid_argument("frugal::control::walking: footstep plan: " + describe(problems));
  if (!left_start.p.allFinite() || !right_start.p.allFinite() || !left_start.R.allFinite() ||
      !right_start.R.allFinite() || !com_start.allFinite())
    throw std::invalid_argument("frugal::control::walking: footstep plan: the start poses must be finite");
  start_[index(Foot::left)] = left_start;
  start_[index(Foot::right)] = right_start;

  // The heading: the feet's mean forward axis in the ground plane.
  Eigen::Vector3d forward = left_start.R.col(0) + right_start.R.col(0);
  forward.z() = 0;
  if (!(forward.norm() > 1e-6))
    throw std::invalid_argument("frugal::control::walking: footstep plan: the start feet have no common heading");
  forward.normalize();
  const Eigen::Vector3d lateral = Eigen::Vector3d::UnitZ().cross(forward);  // towards the left foot
  const double yaw = std::atan2(forward.y(), forward.x());
  const Eigen::Matrix3d flat = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  ground_ = 0.5 * (left_start.p.z() + right_start.p.z());
  Eigen::Vector3d middle = 0.5 * (left_start.p + right_start.p);
  middle.z() = ground_;
  const double start_spacing = (left_start.p - right_start.p).dot(lateral);
  const double spacing = config.foot_spacing_m != 0 ? config.foot_spacing_m : start_spacing;
  if (!(spacing >= 0.05))
    throw std::invalid_argument("frugal::control::walking: footstep plan: the feet are " + format_number(spacing) +
                                " m apart across the heading (left of right by at least 0.05 m is needed)");

  const auto footprint_at = [&](Foot f, double ahead_m) {
    model::Pose p;
    p.R = flat;
    p.p = middle + ahead_m * forward + (f == Foot::left ? 0.5 : -0.5) * spacing * lateral;
    return p;
  };

  const int n = config.steps;
  const double t_ss = config.step_duration_s - config.double_support_s;
  model::Pose current[2] = {left_start, right_start};
  Foot swing = config.first_swing;
  double t = config.initial_double_support_s;
  for (int i = 1; i <= n; ++i) {
    Step s;
    s.swing = swing;
    s.from = current[index(swing)];
    s.to = footprint_at(swing, (i < n ? i : n - 1) * config.step_length_m);
    s.lift_off_s = t;
    s.touch_down_s = t + t_ss;
    s.end_s = s.touch_down_s + (i < n ? config.double_support_s : config.final_double_support_s);
    current[index(swing)] = s.to;
    steps_.push_back(s);
    t = s.end_s;
    swing = other(swing);
  }
  final_[0] = current[0];
  final_[1] = current[1];
  // The ZMP starts under the CoM and ends under it at the same offset from the feet's middle.
  zmp_start_ = xy(com_start);
  zmp_final_ = xy(0.5 * (final_[0].p + final_[1].p)) + (xy(com_start) - xy(0.5 * (left_start.p + right_start.p)));
}

Support FootstepPlan::support(double t) const {
  Support s;
  for (std::size_t i = 0; i < steps_.size(); ++i) {
    const Step& step = steps_[i];
    if (t >= step.lift_off_s && t < step.touch_down_s) {
      (step.swing == Foot::left ? s.left : s.right) = false;
      s.swing_step = static_cast<int>(i);
      break;
    }
  }
  return s;
}

const model::Pose& FootstepPlan::footprint(Foot f, double t) const {
  const model::Pose* p = &start_[index(f)];
  for (const Step& step : steps_)
    if (step.swing == f && t >= step.touch_down_s) p = &step.to;
  return *p;
}

Eigen::Vector2d FootstepPlan::zmp_reference(double t) const {
  const Step& first = steps_.front();
  const auto centre = [](const model::Pose& p) { return xy(p.p); };
  if (t < first.lift_off_s) return lerp(zmp_start_, centre(footprint(other(first.swing), t)), 0, first.lift_off_s, t);
  for (std::size_t i = 0; i < steps_.size(); ++i) {
    const Step& step = steps_[i];
    const Eigen::Vector2d stance = centre(footprint(other(step.swing), step.lift_off_s));
    if (t < step.touch_down_s) return stance;
    if (t < step.end_s) {
      const Eigen::Vector2d next = i + 1 < steps_.size() ? centre(step.to) : zmp_final_;
      return lerp(stance, next, step.touch_down_s, step.end_s, t);
    }
  }
  return zmp_final_;
}

}  // namespace frugal::control::walking

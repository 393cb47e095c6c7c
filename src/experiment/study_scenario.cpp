#include "experiment/study_scenario.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "experiment/paper.hpp"
#include "experiment/study_push.hpp"

namespace frugal::experiment {

std::string AccuracyMeasure::stem() const {
  const std::string n = name;
  return n.substr(0, n.rfind('_'));
}

std::string AccuracyMeasure::unit() const {
  const std::string n = name;
  return n.substr(n.rfind('_') + 1);
}

namespace {

// Table III's gain at f: its row, else k ∝ f² from the nearest row (the paper's gains scale so).
double table3_gain(double f_hz) {
  if (const auto row = paper::table3_row(f_hz)) return row->k;
  const paper::Table3Row* nearest = &paper::kTable3[0];
  for (const paper::Table3Row& row : paper::kTable3)
    if (std::abs(row.f_hz - f_hz) < std::abs(nearest->f_hz - f_hz)) nearest = &row;
  return nearest->k * (f_hz / nearest->f_hz) * (f_hz / nearest->f_hz);
}

StudyScenario make_square() {
  StudyScenario s;
  s.scenario = Scenario::square;
  s.name = "square";
  s.title = "the standing square";
  s.thresholds_name = "Table I";
  s.measures = {{"hand_position_m", "hand position error [m]", "position", kHandPositionThreshold_m},
                {"hand_orientation_rad", "hand orientation error [rad]", "orientation", kHandOrientationThreshold_rad},
                {"com_m", "CoM error [m]", "CoM", kComThreshold_m},
                {"posture_m", "posture error [m]", "posture", kPostureThreshold_m}};
  s.tracked_position = 0;
  s.tracked_orientation = 1;
  s.tracked_task = "left hand";
  s.standard_gain = paper::kStandardHandGain;
  return s;
}

StudyScenario make_walk() {
  StudyScenario s;
  s.scenario = Scenario::walk;
  s.name = "walk";
  s.title = "the walk";
  s.thresholds_name = "the walking thresholds";
  s.measures = {{"com_m", "CoM error vs the preview reference [m]", "CoM", kWalkComThreshold_m},
                {"swing_position_m", "swing foot position error [m]", "swing position", kWalkSwingPositionThreshold_m},
                {"swing_orientation_rad", "swing foot orientation error [rad]", "swing orientation",
                 kWalkSwingOrientationThreshold_rad},
                {"landing_m", "landing error [m]", "landing", kWalkLandingThreshold_m},
                {"slip_m", "stance foot slip [m]", "slip", kWalkSlipThreshold_m},
                {"zmp_margin_m", "ZMP margin inside the support polygon [m]", "ZMP margin", kWalkZmpMarginThreshold_m,
                 true}};
  s.tracked_position = 1;
  s.tracked_orientation = 2;
  s.tracked_task = "swing foot";
  const control::ControllerConfig c = walk_controller_config();
  s.standard_gain = c.frame_tasks.at(static_cast<std::size_t>(foot_task_index(c, control::walking::Foot::left) - 1)).gain;
  return s;
}

}  // namespace

double StudyScenario::gain_center(double f_hz) const {
  if (scenario == Scenario::square) return table3_gain(f_hz);
  return std::min(standard_gain, table3_gain(f_hz));
}

Scenario parse_scenario(const std::string& name) {
  if (name == "square") return Scenario::square;
  if (name == "walk") return Scenario::walk;
  throw std::invalid_argument(fmt::format("--scenario {}: unknown scenario (expected one of: square, walk)", name));
}

const StudyScenario& study_scenario(Scenario s) {
  static const StudyScenario square = make_square(), walk = make_walk();
  return s == Scenario::walk ? walk : square;
}

double tracked_gain(Scenario s, const control::ControllerConfig& c) {
  if (s == Scenario::square) return c.hand.gain;
  const int i = foot_task_index(c, control::walking::Foot::left);
  return i > 0 ? c.frame_tasks[static_cast<std::size_t>(i - 1)].gain : std::numeric_limits<double>::quiet_NaN();
}

void set_tracked_gain(Scenario s, control::ControllerConfig& c, double k) {
  if (s == Scenario::square) {
    c.hand.gain = k;
    return;
  }
  for (control::walking::Foot f : {control::walking::Foot::left, control::walking::Foot::right}) {
    const int i = foot_task_index(c, f);
    if (i > 0) c.frame_tasks[static_cast<std::size_t>(i - 1)].gain = k;
  }
}

StudyOptions scenario_options(const StudyOptions& o, Scenario s, bool keep_duration) {
  StudyOptions w = o;
  if (o.base.scenario != s) {
    w.base = default_run_config(s);
    w.base.robot = o.base.robot;
    w.base.sim = o.base.sim;
  }
  if (s == Scenario::walk && !keep_duration) {
    if (o.quick) {
      control::walking::FootstepPlanConfig& p = w.base.walk.plan;
      p.steps = kQuickWalkSteps;
      p.initial_double_support_s = 0.6;
      p.final_double_support_s = 0.6;
      w.base.walk.settle_s = 0.4;
    }
    w.duration_s = walk_duration_s(w.base.walk);
  }
  // Pushes of the walking robot: mid-step, in the middle step's single support.
  w.push.scenario = to_string(s);
  if (s == Scenario::walk && o.base.scenario != Scenario::walk) w.push.start_s = walk_push_start_s(w.base.walk, w.push.duration_s);
  return w;
}

Stat stat_of(const RunSummary& s, const AccuracyMeasure& m) {
  for (const Measure& x : s.measures)
    if (x.key == m.name) return x.stat;
  if (s.scenario == Scenario::square && s.measures.empty()) {
    const std::string n = m.name;
    if (n == "hand_position_m") return s.hand_position_m;
    if (n == "hand_orientation_rad") return s.hand_orientation_rad;
    if (n == "com_m") return s.com_m;
    if (n == "posture_m") return s.posture_m;
  }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  return {nan, nan, nan};
}

double worst_of(const RunSummary& s, const AccuracyMeasure& m) {
  const Stat st = stat_of(s, m);
  return m.lower_bound ? st.min : st.max;
}

bool meets(double worst, const AccuracyMeasure& m) { return m.lower_bound ? worst > m.threshold : worst < m.threshold; }

}  // namespace frugal::experiment

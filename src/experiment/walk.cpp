// The walking scenario in the closed loop (walk.hpp, scenario.hpp; docs/walking.md).
#include "experiment/walk.hpp"

#include <fmt/format.h>

#include <Eigen/Geometry>
#include <cmath>
#include <optional>
#include <stdexcept>

#include "control/walking/swing_trajectory.hpp"
#include "experiment/measures.hpp"
#include "experiment/scenario.hpp"
#include "experiment/support_polygon.hpp"

namespace frugal::experiment {

using control::walking::Foot;
using control::walking::index;

void check(const WalkConfig& c, control::ConfigChecker k) {
  control::walking::check(c.plan, k);  // the plan's keys are the walk object's own
  k.in_range("swing_height_m", c.swing_height_m, 0, 0.3, "m");
  k.in_range("settle_s", c.settle_s, 0, 60, "s");
  control::walking::check(c.preview, k.sub("preview"));
}

double walk_duration_s(const WalkConfig& c) {
  const control::walking::FootstepPlanConfig& p = c.plan;
  return p.initial_double_support_s + p.steps * p.step_duration_s - p.double_support_s + p.final_double_support_s +
         c.settle_s;
}

control::ControllerConfig walk_controller_config() {
  control::ControllerConfig c;
  c.hand.position_weight = 0;  // the hand task is off: the left arm holds its posture like the right
  c.hand.orientation_weight = 0;
  c.posture.group_weights = {{"left_leg", 10}, {"right_leg", 10}};
  // The CoM leads: the preview reference is what keeps the ZMP inside the feet, so its task outweighs
  // the posture that would rather keep the joints still (with Table II's 1000/200 the swing leg's
  // lift pulls the CoM up by more than a centimetre).
  c.com = {400, 1e4, 1e4};
  // The feet: stiff SE(3) tasks, present in both phases (held where the contact holds them in stance).
  // The torso's orientation: without it the floating base may roll and pitch freely, and the angular
  // momentum that costs moves the measured ZMP to the edge of the stance foot (docs/walking.md).
  c.frame_tasks = {{"left_foot", 1000, 1e4, 1e4}, {"right_foot", 1000, 1e4, 1e4}, {"torso", 400, 0, 1000}};
  return c;
}

int foot_task_index(const control::ControllerConfig& config, Foot foot) {
  const std::string frame = std::string(control::walking::to_string(foot)) + "_foot";
  for (std::size_t i = 0; i < config.frame_tasks.size(); ++i)
    if (config.frame_tasks[i].frame == frame) return static_cast<int>(i) + 1;
  return -1;
}

std::string walk_trajectory_csv(const std::vector<WalkSample>& samples) {
  fmt::memory_buffer b;
  fmt::format_to(std::back_inserter(b),
                 "t_s,swing_step,com_ref_x_m,com_ref_y_m,com_ref_z_m,com_x_m,com_y_m,com_z_m,"
                 "zmp_ref_x_m,zmp_ref_y_m,zmp_model_x_m,zmp_model_y_m,zmp_x_m,zmp_y_m,zmp_margin_m,"
                 "left_foot_x_m,left_foot_y_m,left_foot_z_m,right_foot_x_m,right_foot_y_m,right_foot_z_m,"
                 "swing_ref_x_m,swing_ref_y_m,swing_ref_z_m,left_fz_N,right_fz_N,left_active,right_active,"
                 "e_com_m,e_swing_position_m,e_swing_orientation_rad,slip_m,active_inequalities,"
                 "qp_status,qp_iterations,qp_solve_us,controller_us,refactorized\n");
  const auto num = [](double x) { return std::isnan(x) ? std::string("nan") : fmt::format("{}", x); };
  for (const WalkSample& s : samples) {
    fmt::format_to(std::back_inserter(b), "{},{},{},{},{},{},{},{},", num(s.t_s), s.swing_step, num(s.com_reference_m.x()),
                   num(s.com_reference_m.y()), num(s.com_reference_m.z()), num(s.com_m.x()), num(s.com_m.y()),
                   num(s.com_m.z()));
    fmt::format_to(std::back_inserter(b), "{},{},{},{},{},{},{},", num(s.zmp_reference_m.x()), num(s.zmp_reference_m.y()),
                   num(s.zmp_model_m.x()), num(s.zmp_model_m.y()), num(s.zmp_m.x()), num(s.zmp_m.y()),
                   num(s.zmp_margin_m));
    fmt::format_to(std::back_inserter(b), "{},{},{},{},{},{},{},{},{},", num(s.left_foot_m.x()), num(s.left_foot_m.y()),
                   num(s.left_foot_m.z()), num(s.right_foot_m.x()), num(s.right_foot_m.y()), num(s.right_foot_m.z()),
                   num(s.swing_reference_m.x()), num(s.swing_reference_m.y()), num(s.swing_reference_m.z()));
    fmt::format_to(std::back_inserter(b), "{},{},{},{},{},{},{},{},{},", num(s.left_force_z_N), num(s.right_force_z_N),
                   s.left_active ? 1 : 0, s.right_active ? 1 : 0, num(s.e_com_m), num(s.e_swing_position_m),
                   num(s.e_swing_orientation_rad), num(s.slip_m), s.active_inequalities);
    fmt::format_to(std::back_inserter(b), "{},{},{},{},{}\n", qp::to_string(s.qp_status), s.qp_iterations,
                   num(s.qp_solve_us), num(s.controller_us), s.refactorized ? 1 : 0);
  }
  return fmt::to_string(b);
}

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr Foot kFeet[] = {Foot::left, Foot::right};

// A pose on the ground: the position at the ground's height, the orientation its heading (yaw) only.
model::Pose on_ground(const model::Pose& p, double ground) {
  model::Pose g;
  g.p = p.p;
  g.p.z() = ground;
  g.R = Eigen::AngleAxisd(std::atan2(p.R(1, 0), p.R(0, 0)), Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return g;
}

class WalkRun final : public ScenarioRun {
 public:
  WalkRun(const RunConfig& config, const model::Model& model, const sim::Simulator& sim,
          control::WholeBodyController& controller)
      : model_(model),
        sim_(sim),
        config_(config.walk),
        data_(model),
        plan_(start_plan(config.walk, model, sim, data_)),
        gains_(control::walking::preview_gains(config.walk.preview, preview_height(config.walk, data_, plan_),
                                               -model.gravity().z())),
        com_(gains_, data_.com, [this](double t) { return plan_.zmp_reference(t); },
             std::max(run_duration_s(config), plan_.duration_s())),
        weight_N_(-model.total_mass() * model.gravity().z()),
        dt_(1.0 / config.controller.control_frequency_hz),
        steps_(plan_.steps().size()) {
    for (Foot f : kFeet) {
      foot_task_[index(f)] = foot_task_index(controller.config(), f);
      if (foot_task_[index(f)] < 0)
        throw std::invalid_argument(fmt::format("the walk needs a frame task on {}_foot", control::walking::to_string(f)));
      anchor_[index(f)] = plan_.start(f).p.head<2>();
    }
    samples_.reserve(static_cast<std::size_t>(std::lround(run_duration_s(config) * config.controller.control_frequency_hz)));
  }

  void command(double t, control::WholeBodyController& controller) override {
    model::compute_terms(model_, data_, sim_.q(), sim_.v());  // the measured state, here and in record()
    support_ = plan_.support(t);
    just_landed_[0] = just_landed_[1] = false;
    for (Foot f : kFeet) {
      const int k = index(f);
      const bool on = support_.on(f);
      if (on != active_[k]) {
        if (!on) {  // lift-off: from where the contact held the foot to the next footprint
          const control::walking::Step& step = plan_.steps()[static_cast<std::size_t>(support_.swing_step)];
          swing_[k].emplace(controller.contact_acceleration(k).target().pose, step.to, step.lift_off_s, step.touch_down_s,
                            config_.swing_height_m);
          swing_step_[k] = support_.swing_step;
        } else {  // touch-down: the contact holds the foot where it landed, on the ground
          const model::Pose landed = foot_pose(f);
          const std::size_t i = static_cast<std::size_t>(swing_step_[k]);
          steps_[i].landed = true;
          landing_.add((landed.p - plan_.steps()[i].to.p).norm());
          control::FrameReference hold;
          hold.pose = on_ground(landed, plan_.ground_height_m());
          controller.set_contact_target(k, hold);
          controller.set_frame_target(foot_task_[k], hold);
          anchor_[k] = landed.p.head<2>();
          swing_[k].reset();
          just_landed_[k] = true;
        }
        controller.set_contact_active(k, on);
        active_[k] = on;
        if (config_.refresh_at_switch) controller.request_refresh();
      }
      if (!on) controller.set_frame_target(foot_task_[k], swing_[k]->at(t));
    }
    com_reference_ = com_.at(t);
    controller.set_com_target(com_reference_);
  }

  void record(double t, const control::WholeBodyController&, const PeriodInfo& period) override {
    WalkSample row;
    row.t_s = t;
    row.swing_step = support_.swing_step;
    row.com_reference_m = com_reference_.position;
    row.com_m = data_.com;
    row.e_com_m = (data_.com - com_reference_.position).norm();
    e_com_.add(row.e_com_m);
    com_speed_ = (data_.J_com * sim_.v()).norm();

    const model::Pose feet[2] = {foot_pose(Foot::left), foot_pose(Foot::right)};
    row.left_foot_m = feet[0].p;
    row.right_foot_m = feet[1].p;
    row.left_active = active_[0];
    row.right_active = active_[1];
    const sim::FootWrench wrench[2] = {sim_.foot_wrench(sim::FootSide::left), sim_.foot_wrench(sim::FootSide::right)};
    row.left_force_z_N = wrench[0].force_N.z();
    row.right_force_z_N = wrench[1].force_N.z();
    loaded_[0] = wrench[0].in_contact() && wrench[0].force_N.z() > 0.1 * weight_N_;
    loaded_[1] = wrench[1].in_contact() && wrench[1].force_N.z() > 0.1 * weight_N_;

    // The swing foot against its trajectory; a swing foot on the floor away from its ends is a scuff.
    row.swing_reference_m.setConstant(kNaN);
    row.e_swing_position_m = row.e_swing_orientation_rad = kNaN;
    if (support_.swing_step >= 0) {
      const control::walking::Step& step = plan_.steps()[static_cast<std::size_t>(support_.swing_step)];
      const int k = index(step.swing);
      const control::FrameReference ref = swing_[k]->at(t);
      row.swing_reference_m = ref.pose.p;
      row.e_swing_position_m = (feet[k].p - ref.pose.p).norm();
      row.e_swing_orientation_rad = model::log3(feet[k].R.transpose() * ref.pose.R).norm();
      e_swing_p_.add(row.e_swing_position_m);
      e_swing_r_.add(row.e_swing_orientation_rad);
      const double tau = (t - step.lift_off_s) / (step.touch_down_s - step.lift_off_s);
      if (wrench[k].in_contact() && tau > 0.1 && tau < 0.9) ++scuffs_;
    }

    // Slip: a stance foot's horizontal drift from where it stood when its stance began.
    row.slip_m = 0;
    for (Foot f : kFeet) {
      const int k = index(f);
      if (active_[k] && !just_landed_[k]) row.slip_m = std::max(row.slip_m, (feet[k].p.head<2>() - anchor_[k]).norm());
    }
    slip_.add(row.slip_m);

    // Steps completed: the landed foot carries load by the middle of its double support.
    for (std::size_t i = 0; i < steps_.size(); ++i) {
      const control::walking::Step& step = plan_.steps()[i];
      if (!steps_[i].completed && steps_[i].landed && t >= 0.5 * (step.touch_down_s + step.end_s) &&
          loaded_[index(step.swing)])
        steps_[i].completed = true;
    }

    // The ZMP from the measured forces, inside the polygon of the feet that the floor pushes on (a
    // swing foot that lands a little early carries load before the controller counts it: the measured
    // ZMP includes its force, so the polygon must too). The first period has no physics step behind
    // it, hence no forces.
    row.zmp_reference_m = plan_.zmp_reference(t);
    row.zmp_model_m = com_.model_zmp(t);
    row.zmp_m.setConstant(kNaN);
    row.zmp_margin_m = kNaN;
    if (sim_.time() > 0) {
      sim::FootWrench total;
      total.force_N = wrench[0].force_N + wrench[1].force_N;
      total.moment_Nm = wrench[0].moment_Nm + wrench[1].moment_Nm;
      row.zmp_m = sim::centre_of_pressure(total, plan_.ground_height_m());
      polygon_.clear();
      for (Foot f : kFeet) {
        if (!wrench[index(f)].in_contact()) continue;
        for (model::FrameId c : f == Foot::left ? model_.left_foot_contacts() : model_.right_foot_contacts())
          polygon_.push_back(model::frame_pose(model_, data_, c).p.head<2>());
      }
      row.zmp_margin_m = signed_distance_inside(convex_hull(polygon_), row.zmp_m);
      zmp_margin_.add(row.zmp_margin_m);
    }

    set_solver_columns(period, row);
    samples_.push_back(row);
    last_t_ = t;
  }

  void finish(RunSummary& s) override {
    s.measures = {{"com_m", e_com_.stat(), kWalkComThreshold_m, false},
                  {"swing_position_m", e_swing_p_.stat(), kWalkSwingPositionThreshold_m, false},
                  {"swing_orientation_rad", e_swing_r_.stat(), kWalkSwingOrientationThreshold_rad, false},
                  {"landing_m", landing_.stat(), kWalkLandingThreshold_m, false},
                  {"slip_m", slip_.stat(), kWalkSlipThreshold_m, false},
                  {"zmp_margin_m", zmp_margin_.stat(), kWalkZmpMarginThreshold_m, true}};
    WalkOutcome w;
    w.steps_planned = static_cast<int>(steps_.size());
    for (const StepOutcome& o : steps_) w.steps_completed += o.completed ? 1 : 0;
    w.final_com_speed_mps = com_speed_;
    w.stopped_on_both_feet = !s.fell && last_t_ + dt_ >= plan_.duration_s() - 1e-9 && loaded_[0] && loaded_[1] &&
                             com_speed_ < kWalkStopSpeed_mps;
    w.scuff_periods = scuffs_;
    s.walk = w;
    s.meets_accuracy = !s.fell && s.qp_failures == 0 && w.steps_completed == w.steps_planned && w.stopped_on_both_feet;
    for (const Measure& m : s.measures) s.meets_accuracy = s.meets_accuracy && m.met();
  }

  std::string trajectory_csv() const override { return walk_trajectory_csv(samples_); }
  void hand_over(RunTrace& trace) override { trace.walk = std::move(samples_); }

 private:
  struct StepOutcome {
    bool landed = false, completed = false;
  };

  static control::walking::FootstepPlan start_plan(const WalkConfig& c, const model::Model& model,
                                                   const sim::Simulator& sim, model::Data& data) {
    model::compute_terms(model, data, sim.q(), sim.v());
    return control::walking::FootstepPlan(c.plan, model::frame_pose(model, data, model.left_foot()),
                                          model::frame_pose(model, data, model.right_foot()), data.com);
  }
  static double preview_height(const WalkConfig& c, const model::Data& data, const control::walking::FootstepPlan& plan) {
    return c.preview.com_height_m != 0 ? c.preview.com_height_m : data.com.z() - plan.ground_height_m();
  }
  model::Pose foot_pose(Foot f) const {
    return model::frame_pose(model_, data_, f == Foot::left ? model_.left_foot() : model_.right_foot());
  }

  const model::Model& model_;
  const sim::Simulator& sim_;
  const WalkConfig config_;
  model::Data data_;
  const control::walking::FootstepPlan plan_;
  const control::walking::PreviewGains gains_;
  const control::walking::ComTrajectory com_;
  const double weight_N_;
  const double dt_;  // control period

  int foot_task_[2] = {-1, -1};
  bool active_[2] = {true, true};       // the contacts as the controller has them
  bool just_landed_[2] = {false, false};
  bool loaded_[2] = {true, true};       // measured: in contact with at least 10 % of the weight
  std::optional<control::walking::SwingTrajectory> swing_[2];
  int swing_step_[2] = {-1, -1};
  Eigen::Vector2d anchor_[2];           // where each stance began (x, y)
  control::walking::Support support_;
  control::PointReference com_reference_;
  std::vector<StepOutcome> steps_;
  std::vector<Eigen::Vector2d> polygon_;
  RunningStat e_com_, e_swing_p_, e_swing_r_, landing_, slip_, zmp_margin_;
  int scuffs_ = 0;
  double com_speed_ = 0, last_t_ = 0;
  std::vector<WalkSample> samples_;
};

}  // namespace

std::unique_ptr<ScenarioRun> start_walk(const RunConfig& config, const model::Model& model, const sim::Simulator& sim,
                                        control::WholeBodyController& controller) {
  return std::make_unique<WalkRun>(config, model, sim, controller);
}

}  // namespace frugal::experiment

// The paper's scenario in the closed loop: the left hand (frame task 0) tracks the square, the CoM
// and the contacts hold where the robot stands; Table I's four measures on the simulated robot.
#include <stdexcept>

#include "experiment/measures.hpp"
#include "experiment/scenario.hpp"
#include "experiment/square.hpp"

namespace frugal::experiment {
namespace {

constexpr int kHandTask = 0;  // the configuration's hand

class SquareRun final : public ScenarioRun {
 public:
  SquareRun(const RunConfig& config, const model::Model& model, const sim::Simulator& sim,
            const control::WholeBodyController& controller)
      : sim_(sim),
        square_(controller.frame_task(kHandTask).target().pose, config.square),
        com_target_(controller.com_task().target().position),
        measures_(model, desired_posture(model, sim)) {
    samples_.reserve(static_cast<std::size_t>(std::lround(run_duration_s(config) * config.controller.control_frequency_hz)));
  }

  void command(double t, control::WholeBodyController& controller) override {
    reference_ = square_.at(t);
    controller.set_frame_target(kHandTask, reference_);
  }

  void record(double t, const control::WholeBodyController&, const PeriodInfo& period) override {
    const Errors& e = measures_.evaluate(sim_.q(), sim_.v(), reference_.pose, com_target_);
    TrajectorySample row;
    row.t_s = t;
    row.hand_reference_m = reference_.pose.p;
    row.hand_m = measures_.hand_pose().p;
    row.com_m = measures_.com();
    row.e_hand_position_m = e.hand_position_m;
    row.e_hand_orientation_rad = e.hand_orientation_rad;
    row.e_com_m = e.com_m;
    row.e_posture_m = e.posture_m;
    set_solver_columns(period, row);
    samples_.push_back(row);
    e_x_.add(e.hand_position_m);
    e_r_.add(e.hand_orientation_rad);
    e_com_.add(e.com_m);
    e_post_.add(e.posture_m);
  }

  void finish(RunSummary& s) override {
    s.hand_position_m = e_x_.stat();
    s.hand_orientation_rad = e_r_.stat();
    s.com_m = e_com_.stat();
    s.posture_m = e_post_.stat();
    s.measures = {{"hand_position_m", s.hand_position_m, kHandPositionThreshold_m, false},
                  {"hand_orientation_rad", s.hand_orientation_rad, kHandOrientationThreshold_rad, false},
                  {"com_m", s.com_m, kComThreshold_m, false},
                  {"posture_m", s.posture_m, kPostureThreshold_m, false}};
    // NaN maxima compare false, so they fail the test as they should.
    s.meets_accuracy = !s.fell && s.qp_failures == 0;
    for (const Measure& m : s.measures) s.meets_accuracy = s.meets_accuracy && m.met();
    // The state the run ends in, for the push study's back-at-rest rule (study_push.hpp).
    if (sim_.q().allFinite() && sim_.v().allFinite()) {
      const Errors& end = measures_.evaluate(sim_.q(), sim_.v(), square_.at(sim_.time()).pose, com_target_);
      s.final_com_error_m = end.com_m;
      s.final_com_speed_mps = measures_.com_velocity().norm();
    }
  }

  std::string trajectory_csv() const override { return experiment::trajectory_csv(samples_); }
  void hand_over(RunTrace& trace) override { trace.square = std::move(samples_); }

 private:
  // Desired posture for e_post: the nominal joint angles, with the base at its initial pose.
  static Eigen::VectorXd desired_posture(const model::Model& model, const sim::Simulator& sim) {
    Eigen::VectorXd q = model.nominal_q();
    q.head<7>() = sim.q().head<7>();
    return q;
  }

  const sim::Simulator& sim_;
  const SquareTrajectory square_;
  const Eigen::Vector3d com_target_;
  Measures measures_;
  control::FrameReference reference_;
  std::vector<TrajectorySample> samples_;
  RunningStat e_x_, e_r_, e_com_, e_post_;
};

}  // namespace

std::unique_ptr<ScenarioRun> start_square(const RunConfig& config, const model::Model& model, const sim::Simulator& sim,
                                          control::WholeBodyController& controller) {
  return std::make_unique<SquareRun>(config, model, sim, controller);
}

std::unique_ptr<ScenarioRun> start_scenario(const RunConfig& config, const model::Model& model,
                                            const sim::Simulator& sim, control::WholeBodyController& controller) {
  switch (config.scenario) {
    case Scenario::square: return start_square(config, model, sim, controller);
    case Scenario::walk: return start_walk(config, model, sim, controller);
  }
  throw std::invalid_argument("unknown scenario");
}

}  // namespace frugal::experiment

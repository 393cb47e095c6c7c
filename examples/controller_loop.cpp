// The whole-body controller in your own loop, the loop a real robot would run:
//
//   every control period (1/f s):  measured state (q, v)  →  controller.step  →  ServoReference
//                                  →  the joint servos follow it until the next period.
//
// Here the "robot" is frugal's MuJoCo simulator; on hardware, replace the three sim.* lines by your
// state estimator and servo interface. The hand rises 5 cm over 1 s (a smooth cosine), then holds.
// Checks that the robot stayed up, that every QP was solved and that the hand got there.
#include <cmath>
#include <cstdio>
#include <numbers>

#include "control/controller.hpp"
#include "model/model.hpp"
#include "sim/simulator.hpp"

int main() {
  namespace control = frugal::control;
  const frugal::model::Model model = frugal::model::Model::load();  // the humanoid shipped with frugal
  frugal::sim::Simulator robot(model.description());              // its own MuJoCo model and data
  robot.reset_to_nominal();

  control::ControllerConfig config;  // the paper's tasks, weights and gains (200 Hz, r = 1)
  config.update_ratio = 5;           // keep G, C and their factorization for 5 periods
  config.warm_start = true;
  control::WholeBodyController controller(model, config);
  controller.reset(robot.q(), robot.v());  // every task holds where the robot stands

  const double f = config.control_frequency_hz, lift_m = 0.05, lift_s = 1.0;
  const int steps_per_period = static_cast<int>(std::lround(1 / (f * robot.timestep())));
  control::FrameReference hand = controller.frame_task(0).target();  // frame task 0: the hand
  const Eigen::Vector3d start = hand.pose.p;
  int failures = 0;
  for (int k = 0; k < static_cast<int>(2 * f); ++k) {  // 2 s
    const double t = k / f, s = std::min(t / lift_s, 1.0), w = std::numbers::pi / lift_s;
    hand.pose.p = start + Eigen::Vector3d(0, 0, lift_m * 0.5 * (1 - std::cos(std::numbers::pi * s)));
    hand.velocity.head<3>() = Eigen::Vector3d(0, 0, t < lift_s ? lift_m * 0.5 * w * std::sin(w * t) : 0);
    hand.acceleration.head<3>() = Eigen::Vector3d(0, 0, t < lift_s ? lift_m * 0.5 * w * w * std::cos(w * t) : 0);
    controller.set_frame_target(0, hand);

    const control::StepOutput& out = controller.step(robot.q(), robot.v());  // state in
    failures += out.qp_failed ? 1 : 0;
    robot.set_servo_reference(out.servo);                                     // ServoReference out
    for (int i = 0; i < steps_per_period; ++i) robot.step();                  // the servos track it
    if (robot.fallen()) {
      std::printf("fell at t = %.3f s\n", robot.time());
      return 1;
    }
  }
  // The hand frame's (config.hand.frame, "left_hand") position as the controller's model sees it now (its own Data, not the robot's).
  frugal::model::Data data(model);
  frugal::model::compute_terms(model, data, robot.q(), robot.v());
  const double error_m = (frugal::model::frame_pose(model, data, model.left_hand()).p - hand.pose.p).norm();
  std::printf("stood %.1f s, %d failed QPs, hand %.3f mm from its target (raised %.0f mm)\n", robot.time(), failures,
              1e3 * error_m, 1e3 * lift_m);
  return failures == 0 && error_m < 0.01 ? 0 : 1;
}

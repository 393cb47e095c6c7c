// Load another robot from its description file (models/<robot>/robot.json: the MJCF or URDF, the
// joint groups, frames, contacts, servo gains; docs/robot_description.md) and let it stand under
// the whole-body controller for 1 s. Usage: other_robot [path/to/robot.json] (default: the kid
// shipped with this install, a URDF with mimic grippers and passive toes).
#include <cmath>
#include <cstdio>
#include <exception>
#include <string>

#include "control/controller.hpp"
#include "model/model.hpp"
#include "sim/simulator.hpp"

int main(int argc, char** argv) {
  const std::string path = argc > 1 ? argv[1] : FRUGAL_EXAMPLE_MODELS_DIR "/kid/robot.json";
  try {
    // A description with problems throws one error that lists them all (field, value, fix).
    const frugal::model::Model model = frugal::model::Model::load(path);
    std::printf("%s: %s, nq %d, nv %d, %d joints (%zu servoed, %zu passive, %zu mimic), %.1f kg, %zu contact points\n",
                model.description().name.c_str(), model.description().model_path.c_str(), model.nq(), model.nv(),
                model.nj(), model.servoed_joints().size(), model.passive_joints().size(),
                model.mimic_joints().size(), model.total_mass(), model.contact_points().size());

    frugal::sim::Simulator robot(model.description());
    robot.reset_to_nominal();
    frugal::control::WholeBodyController controller(model, frugal::control::ControllerConfig{});
    controller.reset(robot.q(), robot.v());
    const int steps_per_period = static_cast<int>(std::lround(1 / (200 * robot.timestep())));
    int failures = 0;
    for (int k = 0; k < 200; ++k) {  // 1 s at 200 Hz, every task holding the initial state
      const auto& out = controller.step(robot.q(), robot.v());
      failures += out.qp_failed ? 1 : 0;
      robot.set_servo_reference(out.servo);
      for (int i = 0; i < steps_per_period; ++i) robot.step();
      if (robot.fallen()) {
        std::printf("fell at t = %.3f s\n", robot.time());
        return 1;
      }
    }
    std::printf("stood %.1f s, %d failed QPs\n", robot.time(), failures);
    return failures == 0 ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 2;
  }
}

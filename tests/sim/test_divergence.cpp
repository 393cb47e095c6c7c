// MuJoCo's warnings are read after every physics step: a push that makes the accelerations blow up
// (MuJoCo then resets the state to qpos0 and its clock to 0, silently) is reported as a divergence,
// at the time of the step on the simulator's own clock.
#include <gtest/gtest.h>

#include <cmath>

#include "model/robot_description.hpp"
#include "sim/simulator.hpp"

using frugal::sim::Push;
using frugal::sim::Simulator;

namespace {

const frugal::model::RobotDescription& robot() {
  static const auto d = frugal::model::load_robot_description(frugal::model::default_robot_path());
  return d;
}

}  // namespace

TEST(SimulatorDivergence, AHugePushIsADivergenceAtItsTime) {
  for (const double force : {1e7, 1e8}) {
    Simulator sim(robot());
    sim.add_push(Push{Eigen::Vector3d(0, force, 0), 0.2, 0.1, ""});
    int steps = 0;
    while (!sim.diverged() && steps < 1000) {
      sim.step();
      ++steps;
    }
    ASSERT_TRUE(sim.diverged()) << force << " N";
    EXPECT_GE(sim.divergence_time(), 0.2) << force << " N";
    EXPECT_LT(sim.divergence_time(), 0.3) << force << " N";
    EXPECT_NEAR(sim.divergence_time(), steps * sim.timestep(), 1e-9);
    EXPECT_NEAR(sim.time(), steps * sim.timestep(), 1e-9) << "the clock must not follow MuJoCo's reset";
    EXPECT_FALSE(sim.divergence().empty());
    EXPECT_TRUE(sim.divergence().find("QACC") != std::string::npos ||
                sim.divergence().find("contact buffer full") != std::string::npos)
        << sim.divergence();
    sim.reset_to_nominal();
    EXPECT_FALSE(sim.diverged());
    EXPECT_EQ(sim.divergence_time(), -1);
    EXPECT_EQ(sim.divergence(), "");
  }
}

TEST(SimulatorDivergence, StandingAndAModeratePushAreNot) {
  Simulator sim(robot());
  sim.add_push(Push{Eigen::Vector3d(0, 50, 0), 0.2, 0.1, ""});
  for (int i = 0; i < 1000; ++i) sim.step();
  EXPECT_FALSE(sim.diverged());
  EXPECT_NEAR(sim.time(), 1.0, 1e-9);
}

// The dynamic simulation: the robot stands on its servos, pushes behave, the state convention holds,
// the servo law is exactly τ = clamp(kp e + kv ė + τ_ff), step() does not allocate, and MuJoCo's
// divergence is reported.
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <Eigen/Geometry>
#include <cmath>

#include "common/no_malloc.hpp"
#include "model/robot_description.hpp"
#include "sim/sim_impl.hpp"
#include "sim/simulator.hpp"

FRUGAL_DEFINE_ALLOCATION_COUNTER
FRUGAL_DEFINE_MALLOC_COUNTER

using frugal::sim::Push;
using frugal::sim::Simulator;

namespace {

const frugal::model::RobotDescription& robot() {
  static const auto d = frugal::model::load_robot_description(frugal::model::default_robot_path());
  return d;
}

void run(Simulator& sim, double seconds) {
  const int n = static_cast<int>(std::lround(seconds / sim.timestep()));
  for (int i = 0; i < n; ++i) sim.step();
}

}  // namespace

TEST(Simulator, Dimensions) {
  Simulator sim(robot());
  EXPECT_EQ(sim.nj(), 42);
  EXPECT_EQ(sim.nq(), 49);
  EXPECT_EQ(sim.nv(), 48);
  EXPECT_DOUBLE_EQ(sim.timestep(), 0.001);
  EXPECT_EQ(sim.time(), 0);
  EXPECT_EQ(sim.q().size(), 49);
  EXPECT_EQ(sim.applied_torque().size(), 42);
}

TEST(Simulator, NominalStateHasSolesOnTheFloor) {
  Simulator sim(robot());
  const auto corners = sim.contact_points();
  ASSERT_EQ(corners.size(), 8u);
  for (const auto& c : corners) EXPECT_NEAR(c.z(), 0, 1e-9);
  EXPECT_NEAR(sim.q()[2], 0.85, 0.02);  // pelvis height
  EXPECT_TRUE(sim.v().isZero());
  EXPECT_FALSE(sim.fallen());
}

// With constant references at the nominal posture the robot stands for 10 s: pelvis within 2 cm
// of its initial height, no sole corner sliding more than 1 mm.
TEST(Simulator, StandsForTenSeconds) {
  Simulator sim(robot());
  const double z0 = sim.q()[2];
  const auto c0 = sim.contact_points();
  double max_dz = 0, max_slide = 0;
  for (int k = 0; k < 100; ++k) {  // check every 0.1 s
    run(sim, 0.1);
    ASSERT_FALSE(sim.fallen()) << "at t = " << sim.time();
    max_dz = std::max(max_dz, std::abs(sim.q()[2] - z0));
    const auto c = sim.contact_points();
    for (size_t i = 0; i < c.size(); ++i) max_slide = std::max(max_slide, (c[i] - c0[i]).head<2>().norm());
  }
  EXPECT_NEAR(sim.time(), 10.0, 1e-9);
  EXPECT_LT(max_dz, 0.02);
  EXPECT_LT(max_slide, 1e-3);
  EXPECT_LT(sim.v().norm(), 1e-2);  // at rest
  RecordProperty("max_pelvis_dz_m", std::to_string(max_dz));
  RecordProperty("max_sole_slide_m", std::to_string(max_slide));
}

TEST(Simulator, ModeratePushIsRejectedHugePushTopples) {
  // Stiff servos alone (no balance controller) absorb pushes of about 10 N·s (8 N·s forward and 10 N·s sideways here).
  for (const Eigen::Vector3d f : {Eigen::Vector3d(80, 0, 0), Eigen::Vector3d(0, -100, 0)}) {
    Simulator sim(robot());
    const auto c0 = sim.contact_points();
    sim.add_push({f, 0.5, 0.1, ""});  // on the torso
    run(sim, 3.0);
    EXPECT_FALSE(sim.fallen()) << f.transpose();
    EXPECT_NEAR(sim.q()[2], sim.nominal_q()[2], 0.02);
    const auto c = sim.contact_points();  // the feet stayed where they were
    for (size_t i = 0; i < c.size(); ++i) EXPECT_LT((c[i] - c0[i]).norm(), 5e-3) << f.transpose() << " corner " << i;
  }
  {
    Simulator sim(robot());
    sim.add_push({Eigen::Vector3d(0, 1500, 0), 0.2, 0.2, "torso"});  // 300 N·s sideways
    run(sim, 3.0);
    EXPECT_TRUE(sim.fallen());
  }
}

// With the height criterion disabled, a fall is still detected: by a body other than a foot touching the floor.
TEST(Simulator, FallDetectedByFloorContact) {
  auto description = robot();
  description.fall_height_m = -1;
  Simulator sim(description);
  sim.add_push({Eigen::Vector3d(1500, 0, 0), 0.1, 0.2, ""});
  double t_fallen = -1;
  for (int i = 0; i < 3000 && t_fallen < 0; ++i) {
    sim.step();
    if (sim.fallen()) t_fallen = sim.time();
  }
  ASSERT_GT(t_fallen, 0.1);
  EXPECT_LT(sim.q()[2], 0.75);  // well below standing (0.85 m) when the first non-foot body (a hand) hits the floor
  sim.reset_to_nominal();
  EXPECT_FALSE(sim.fallen());
}

TEST(Simulator, PushForceActsOnlyDuringItsWindow) {
  Simulator sim(robot());
  const int torso = mj_name2id(sim.impl().m, mjOBJ_BODY, "torso");
  sim.add_push({Eigen::Vector3d(10, -20, 5), 0.0105, 0.002, ""});
  const double* f = sim.impl().d->xfrc_applied + 6 * torso;
  run(sim, 0.010);  // last step started at t = 0.009: before the window
  EXPECT_EQ(f[0], 0);
  sim.step();  // starts at 0.010 < 0.0105
  EXPECT_EQ(f[0], 0);
  sim.step();  // starts at 0.011: inside
  EXPECT_EQ(f[0], 10);
  EXPECT_EQ(f[1], -20);
  EXPECT_EQ(f[2], 5);
  sim.step();  // 0.012: inside
  sim.step();  // 0.013: after
  EXPECT_EQ(f[0], 0);
  EXPECT_THROW(sim.add_push({Eigen::Vector3d(1, 0, 0), 0, 1, "no_such_body"}), std::invalid_argument);
}

// The servo law, read back from what MuJoCo applied: τ = clamp(kp (q^u − q) + kv (q̇^u − q̇) + τ_ff).
TEST(Simulator, ServoLawAndClamp) {
  Simulator sim(robot());
  const auto& s = sim.impl();
  Eigen::VectorXd q_ref = sim.q().tail(42), v_ref = Eigen::VectorXd::Zero(42), ff = Eigen::VectorXd::Zero(42);
  const int knee = 3, wrist = 23;  // l_knee, l_wrist_pitch (MJCF order)
  ASSERT_STREQ(mj_id2name(s.m, mjOBJ_JOINT, s.m->actuator_trnid[2 * s.joint_actuator[knee]]), "l_knee");
  ASSERT_STREQ(mj_id2name(s.m, mjOBJ_JOINT, s.m->actuator_trnid[2 * s.joint_actuator[wrist]]), "l_wrist_pitch");
  q_ref[knee] += 0.01;   // 30 N·m with kp 3000, within the 100 N·m limit
  v_ref[wrist] = 0.5;
  ff[wrist] = 1.5;
  q_ref[0] += 1.0;       // hip yaw: 3000 N·m asked, clamped to 35
  sim.set_references(q_ref, v_ref);
  sim.set_feedforward(ff);
  const Eigen::VectorXd q = sim.q(), v = sim.v();
  sim.step();
  const auto spec_knee = robot().joint("l_knee"), spec_wrist = robot().joint("l_wrist_pitch");
  EXPECT_NEAR(sim.applied_torque()[knee], spec_knee.kp * (q_ref[knee] - q[7 + knee]) + spec_knee.kv * (0 - v[6 + knee]), 1e-9);
  EXPECT_NEAR(sim.applied_torque()[wrist], spec_wrist.kp * (q_ref[wrist] - q[7 + wrist]) + spec_wrist.kv * 0.5 + 1.5, 1e-9);
  EXPECT_DOUBLE_EQ(sim.applied_torque()[0], robot().joint("l_hip_yaw").torque_limit);
  // MuJoCo applied exactly these torques as actuator forces on the joints' dofs.
  for (int j = 0; j < 42; ++j) EXPECT_NEAR(s.d->qfrc_actuator[s.layout.joint_qvel[j]], sim.applied_torque()[j], 1e-9) << j;
}

TEST(Simulator, MisuseThrows) {
  Simulator sim(robot());
  EXPECT_THROW(sim.set_references(Eigen::VectorXd::Zero(41), Eigen::VectorXd::Zero(42)), std::invalid_argument);
  Eigen::VectorXd bad = Eigen::VectorXd::Zero(42);
  bad[5] = NAN;
  EXPECT_THROW(sim.set_references(Eigen::VectorXd::Zero(42), bad), std::invalid_argument);
  EXPECT_THROW(sim.set_feedforward(bad), std::invalid_argument);
  Eigen::VectorXd q = sim.nominal_q();
  q[3] = 2;  // not a unit quaternion
  EXPECT_THROW(sim.reset(q, Eigen::VectorXd::Zero(48)), std::invalid_argument);
  EXPECT_THROW(sim.reset(sim.nominal_q(), Eigen::VectorXd::Zero(47)), std::invalid_argument);
  EXPECT_THROW(Simulator(robot(), {0.01, 0.9}), std::invalid_argument);  // 10 ms: the stiff servos would blow up
  EXPECT_THROW(Simulator(robot(), {-1, 0.9}), std::invalid_argument);
  auto typo = robot();
  typo.joint_groups["left_arm"].push_back("l_elbow_pich");
  try {
    Simulator bad(typo);
    ADD_FAILURE() << "no error for an unknown joint in a group";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("l_elbow_pich"), std::string::npos) << e.what();
  }
}

TEST(Simulator, ResetRestoresStateAndTime) {
  Simulator sim(robot());
  run(sim, 0.05);
  EXPECT_GT(sim.time(), 0);
  Eigen::VectorXd v = Eigen::VectorXd::Zero(48);
  v[6 + 30] = 0.2;
  sim.reset(sim.nominal_q(), v);
  EXPECT_EQ(sim.time(), 0);
  EXPECT_EQ(sim.q(), sim.nominal_q());
  EXPECT_EQ(sim.v(), v);
}

TEST(Simulator, StepDoesNotAllocate) {
  Simulator sim(robot());
  sim.add_push({Eigen::Vector3d(30, 0, 0), 0.0, 0.05, ""});
  Eigen::VectorXd q_ref = sim.q().tail(42), v_ref = Eigen::VectorXd::Zero(42);
  sim.step();
  frugal::testing::NoMallocScope scope;
  for (int i = 0; i < 200; ++i) {
    if (i % 5 == 0) sim.set_references(q_ref, v_ref);  // the controller's 200 Hz update
    sim.step();
  }
  EXPECT_EQ(scope.allocations(), 0);
}

// MuJoCo's warnings are read after every physics step: a push that makes the accelerations blow up
// (MuJoCo then resets the state to qpos0 and its clock to 0, silently) is reported as a divergence,
// at the time of the step on the simulator's own clock.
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

// The dynamic simulation: the robot stands on its servos, pushes behave, the state convention holds,
// the servo law is exactly τ = clamp(kp e + kv ė + τ_ff), step() does not allocate, and MuJoCo's
// divergence is reported.
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <string>

#include "common/no_malloc.hpp"
#include "model/model.hpp"
#include "model/robot_description.hpp"
#include "sim/sim_impl.hpp"
#include "sim/simulator.hpp"

FRUGAL_DEFINE_ALLOCATION_COUNTER
FRUGAL_DEFINE_MALLOC_COUNTER

using frugal::sim::Push;
using frugal::sim::Simulator;
namespace model = frugal::model;

namespace {

const frugal::model::RobotDescription& robot() {
  static const auto d = frugal::model::load_robot_description(frugal::model::default_robot_path());
  return d;
}

// The controller's view of the same robot, for the joints' gains and kinds.
const frugal::model::Model& humanoid_model() {
  static const auto m = frugal::model::Model::load(frugal::model::default_robot_path());
  return m;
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

// The servo law, read back from what MuJoCo applied: τ = clamp(kp (q^u − q) + kv (q̇^u − q̇) + τ_ff),
// as generalized forces on the joints' dofs (the MJCF's motors stay idle).
TEST(Simulator, ServoLawAndClamp) {
  Simulator sim(robot());
  const auto& s = sim.impl();
  const auto& joints = humanoid_model().joints();
  Eigen::VectorXd q_ref = sim.q().tail(42), v_ref = Eigen::VectorXd::Zero(42), ff = Eigen::VectorXd::Zero(42);
  const int knee = 3, wrist = 23;  // l_knee, l_wrist_pitch (MJCF order)
  ASSERT_EQ(joints[knee].name, "l_knee");
  ASSERT_EQ(joints[wrist].name, "l_wrist_pitch");
  q_ref[knee] += 0.01;   // 30 N·m with kp 3000, within the 100 N·m limit
  v_ref[wrist] = 0.5;
  ff[wrist] = 1.5;
  q_ref[0] += 1.0;       // hip yaw: 3000 N·m asked, clamped to 35
  sim.set_servo_reference(model::ServoReference::hold(q_ref, v_ref, ff));
  const Eigen::VectorXd q = sim.q(), v = sim.v();
  sim.step();
  EXPECT_NEAR(sim.applied_torque()[knee], joints[knee].kp * (q_ref[knee] - q[7 + knee]) + joints[knee].kv * (0 - v[6 + knee]), 1e-9);
  EXPECT_NEAR(sim.applied_torque()[wrist], joints[wrist].kp * (q_ref[wrist] - q[7 + wrist]) + joints[wrist].kv * 0.5 + 1.5, 1e-9);
  EXPECT_DOUBLE_EQ(sim.applied_torque()[0], joints[0].torque_limit);
  EXPECT_EQ(joints[0].torque_limit, 35);
  for (int j = 0; j < 42; ++j) {
    EXPECT_EQ(s.d->qfrc_applied[s.layout.joint_qvel[j]], sim.applied_torque()[j]) << j;
    EXPECT_EQ(s.d->qfrc_actuator[s.layout.joint_qvel[j]], 0) << j;
  }
}

// The servo reads the period's reference at the start of every physics step: at s = i·h into the
// period for a servo-rate reference (and at most at s = T after it), at hold_s for a held one.
TEST(Simulator, ServoSamplesEveryStep) {
  Simulator sim(robot());
  const double h = sim.timestep();
  const int steps = 5;
  model::ServoReference r(42);
  r.q0 = sim.q().tail(42);
  r.v0.setConstant(0.05);
  r.qdd.setLinSpaced(42, -2.0, 2.0);
  r.tau_ff.setConstant(0.25);
  r.period_s = steps * h;
  const auto& joints = humanoid_model().joints();
  Eigen::VectorXd kp(42), kv(42), limit(42);
  for (int j = 0; j < 42; ++j) {
    kp[j] = joints[j].kp;
    kv[j] = joints[j].kv;
    limit[j] = joints[j].torque_limit;
  }
  for (const auto sampling : {model::ServoReference::Sampling::ServoRate, model::ServoReference::Sampling::Held}) {
    sim.reset_to_nominal();
    r.sampling = sampling;
    r.hold_s = 0.4 * r.period_s;
    sim.set_servo_reference(r);
    for (int i = 0; i < steps + 3; ++i) {  // three steps past the period's end
      const Eigen::VectorXd q = sim.q().tail(42), v = sim.v().tail(42);
      const double s = sampling == model::ServoReference::Sampling::Held ? r.hold_s : std::min(i * h, r.period_s);
      const Eigen::VectorXd q_u = r.q0 + r.v0 * s + 0.5 * r.qdd * s * s, v_u = r.v0 + r.qdd * s;
      sim.step();
      const Eigen::VectorXd expected =
          (kp.cwiseProduct(q_u - q) + kv.cwiseProduct(v_u - v) + r.tau_ff).cwiseMax(-limit).cwiseMin(limit);
      EXPECT_LT((sim.applied_torque() - expected).cwiseAbs().maxCoeff(), 1e-9) << "step " << i;
    }
  }
  // The reference set is the one the servos read.
  EXPECT_EQ(sim.servo_reference().qdd, r.qdd);
}

TEST(Simulator, MisuseThrows) {
  Simulator sim(robot());
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(42);
  EXPECT_THROW(sim.set_servo_reference(model::ServoReference::hold(Eigen::VectorXd::Zero(41), zero, zero)),
               std::invalid_argument);
  Eigen::VectorXd bad = zero;
  bad[5] = NAN;
  EXPECT_THROW(sim.set_servo_reference(model::ServoReference::hold(zero, bad, zero)), std::invalid_argument);
  EXPECT_THROW(sim.set_servo_reference(model::ServoReference::hold(zero, zero, bad)), std::invalid_argument);
  model::ServoReference late(42);
  late.period_s = -1;
  EXPECT_THROW(sim.set_servo_reference(late), std::invalid_argument);
  Eigen::VectorXd q = sim.nominal_q();
  q[3] = 2;  // not a unit quaternion
  EXPECT_THROW(sim.reset(q, Eigen::VectorXd::Zero(48)), std::invalid_argument);
  EXPECT_THROW(sim.reset(sim.nominal_q(), Eigen::VectorXd::Zero(47)), std::invalid_argument);
  EXPECT_THROW(Simulator(robot(), {-1, 0.9}), std::invalid_argument);
  auto typo = robot();
  typo.joint_groups["left_arm"].push_back("l_elbow_pich");
  try {
    Simulator bad(typo);
    ADD_FAILURE() << "no error for an unknown joint in a group";
  } catch (const frugal::model::DescriptionError& e) {
    EXPECT_NE(std::string(e.what()).find("unknown joint \"l_elbow_pich\""), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("humanoid/robot.json"), std::string::npos) << e.what();
  }
}

// 10 ms: the stiff servos would blow up. The error names the file, the joint, the gain and the ways out.
TEST(Simulator, ServoTooStiffForItsStep) {
  try {
    Simulator sim(robot(), {0.01, 0.9});
    ADD_FAILURE() << "no error";
  } catch (const frugal::model::DescriptionError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("humanoid/robot.json"), std::string::npos) << msg;
    EXPECT_NE(msg.find("field \"joints.@legs.kp\": joint \"l_hip_yaw\": kp = 3000 N·m/rad is too stiff for the physics step h = 0.01 s"),
              std::string::npos) << msg;
    EXPECT_NE(msg.find("raise the joint's armature to ≥"), std::string::npos) << msg;
    EXPECT_NE(msg.find("or use a physics step ≤"), std::string::npos) << msg;
    bool kv = false;
    for (const auto& p : e.problems()) kv = kv || p.field == "joints.@legs.kv";
    EXPECT_TRUE(kv) << msg;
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

// The floor's measured wrench on each foot: standing, the two carry the weight, each about half,
// each centre of pressure under its own sole and the total one under the CoM; in the air, nothing.
TEST(Simulator, FootWrenchesCarryTheWeight) {
  Simulator sim(robot());
  run(sim, 0.5);
  const frugal::sim::FootWrench l = sim.foot_wrench(frugal::sim::FootSide::left),
                                r = sim.foot_wrench(frugal::sim::FootSide::right);
  const double weight = humanoid_model().total_mass() * 9.81;
  EXPECT_TRUE(l.in_contact() && r.in_contact());
  EXPECT_NEAR((l.force_N + r.force_N).z(), weight, 0.01 * weight);
  EXPECT_LT((l.force_N + r.force_N).head<2>().norm(), 0.01 * weight);
  EXPECT_NEAR(l.force_N.z(), 0.5 * weight, 0.2 * weight);
  const auto corners = sim.contact_points();  // left 4, right 4
  for (int foot = 0; foot < 2; ++foot) {
    const Eigen::Vector2d cop = frugal::sim::centre_of_pressure(foot == 0 ? l : r, 0.0);
    Eigen::Vector2d lo = corners[4 * foot].head<2>(), hi = lo;
    for (int i = 0; i < 4; ++i) {
      lo = lo.cwiseMin(corners[4 * foot + i].head<2>());
      hi = hi.cwiseMax(corners[4 * foot + i].head<2>());
    }
    EXPECT_TRUE((cop.array() > lo.array()).all() && (cop.array() < hi.array()).all()) << foot << ": " << cop.transpose();
  }
  frugal::sim::FootWrench both;
  both.force_N = l.force_N + r.force_N;
  both.moment_Nm = l.moment_Nm + r.moment_Nm;
  model::Data data(humanoid_model());
  model::compute_terms(humanoid_model(), data, sim.q(), sim.v());
  EXPECT_LT((frugal::sim::centre_of_pressure(both, 0.0) - data.com.head<2>()).norm(), 0.005);  // at rest

  Eigen::VectorXd q = sim.nominal_q();
  q[2] += 0.1;
  sim.reset(q, Eigen::VectorXd::Zero(sim.nv()));
  sim.step();
  EXPECT_FALSE(sim.foot_wrench(frugal::sim::FootSide::left).in_contact());
  EXPECT_EQ(sim.foot_wrench(frugal::sim::FootSide::right).force_N, Eigen::Vector3d::Zero());
  EXPECT_TRUE(frugal::sim::centre_of_pressure(sim.foot_wrench(frugal::sim::FootSide::right), 0.0).hasNaN());
}

TEST(Simulator, StepDoesNotAllocate) {
  Simulator sim(robot());
  sim.add_push({Eigen::Vector3d(30, 0, 0), 0.0, 0.05, ""});
  model::ServoReference reference(42);
  reference.q0 = sim.q().tail(42);
  reference.qdd.setConstant(0.1);
  reference.period_s = 0.005;
  sim.step();
  frugal::testing::NoMallocScope scope;
  for (int i = 0; i < 200; ++i) {
    if (i % 5 == 0) sim.set_servo_reference(reference);  // the controller's 200 Hz update
    sim.step();
    if (sim.foot_wrench(frugal::sim::FootSide::left).contacts < 0) ADD_FAILURE();
  }
  EXPECT_EQ(scope.allocations(), 0);
}

// ---------------------------------------------------------------------------------------------
// The second robot: a URDF with mimic grippers and passive toes, no actuators, no floor, no sites.

namespace {

std::string kid_path() { return std::string(FRUGAL_SOURCE_DIR) + "/models/kid/robot.json"; }
const frugal::model::RobotDescription& kid() {
  static const auto d = frugal::model::load_robot_description(kid_path());
  return d;
}
const frugal::model::Model& kid_model() {
  static const auto m = frugal::model::Model::load(kid_path());
  return m;
}

// Largest |q_f − (offset + multiplier q_driver)| over the mimic followers.
double mimic_residual(const Simulator& sim) {
  double r = 0;
  for (int k : kid_model().mimic_joints()) {
    const auto& f = kid_model().joints()[k];
    r = std::max(r, std::abs(sim.q()[f.q_index] - (f.offset + f.multiplier * sim.q()[kid_model().joints()[f.driver].q_index])));
  }
  return r;
}

}  // namespace

TEST(Kid, SimulatorBuildsFromTheUrdf) {
  Simulator sim(kid());
  EXPECT_EQ(sim.nj(), 36);
  EXPECT_EQ(sim.nq(), 43);
  EXPECT_EQ(sim.nv(), 42);
  EXPECT_EQ(sim.impl().m->nu, 0);  // no actuators: frugal's servo torques go through qfrc_applied
  EXPECT_EQ(sim.impl().m->neq, 6);
  EXPECT_EQ(sim.contact_points().size(), 8u);
  for (const auto& c : sim.contact_points()) EXPECT_NEAR(c.z(), 0, 1e-9);
  EXPECT_FALSE(sim.fallen());
  EXPECT_LT(mimic_residual(sim), 1e-12);
  EXPECT_EQ(sim.nominal_q(), kid_model().nominal_q());  // the model's posture is already on the floor
}

// The simulator alone, PD servos holding the nominal posture: the kid stands for 2 s, on its soles,
// its passive toes and mimic followers without torque.
TEST(Kid, StandsTwoSecondsOnItsServos) {
  Simulator sim(kid());
  const auto& joints = kid_model().joints();
  const Eigen::VectorXd q0 = sim.q();
  const auto c0 = sim.contact_points();
  double max_dz = 0, max_slide = 0, max_tilt = 0, max_idle_torque = 0;
  for (int k = 0; k < 200; ++k) {
    run(sim, 0.01);
    ASSERT_FALSE(sim.fallen()) << "at t = " << sim.time();
    max_dz = std::max(max_dz, std::abs(sim.q()[2] - q0[2]));
    const Eigen::Quaterniond quat(sim.q()[3], sim.q()[4], sim.q()[5], sim.q()[6]);
    max_tilt = std::max(max_tilt, std::acos(std::clamp((quat.toRotationMatrix() * Eigen::Vector3d::UnitZ()).z(), -1.0, 1.0)));
    const auto c = sim.contact_points();
    for (size_t i = 0; i < c.size(); ++i) max_slide = std::max(max_slide, (c[i] - c0[i]).head<2>().norm());
    for (int j = 0; j < sim.nj(); ++j)
      if (joints[j].kind != frugal::model::JointKind::servoed) {
        max_idle_torque = std::max(max_idle_torque, std::abs(sim.applied_torque()[j]));
        max_idle_torque = std::max(max_idle_torque, std::abs(sim.impl().d->qfrc_applied[joints[j].v_index]));
      }
  }
  EXPECT_NEAR(sim.time(), 2.0, 1e-9);
  EXPECT_LT(max_dz, 0.02);
  EXPECT_LT(max_tilt, 0.05);
  EXPECT_LT(max_slide, 1e-3);
  EXPECT_EQ(max_idle_torque, 0);
  EXPECT_LT(mimic_residual(sim), 2e-3);
  for (const char* toe : {"l_toe", "r_toe"}) {  // the floor and the upper limit hold the passive toes flat
    const auto& j = joints[kid_model().joint_index(toe)];
    EXPECT_LT(std::abs(sim.q()[j.q_index]), 0.02) << toe;
  }
  RecordProperty("max_pelvis_dz_m", std::to_string(max_dz));
  RecordProperty("max_tilt_rad", std::to_string(max_tilt));
}

// The grippers open and close on their drivers' servos alone; the joint equalities carry the
// followers (a mimic of a mimic included). Without them (disabled) the followers do not follow.
TEST(Kid, MimicCouplingHoldsInSimulation) {
  const auto& joints = kid_model().joints();
  const int l_grip = kid_model().joint_index("l_grip"), r_grip = kid_model().joint_index("r_grip");
  auto run_grippers = [&](bool equalities) {
    Simulator sim(kid());
    if (!equalities) sim.impl().m->opt.disableflags |= mjDSBL_EQUALITY;
    model::ServoReference r = model::ServoReference::hold(sim.q().tail(sim.nj()), Eigen::VectorXd::Zero(sim.nj()),
                                                          Eigen::VectorXd::Zero(sim.nj()));
    double residual = 0, moved = 0;
    for (int i = 0; i < 1500; ++i) {
      const double t = sim.time();
      r.q0[l_grip] = 0.3 + 0.3 * std::sin(2 * M_PI * t);  // −0.2 … 0.8 is its range
      r.q0[r_grip] = 0.3 - 0.3 * std::sin(2 * M_PI * t);
      r.v0[l_grip] = 0.6 * M_PI * std::cos(2 * M_PI * t);
      r.v0[r_grip] = -r.v0[l_grip];
      sim.set_servo_reference(r);
      sim.step();
      if (t > 0.1) residual = std::max(residual, mimic_residual(sim));
      moved = std::max(moved, std::abs(sim.q()[joints[l_grip].q_index] - 0.3));
    }
    EXPECT_FALSE(sim.fallen());
    EXPECT_GT(moved, 0.2);  // the drivers did move
    return residual;
  };
  const double with = run_grippers(true), without = run_grippers(false);
  EXPECT_LT(with, 3e-3);
  EXPECT_GT(without, 0.1);
  RecordProperty("mimic_residual_rad", std::to_string(with));
}

TEST(Kid, StepDoesNotAllocate) {
  Simulator sim(kid());
  const model::ServoReference hold = model::ServoReference::hold(
      sim.q().tail(sim.nj()), Eigen::VectorXd::Zero(sim.nj()), Eigen::VectorXd::Zero(sim.nj()));
  sim.step();
  frugal::testing::NoMallocScope scope;
  for (int i = 0; i < 100; ++i) {
    if (i % 5 == 0) sim.set_servo_reference(hold);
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

// frugal's state convention against MuJoCo 2.2.2's own quantities: the free joint's qvel is
// [linear velocity of the base origin in the world frame; angular velocity in the base frame],
// and frugal joint j is the j-th hinge (q index 7 + j, v index 6 + j) for the shipped humanoid.
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <Eigen/Geometry>
#include <random>

#include "model/robot_description.hpp"
#include "sim/convert.hpp"
#include "sim/sim_impl.hpp"
#include "sim/simulator.hpp"

using frugal::sim::Simulator;

namespace {
const frugal::model::RobotDescription& robot() {
  static const auto d = frugal::model::load_robot_description(frugal::model::default_robot_path());
  return d;
}

// A random state away from the nominal one: rotated base, moving base and joints.
void random_state(const Simulator& sim, unsigned seed, Eigen::VectorXd& q, Eigen::VectorXd& v) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  q = sim.nominal_q();
  Eigen::Quaterniond r(Eigen::AngleAxisd(0.7, Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized()));
  q[3] = r.w(), q[4] = r.x(), q[5] = r.y(), q[6] = r.z();
  for (int i = 7; i < q.size(); ++i) q[i] += 0.2 * u(rng);
  v.resize(sim.nv());
  for (int i = 0; i < v.size(); ++i) v[i] = u(rng);
}
}  // namespace

TEST(Convert, ShippedLayoutIsTheDocumentedOne) {
  Simulator sim(robot());
  const auto& L = sim.impl().layout;
  EXPECT_EQ(L.base_qpos, 0);
  EXPECT_EQ(L.base_qvel, 0);
  ASSERT_EQ(L.nj(), 42);
  const mjModel* m = sim.impl().m;
  int hinge = 0;
  for (int jid = 0; jid < m->njnt; ++jid) {
    if (m->jnt_type[jid] != mjJNT_HINGE) continue;
    EXPECT_EQ(L.joint_qpos[hinge], 7 + hinge);
    EXPECT_EQ(L.joint_qvel[hinge], 6 + hinge);
    EXPECT_EQ(m->jnt_qposadr[jid], L.joint_qpos[hinge]);
    ++hinge;
  }
  EXPECT_EQ(hinge, 42);
}

TEST(Convert, RoundTripWithPermutedLayout) {
  // A made-up layout (free joint last, joints shuffled) to show the conversion uses addresses, not order.
  frugal::sim::StateLayout L;
  L.base_qpos = 3;
  L.base_qvel = 3;
  L.joint_qpos = {1, 0, 2};
  L.joint_qvel = {2, 1, 0};
  Eigen::VectorXd q(10), v(9), q2(10), v2(9);
  q.setLinSpaced(1, 10);
  v.setLinSpaced(-4, 4);
  double qpos[10] = {}, qvel[9] = {};
  frugal::sim::to_mujoco(L, q, v, qpos, qvel);
  EXPECT_EQ(qpos[3 + 0], q[0]);
  EXPECT_EQ(qpos[3 + 3], q[3]);  // quaternion w stays w
  EXPECT_EQ(qpos[1], q[7]);
  EXPECT_EQ(qvel[0], v[8]);
  frugal::sim::to_frugal(L, qpos, qvel, q2, v2);
  EXPECT_EQ(q2, q);
  EXPECT_EQ(v2, v);
}

// The base twist as MuJoCo computes it in mj_forward (cvel: [ω; v at the subtree CoM], world axes)
// must match frugal's reading of qvel: ω_world = R ω_base, and ṗ_origin = v_world.
TEST(Convert, FreeJointVelocityMatchesBodyTwist) {
  Simulator sim(robot());
  const mjModel* m = sim.impl().m;
  mjData* d = mj_makeData(m);
  const int base = sim.impl().base_body;
  for (unsigned seed = 1; seed <= 5; ++seed) {
    Eigen::VectorXd q, v;
    random_state(sim, seed, q, v);
    frugal::sim::to_mujoco(sim.impl().layout, q, v, d->qpos, d->qvel);
    mj_forward(m, d);
    const Eigen::Matrix3d R = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(d->xmat + 9 * base);
    const Eigen::Vector3d w_world = Eigen::Map<const Eigen::Vector3d>(d->cvel + 6 * base);
    const Eigen::Vector3d v_com = Eigen::Map<const Eigen::Vector3d>(d->cvel + 6 * base + 3);
    const Eigen::Vector3d p = Eigen::Map<const Eigen::Vector3d>(d->xpos + 3 * base);
    const Eigen::Vector3d c = Eigen::Map<const Eigen::Vector3d>(d->subtree_com + 3 * m->body_rootid[base]);
    EXPECT_LT((w_world - R * v.segment<3>(3)).norm(), 1e-12) << "angular velocity is not in the base frame";
    EXPECT_LT((v_com + w_world.cross(p - c) - v.head<3>()).norm(), 1e-12) << "linear velocity is not the world-frame origin velocity";
  }
  mj_deleteData(d);
}

// Independent of MuJoCo's velocity quantities: integrate one tiny physics step without gravity
// and compare the pose change with the convention: Δp ≈ v_world dt, Rᵀ R' ≈ exp([ω_base]× dt).
TEST(Convert, FreeJointVelocityMatchesPoseChange) {
  Simulator sim(robot());
  mjModel* m = mj_copyModel(nullptr, sim.impl().m);
  m->opt.timestep = 1e-7;
  m->opt.gravity[2] = 0;
  m->opt.disableflags |= mjDSBL_CONTACT;
  mjData* d = mj_makeData(m);
  Eigen::VectorXd q, v, q1(sim.nq()), v1(sim.nv());
  random_state(sim, 42, q, v);
  q[2] += 1.0;  // in the air
  frugal::sim::to_mujoco(sim.impl().layout, q, v, d->qpos, d->qvel);
  mj_step(m, d);
  frugal::sim::to_frugal(sim.impl().layout, d->qpos, d->qvel, q1, v1);
  const double dt = m->opt.timestep;
  const Eigen::Quaterniond r0(q[3], q[4], q[5], q[6]), r1(q1[3], q1[4], q1[5], q1[6]);
  const Eigen::AngleAxisd body_rot(r0.inverse() * r1), world_rot(r1 * r0.inverse());
  const Eigen::Vector3d w_body_fd = body_rot.angle() * body_rot.axis() / dt;
  const Eigen::Vector3d w_world_fd = world_rot.angle() * world_rot.axis() / dt;
  EXPECT_LT((w_body_fd - v.segment<3>(3)).norm(), 1e-4 * v.segment<3>(3).norm());
  EXPECT_GT((w_world_fd - v.segment<3>(3)).norm(), 0.1);  // the rotation used tells the frames apart
  EXPECT_LT(((q1.head<3>() - q.head<3>()) / dt - v.head<3>()).norm(), 1e-4 * v.head<3>().norm());
  EXPECT_LT(((q1.tail(42) - q.tail(42)) / dt - v.tail(42)).norm(), 1e-4 * v.tail(42).norm());
  mj_deleteData(d);
  mj_deleteModel(m);
}

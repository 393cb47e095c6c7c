// Kinematics and dynamics of frugal::model against finite differences and independent MuJoCo
// computations (mj_forward, mj_jacSite, mj_jacSubtreeCom, mj_inverse, mj_objectVelocity), on the
// shipped humanoid and on the small test robot.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <cmath>
#include <random>

#include "model/fixtures.hpp"
#include "model/model.hpp"
#include "model/mujoco_impl.hpp"

namespace frugal::model::testing {
namespace {

constexpr double kFdStep = 1e-5;   // central differences: truncation ~h², rounding ~ε/h
constexpr double kFdTol = 1e-6;    // relative

double relative_error(const Eigen::MatrixXd& approx, const Eigen::MatrixXd& exact) {
  return (approx - exact).norm() / std::max(exact.norm(), 1e-9);
}

// MuJoCo's own smooth forward pass on a separate mjData, as an independent reference.
struct Reference {
  const mjModel* m;
  mjData* d;
  explicit Reference(const Model& model) : m(model.impl().m), d(mj_makeData(model.impl().m)) {}
  ~Reference() { mj_deleteData(d); }
  void forward(const Eigen::VectorXd& q, const Eigen::VectorXd& v) {
    Eigen::Map<Eigen::VectorXd>(d->qpos, m->nq) = q;
    Eigen::Map<Eigen::VectorXd>(d->qvel, m->nv) = v;
    mju_zero(d->qacc, m->nv);
    mj_forward(m, d);
  }
};

std::vector<FrameId> all_frames(const Model& model) {
  std::vector<FrameId> frames = {model.left_hand(), model.right_hand(), model.left_foot(), model.right_foot()};
  frames.insert(frames.end(), model.contact_points().begin(), model.contact_points().end());
  return frames;
}

Eigen::Vector3d rotation_difference_world(const Eigen::Matrix3d& Rplus, const Eigen::Matrix3d& Rminus) {
  return log3(Rplus * Rminus.transpose());  // Rplus = exp([φ]) Rminus, φ in world
}

using ModelTest = RobotTest;

TEST_P(ModelTest, StructureFollowsTheMjcf) {
  const Model& model = this->model();
  const mjModel* m = model.impl().m;
  EXPECT_EQ(model.nq(), 7 + model.nj());
  EXPECT_EQ(model.nv(), 6 + model.nj());
  ASSERT_EQ(static_cast<int>(model.joints().size()), m->njnt - 1);
  for (int j = 0; j < model.nj(); ++j) {
    const Joint& joint = model.joints()[j];
    EXPECT_EQ(joint.q_index, 7 + j);
    EXPECT_EQ(joint.v_index, 6 + j);
    EXPECT_EQ(joint.name, mj_id2name(m, mjOBJ_JOINT, j + 1));
    EXPECT_EQ(model.joint_index(joint.name), j);
    EXPECT_EQ(joint.armature, m->dof_armature[6 + j]);
    const JointSpec spec = model.description().joint(joint.name);
    if (joint.kind == JointKind::servoed) {
      EXPECT_EQ(joint.kp, spec.kp);
      EXPECT_EQ(joint.kv, spec.kv);
      if (!std::isnan(spec.torque_limit)) EXPECT_EQ(joint.torque_limit, spec.torque_limit);
      if (!std::isnan(spec.velocity_limit)) EXPECT_EQ(joint.velocity_limit, spec.velocity_limit);
      EXPECT_GT(joint.kp, 0);
      EXPECT_GT(joint.torque_limit, 0);
      EXPECT_TRUE(std::isfinite(joint.torque_limit));
      EXPECT_TRUE(std::isfinite(joint.velocity_limit));
      EXPECT_EQ(joint.driver, -1);
    } else {
      EXPECT_EQ(joint.kp, 0);
      EXPECT_EQ(joint.kv, 0);
      EXPECT_EQ(joint.torque_limit, 0);
    }
    if (joint.kind == JointKind::mimic) {
      ASSERT_GE(joint.driver, 0);
      EXPECT_NE(model.joints()[joint.driver].kind, JointKind::mimic);
    }
    EXPECT_GT(joint.velocity_limit, 0);
    EXPECT_LE(joint.lower, joint.upper);
  }
  EXPECT_EQ(model.servoed_joints().size() + model.passive_joints().size() + model.mimic_joints().size(), model.joints().size());
  EXPECT_EQ(model.contact_points().size(), model.left_foot_contacts().size() + model.right_foot_contacts().size());
  EXPECT_EQ(model.frame(model.frame_name(model.left_hand())), model.left_hand());
  if (!model.description().right_foot.site.empty()) EXPECT_EQ(model.frame(model.description().right_foot.site), model.right_foot());
  EXPECT_THROW(model.frame("no_such_site"), std::invalid_argument);
  EXPECT_THROW(model.joint_index("no_such_joint"), std::invalid_argument);
  EXPECT_THROW(model.group("no_such_group"), std::invalid_argument);
  for (const auto& [name, members] : model.description().joint_groups) {
    const std::vector<int> g = model.group(name);
    ASSERT_EQ(g.size(), members.size());
    for (size_t k = 0; k < g.size(); ++k) EXPECT_EQ(model.joints()[g[k]].name, members[k]);
  }
  double mass = 0;
  for (int b = 1; b < m->nbody; ++b) mass += m->body_mass[b];
  EXPECT_NEAR(model.total_mass(), mass, 1e-9 * mass);
  EXPECT_EQ(model.gravity(), Eigen::Vector3d(m->opt.gravity[0], m->opt.gravity[1], m->opt.gravity[2]));
  EXPECT_NEAR(model.nominal_q().segment<4>(3).norm(), 1.0, 1e-12);
  EXPECT_TRUE(m->opt.disableflags & mjDSBL_CONTACT);
}

TEST_P(ModelTest, PosesMatchMujocoForward) {
  const Model& model = this->model();
  Data data(model);
  Reference ref(model);
  std::mt19937 rng(1);
  for (int trial = 0; trial < 5; ++trial) {
    const Eigen::VectorXd q = random_q(model, rng), v = random_v(model, rng);
    compute_terms(model, data, q, v);
    ref.forward(q, v);
    for (FrameId f : all_frames(model)) {
      const Pose pose = frame_pose(model, data, f);
      for (int r = 0; r < 3; ++r) {
        EXPECT_NEAR(pose.p[r], ref.d->site_xpos[3 * f + r], 1e-12);
        for (int c = 0; c < 3; ++c) EXPECT_NEAR(pose.R(r, c), ref.d->site_xmat[9 * f + 3 * r + c], 1e-12);
      }
      EXPECT_NEAR((pose.R.transpose() * pose.R - Eigen::Matrix3d::Identity()).norm(), 0, 1e-12);
    }
    Matrix3X anchors(3, model.nj());
    joint_positions(model, data, anchors);
    for (int j = 0; j < model.nj(); ++j)
      for (int r = 0; r < 3; ++r) EXPECT_NEAR(anchors(r, j), ref.d->xanchor[3 * (j + 1) + r], 1e-12);
    // The CoM as the mass-weighted mean of the body CoMs.
    Eigen::Vector3d com = Eigen::Vector3d::Zero();
    for (int b = 1; b < ref.m->nbody; ++b)
      com += ref.m->body_mass[b] * Eigen::Map<const Eigen::Vector3d>(ref.d->xipos + 3 * b);
    EXPECT_LT((data.com - com / model.total_mass()).norm(), 1e-12);
  }
}

// The frames asked for are placed as by the full pass, bit for bit, and so are all the other
// terms; a frame left out keeps its pose of the last call that placed it (TermSelection::frames).
TEST_P(ModelTest, SelectedFramesAreThoseOfTheFullPass) {
  const Model& model = this->model();
  Data full(model), some(model);
  std::mt19937 rng(3);
  std::vector<FrameId> frames;
  for (FrameId f : all_frames(model))
    if (f >= 0) frames.push_back(f);
  const std::vector<FrameId> chosen = {frames.front(), frames.back()};
  const FrameId left_out = frames[frames.size() / 2];
  Matrix6X J_full(6, model.nv()), J_some(6, model.nv());
  for (int trial = 0; trial < 3; ++trial) {
    const Eigen::VectorXd q = random_q(model, rng), v = random_v(model, rng);
    const Pose before = frame_pose(model, some, left_out);
    compute_terms(model, full, q, v);
    TermSelection parts;
    parts.frames = &chosen;
    compute_terms(model, some, q, v, parts);
    EXPECT_EQ(full.M, some.M);
    EXPECT_EQ(full.h, some.h);
    EXPECT_EQ(full.com, some.com);
    EXPECT_EQ(full.J_com, some.J_com);
    EXPECT_EQ(full.com_drift, some.com_drift);
    for (FrameId f : chosen) {
      EXPECT_EQ(frame_pose(model, full, f).p, frame_pose(model, some, f).p);
      EXPECT_EQ(frame_pose(model, full, f).R, frame_pose(model, some, f).R);
      EXPECT_EQ(frame_velocity(model, full, f), frame_velocity(model, some, f));
      EXPECT_EQ(frame_drift(model, full, f), frame_drift(model, some, f));
      frame_jacobian(model, full, f, J_full);
      frame_jacobian(model, some, f, J_some);
      EXPECT_EQ(J_full, J_some);
    }
    if (left_out != chosen.front() && left_out != chosen.back()) {
      EXPECT_EQ(frame_pose(model, some, left_out).p, before.p);
      EXPECT_NE(frame_pose(model, full, left_out).p, before.p);
    }
    Matrix3X anchors_full(3, model.nj()), anchors_some(3, model.nj());
    joint_positions(model, full, anchors_full);
    joint_positions(model, some, anchors_some);
    EXPECT_EQ(anchors_full, anchors_some);
  }
  const std::vector<FrameId> bad = {100000};
  TermSelection parts;
  parts.frames = &bad;
  const Eigen::VectorXd q = model.nominal_q();
  EXPECT_THROW(compute_terms(model, some, q, Eigen::VectorXd::Zero(model.nv()), parts), std::invalid_argument);
}

TEST_P(ModelTest, FrameJacobiansVsMujocoAndFd) {
  const Model& model = this->model();
  const int nv = model.nv();
  Data data(model), probe(model);
  Reference ref(model);
  std::mt19937 rng(2);
  const Eigen::VectorXd q = random_q(model, rng), v = random_v(model, rng);
  compute_terms(model, data, q, v);
  ref.forward(q, v);
  const std::vector<FrameId> frames = all_frames(model);
  std::vector<Matrix6X> J(frames.size(), Matrix6X(6, nv)), J_fd(frames.size(), Matrix6X(6, nv));
  for (size_t k = 0; k < frames.size(); ++k) {
    frame_jacobian(model, data, frames[k], J[k]);
    // Independent: MuJoCo's mj_jacSite (row-major 3×nv blocks).
    Eigen::Matrix<double, 3, Eigen::Dynamic, Eigen::RowMajor> jp(3, nv), jr(3, nv);
    mj_jacSite(ref.m, ref.d, jp.data(), jr.data(), frames[k]);
    EXPECT_LT((J[k].topRows<3>() - jp).norm(), 1e-12);
    EXPECT_LT((J[k].bottomRows<3>() - jr).norm(), 1e-12);
    Matrix3X Jp(3, nv);
    point_jacobian(model, data, frames[k], Jp);
    EXPECT_LT((Jp - J[k].topRows<3>()).norm(), 1e-14);
    // J v is the frame's velocity.
    const Vector6 vel = frame_velocity(model, data, frames[k]);
    EXPECT_LT((vel - J[k] * v).norm(), 1e-12 * (1 + vel.norm()));
    EXPECT_LT((point_velocity(model, data, frames[k]) - vel.head<3>()).norm(), 1e-15 * (1 + vel.norm()));
  }
  // Columns by central differences of the poses along q ⊕ ±h e_i.
  Eigen::VectorXd qp(model.nq()), qm(model.nq());
  for (int i = 0; i < nv; ++i) {
    const Eigen::VectorXd e = Eigen::VectorXd::Unit(nv, i);
    integrate(model, q, e, kFdStep, qp);
    integrate(model, q, e, -kFdStep, qm);
    std::vector<Pose> plus, minus;
    compute_terms(model, probe, qp, v);
    for (FrameId f : frames) plus.push_back(frame_pose(model, probe, f));
    compute_terms(model, probe, qm, v);
    for (FrameId f : frames) minus.push_back(frame_pose(model, probe, f));
    for (size_t k = 0; k < frames.size(); ++k) {
      J_fd[k].col(i).head<3>() = (plus[k].p - minus[k].p) / (2 * kFdStep);
      J_fd[k].col(i).tail<3>() = rotation_difference_world(plus[k].R, minus[k].R) / (2 * kFdStep);
    }
  }
  for (size_t k = 0; k < frames.size(); ++k)
    EXPECT_LT(relative_error(J_fd[k], J[k]), kFdTol) << model.frame_name(frames[k]);
}

// J̇v by central differences of J(q(t)) v along q(t) = q ⊕ v t, for frames, points and the CoM.
TEST_P(ModelTest, DriftsMatchFiniteDifferences) {
  const Model& model = this->model();
  const int nv = model.nv();
  Data data(model), probe(model);
  std::mt19937 rng(3);
  const std::vector<FrameId> frames = all_frames(model);
  for (int trial = 0; trial < 3; ++trial) {
    const Eigen::VectorXd q = random_q(model, rng), v = random_v(model, rng);
    compute_terms(model, data, q, v);
    Eigen::VectorXd qp(model.nq()), qm(model.nq());
    integrate(model, q, v, kFdStep, qp);
    integrate(model, q, v, -kFdStep, qm);
    Matrix6X Jp(6, nv), Jm(6, nv);
    for (FrameId f : frames) {
      compute_terms(model, probe, qp, v);
      frame_jacobian(model, probe, f, Jp);
      compute_terms(model, probe, qm, v);
      frame_jacobian(model, probe, f, Jm);
      const Vector6 fd = (Jp - Jm) * v / (2 * kFdStep);
      const Vector6 drift = frame_drift(model, data, f);
      EXPECT_LT(relative_error(fd, drift), kFdTol) << model.frame_name(f) << "\nfd " << fd.transpose()
                                                   << "\ndrift " << drift.transpose();
      EXPECT_LT((point_drift(model, data, f) - drift.head<3>()).norm(), 1e-14 * (1 + drift.norm()));
    }
    compute_terms(model, probe, qp, v);
    const Eigen::Vector3d com_p = probe.com, Jv_p = probe.J_com * v;
    compute_terms(model, probe, qm, v);
    const Eigen::Vector3d com_m = probe.com, Jv_m = probe.J_com * v;
    // CoM Jacobian times v is the CoM velocity, and its drift is the derivative of J_com v.
    EXPECT_LT(relative_error((com_p - com_m) / (2 * kFdStep), data.J_com * v), kFdTol);
    EXPECT_LT(relative_error((Jv_p - Jv_m) / (2 * kFdStep), data.com_drift), kFdTol)
        << (Jv_p - Jv_m).transpose() / (2 * kFdStep) << " vs " << data.com_drift.transpose();
  }
}

// [p̈; ω̇] = J v̇ + J̇v against MuJoCo's own acceleration recursion (mj_rnePostConstraint +
// mj_objectAcceleration, which report accelerations relative to a world accelerating at −g).
TEST_P(ModelTest, AccelerationsMatchMujoco) {
  const Model& model = this->model();
  const int nv = model.nv();
  Data data(model);
  Reference ref(model);
  std::mt19937 rng(8);
  std::uniform_real_distribution<double> u(-1, 1);
  Matrix6X J(6, nv);
  for (int trial = 0; trial < 3; ++trial) {
    const Eigen::VectorXd q = random_q(model, rng), v = random_v(model, rng);
    Eigen::VectorXd a(nv);
    for (int i = 0; i < nv; ++i) a[i] = 5 * u(rng);
    compute_terms(model, data, q, v);
    ref.forward(q, v);
    Eigen::Map<Eigen::VectorXd>(ref.d->qacc, nv) = a;
    mj_rnePostConstraint(ref.m, ref.d);
    for (FrameId f : all_frames(model)) {
      frame_jacobian(model, data, f, J);
      const Vector6 acc = J * a + frame_drift(model, data, f);
      double res[6];
      mj_objectAcceleration(ref.m, ref.d, mjOBJ_SITE, f, res, 0);
      const Eigen::Vector3d lin = Eigen::Vector3d(res[3], res[4], res[5]) + model.gravity();
      const Eigen::Vector3d ang(res[0], res[1], res[2]);
      EXPECT_LT((acc.head<3>() - lin).norm(), 1e-10 * (1 + lin.norm())) << model.frame_name(f);
      EXPECT_LT((acc.tail<3>() - ang).norm(), 1e-10 * (1 + ang.norm())) << model.frame_name(f);
    }
    Eigen::Vector3d com_acc = Eigen::Vector3d::Zero();
    for (int b = 1; b < ref.m->nbody; ++b) {
      double res[6];
      mj_objectAcceleration(ref.m, ref.d, mjOBJ_BODY, b, res, 0);  // at the body's CoM
      com_acc += ref.m->body_mass[b] * (Eigen::Vector3d(res[3], res[4], res[5]) + model.gravity());
    }
    com_acc /= model.total_mass();
    EXPECT_LT((data.J_com * a + data.com_drift - com_acc).norm(), 1e-10 * (1 + com_acc.norm()));
  }
}

TEST_P(ModelTest, ComJacobianMatchesMujoco) {
  const Model& model = this->model();
  const int nv = model.nv();
  Data data(model);
  Reference ref(model);
  std::mt19937 rng(4);
  const Eigen::VectorXd q = random_q(model, rng), v = random_v(model, rng);
  compute_terms(model, data, q, v);
  ref.forward(q, v);
  Eigen::Matrix<double, 3, Eigen::Dynamic, Eigen::RowMajor> jc(3, nv);
  mj_jacSubtreeCom(ref.m, ref.d, jc.data(), ref.m->jnt_bodyid[0]);
  EXPECT_LT((data.J_com - jc).norm(), 1e-12);
}

TEST_P(ModelTest, MassMatrixSpdWithArmature) {
  const Model& model = this->model();
  Data data(model);
  Reference ref(model);
  std::mt19937 rng(5);
  for (int trial = 0; trial < 5; ++trial) {
    const Eigen::VectorXd q = random_q(model, rng), v = random_v(model, rng);
    compute_terms(model, data, q, v);
    EXPECT_LT((data.M - data.M.transpose()).norm(), 1e-14 * data.M.norm());
    Eigen::LLT<Eigen::MatrixXd> llt(data.M);
    ASSERT_EQ(llt.info(), Eigen::Success);
    const Eigen::VectorXd eig = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(data.M).eigenvalues();
    EXPECT_GT(eig.minCoeff(), 0);
    // Kinetic energy ½vᵀMv equals the bodies' kinetic energies (from their velocities in their
    // principal inertia frames) plus the rotors' (armature).
    ref.forward(q, v);
    double body_energy = 0;
    for (int b = 1; b < ref.m->nbody; ++b) {
      double vel[6];
      mj_objectVelocity(ref.m, ref.d, mjOBJ_BODY, b, vel, 1);
      body_energy += 0.5 * ref.m->body_mass[b] * (vel[3] * vel[3] + vel[4] * vel[4] + vel[5] * vel[5]);
      for (int k = 0; k < 3; ++k) body_energy += 0.5 * ref.m->body_inertia[3 * b + k] * vel[k] * vel[k];
    }
    double armature_energy = 0;
    for (const Joint& j : model.joints()) armature_energy += 0.5 * j.armature * v[j.v_index] * v[j.v_index];
    const double energy = 0.5 * v.dot(data.M * v);
    EXPECT_NEAR(energy, body_energy + armature_energy, 1e-12 * energy);
  }
}

// M v̇ + h is what MuJoCo's inverse dynamics says the generalized forces are (no contacts,
// passive forces included in h), for random states and accelerations.
TEST_P(ModelTest, EquationsOfMotionVsMujoco) {
  const Model& model = this->model();
  const int nv = model.nv();
  Data data(model);
  Reference ref(model);
  std::mt19937 rng(6);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int trial = 0; trial < 10; ++trial) {
    const Eigen::VectorXd q = random_q(model, rng), v = random_v(model, rng);
    Eigen::VectorXd a(nv);
    for (int i = 0; i < nv; ++i) a[i] = 5 * u(rng);
    compute_terms(model, data, q, v);
    Eigen::Map<Eigen::VectorXd>(ref.d->qpos, model.nq()) = q;
    Eigen::Map<Eigen::VectorXd>(ref.d->qvel, nv) = v;
    Eigen::Map<Eigen::VectorXd>(ref.d->qacc, nv) = a;
    mj_inverse(ref.m, ref.d);
    const Eigen::VectorXd tau = Eigen::Map<const Eigen::VectorXd>(ref.d->qfrc_inverse, nv);
    EXPECT_EQ(ref.d->ncon, 0);
    EXPECT_LT(relative_error(data.M * a + data.h, tau), 1e-10);
    // h alone: at v̇ = 0, and it contains the passive forces (they are not zero here).
    EXPECT_LT(relative_error(data.h, Eigen::Map<const Eigen::VectorXd>(ref.d->qfrc_bias, nv) -
                                         Eigen::Map<const Eigen::VectorXd>(ref.d->qfrc_passive, nv)),
              1e-12);
    EXPECT_GT(Eigen::Map<const Eigen::VectorXd>(ref.d->qfrc_passive, nv).norm(), 0);
  }
  // Split of the equations of motion into floating-base and joint rows.
  EXPECT_EQ(base_rows(data.M).rows(), 6);
  EXPECT_EQ(joint_rows(data.M).rows(), model.nj());
  EXPECT_EQ(joint_rows(data.M)(0, 0), data.M(6, 0));
}

// The free-joint velocity convention: v = [ṗ_base in world; ω_base in the base frame].
TEST_P(ModelTest, BaseVelocityConvention) {
  const Model& model = this->model();
  const int nv = model.nv();
  Data data(model);
  Reference ref(model);
  std::mt19937 rng(7);
  const Eigen::VectorXd q = random_q(model, rng), v = random_v(model, rng);
  Eigen::VectorXd qp(model.nq()), qm(model.nq());
  integrate(model, q, v, kFdStep, qp);
  integrate(model, q, v, -kFdStep, qm);
  const Eigen::Quaterniond quat_p(qp[3], qp[4], qp[5], qp[6]), quat_m(qm[3], qm[4], qm[5], qm[6]);
  const Eigen::Quaterniond quat0(q[3], q[4], q[5], q[6]);
  const Eigen::Matrix3d R0 = quat0.normalized().toRotationMatrix();
  // ω in the base frame: R(t) = R0 exp([ω] t).
  const Eigen::Vector3d w_body_fd =
      log3(quat_m.toRotationMatrix().transpose() * quat_p.toRotationMatrix()) / (2 * kFdStep);
  EXPECT_LT((w_body_fd - v.segment<3>(3)).norm(), 1e-8);
  EXPECT_LT(((qp.head<3>() - qm.head<3>()) / (2 * kFdStep) - v.head<3>()).norm(), 1e-9);
  // MuJoCo agrees: the base body's velocity in its local frame.
  ref.forward(q, v);
  double vel[6];
  const int base = ref.m->jnt_bodyid[0];
  mj_objectVelocity(ref.m, ref.d, mjOBJ_XBODY, base, vel, 1);  // XBODY: the body frame, not its inertial frame
  const Eigen::Vector3d w_local(vel[0], vel[1], vel[2]), v_local(vel[3], vel[4], vel[5]);
  EXPECT_LT((w_local - v.segment<3>(3)).norm(), 1e-12);
  EXPECT_LT((R0 * v_local - v.head<3>()).norm(), 1e-12);
  (void)nv;
  (void)data;
}

TEST_P(ModelTest, MisuseThrows) {
  const Model& model = this->model();
  Data data(model);
  Eigen::VectorXd q = model.nominal_q(), v = Eigen::VectorXd::Zero(model.nv());
  EXPECT_THROW(compute_terms(model, data, q.head(model.nq() - 1), v), std::invalid_argument);
  EXPECT_THROW(compute_terms(model, data, q, v.head(model.nv() - 1)), std::invalid_argument);
  Eigen::VectorXd bad = q;
  bad[8] = std::nan("");
  EXPECT_THROW(compute_terms(model, data, bad, v), std::invalid_argument);
  bad = q;
  bad.segment<4>(3) *= 2;
  EXPECT_THROW(compute_terms(model, data, bad, v), std::invalid_argument);
  Matrix6X J(6, model.nv()), J_short(6, model.nv() - 1);
  EXPECT_THROW(frame_jacobian(model, data, model.left_hand(), J_short), std::invalid_argument);
  EXPECT_THROW(frame_jacobian(model, data, -1, J), std::invalid_argument);
  EXPECT_THROW(frame_drift(model, data, 100000), std::invalid_argument);
  Matrix3X anchors(3, model.nj() + 1);
  EXPECT_THROW(joint_positions(model, data, anchors), std::invalid_argument);
  Eigen::VectorXd q1(model.nq());
  EXPECT_THROW(integrate(model, q, v.head(3), 0.1, q1), std::invalid_argument);
  EXPECT_THROW(difference(model, q, q, 0.0, v), std::invalid_argument);
  // A Data belongs to the Model it was made for.
  const Model& other = cached_model(GetParam() == humanoid_path() ? tiny_path() : humanoid_path());
  Data other_data(other);
  EXPECT_THROW(compute_terms(model, other_data, q, v), std::invalid_argument);
  // A slightly denormalized quaternion (e.g. from a logger) is normalized, not rejected.
  Eigen::VectorXd scaled = q;
  scaled.segment<4>(3) *= 1 + 1e-4;
  Data a(model), b(model);
  const Eigen::VectorXd v1 = Eigen::VectorXd::LinSpaced(model.nv(), -1, 1);
  compute_terms(model, a, q, v1);
  compute_terms(model, b, scaled, v1);
  EXPECT_LT((a.M - b.M).norm(), 1e-12 * a.M.norm());
  EXPECT_LT((a.h - b.h).norm(), 1e-12 * a.h.norm());
  EXPECT_LT((a.com - b.com).norm(), 1e-14);
  // Data is valid (nominal state, at rest) right after construction.
  Data fresh(model);
  compute_terms(model, data, q, v);
  EXPECT_EQ(fresh.M, data.M);
  EXPECT_EQ(fresh.com, data.com);
}

INSTANTIATE_TEST_SUITE_P(Robots, ModelTest, ::testing::ValuesIn(robot_paths()), robot_label);

TEST(Humanoid, IsTheRobotTheIssueAsksFor) {
  const Model& model = cached_model(humanoid_path());
  EXPECT_EQ(model.nj(), 42);
  EXPECT_EQ(model.nv(), 48);
  EXPECT_EQ(model.contact_points().size(), 8u);
  Data data(model);
  // Standing: the soles are level and at the ground at the nominal posture, the CoM above them.
  const double z_left = frame_pose(model, data, model.left_foot()).p.z();
  const double z_right = frame_pose(model, data, model.right_foot()).p.z();
  EXPECT_NEAR(z_left, z_right, 1e-6);
  EXPECT_GT(data.com.z() - z_left, 0.6);
}

}  // namespace
}  // namespace frugal::model::testing

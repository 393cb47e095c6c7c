// Conventions (quaternions, rotation matrices), SO(3) helpers, and integrate/difference on
// SE(3) × R^nj, cross-checked against MuJoCo's mj_integratePos / mj_differentiatePos / mju_quat2Mat.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "model/conventions.hpp"
#include "model/fixtures.hpp"
#include "model/model.hpp"
#include "model/mujoco_impl.hpp"

namespace frugal::model::testing {
namespace {

TEST(Conventions, QuaternionWxyzRoundTripAndRotation) {
  const double wxyz[4] = {0.5, -0.1, 0.7, 0.3};
  const Eigen::Quaterniond q = quat_from_wxyz(wxyz);
  EXPECT_EQ(q.w(), 0.5);
  EXPECT_EQ(q.x(), -0.1);
  EXPECT_EQ(q.y(), 0.7);
  EXPECT_EQ(q.z(), 0.3);
  double back[4];
  quat_to_wxyz(q, back);
  for (int k = 0; k < 4; ++k) EXPECT_EQ(back[k], wxyz[k]);
  // Same rotation as MuJoCo's: mju_quat2Mat gives a row-major matrix.
  double unit[4], mat[9];
  mju_copy4(unit, wxyz);
  mju_normalize4(unit);
  mju_quat2Mat(mat, unit);
  const Eigen::Matrix3d R = rotation_from_rowmajor(mat);
  EXPECT_LT((R - q.normalized().toRotationMatrix()).norm(), 1e-15);
  EXPECT_EQ(R(0, 1), mat[1]);
  EXPECT_EQ(R(1, 0), mat[3]);
  Eigen::VectorXd state(7);
  state << 1, 2, 3, wxyz[0], wxyz[1], wxyz[2], wxyz[3];
  EXPECT_EQ(base_quaternion(state).coeffs(), q.coeffs());
}

TEST(So3, LogExpRoundTripIncludingNearZeroAndNearPi) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1, 1);
  for (double angle : {0.0, 1e-12, 1e-7, 1e-3, 0.5, 2.0, 3.0, M_PI - 1e-6, M_PI - 1e-9}) {
    for (int trial = 0; trial < 5; ++trial) {
      const Eigen::Vector3d axis = Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized();
      const Eigen::Vector3d w = angle * axis;
      const Eigen::Matrix3d R = exp3(w);
      EXPECT_LT((R - Eigen::AngleAxisd(angle, axis).toRotationMatrix()).norm(), 1e-14);
      const Eigen::Vector3d back = log3(R);
      // Near π the rotation vector is determined up to sign only through R, so compare rotations too.
      EXPECT_LT((exp3(back) - R).norm(), 1e-13) << angle;
      if (angle < 3.0) {
        EXPECT_LT((back - w).norm(), 1e-12 * std::max(1.0, angle)) << angle;
      }
    }
  }
}

class ConfigSpace : public RobotTest {};

TEST_P(ConfigSpace, IntegrateVsMujocoAndInverse) {
  const Model& model = this->model();
  const mjModel* m = model.impl().m;
  std::mt19937 rng(12);
  for (int trial = 0; trial < 10; ++trial) {
    const Eigen::VectorXd q0 = random_q(model, rng), v = random_v(model, rng);
    for (double dt : {1e-3, 0.1, 0.7}) {
      Eigen::VectorXd q1(model.nq()), back(model.nv());
      integrate(model, q0, v, dt, q1);
      Eigen::VectorXd q_mj = q0;
      mj_integratePos(m, q_mj.data(), v.data(), dt);
      EXPECT_LT((q1 - q_mj).norm(), 1e-13);
      EXPECT_NEAR(q1.segment<4>(3).norm(), 1.0, 1e-15);
      difference(model, q0, q1, dt, back);
      EXPECT_LT((back - v).norm(), 1e-10 * v.norm()) << "dt " << dt;
      Eigen::VectorXd v_mj(model.nv());
      mj_differentiatePos(m, v_mj.data(), dt, q0.data(), q1.data());
      EXPECT_LT((back - v_mj).norm(), 1e-9 * v.norm());
      // In place: q1 = q1 ⊕ (−v dt) gives q0 back.
      integrate(model, q1, v, -dt, q1);
      EXPECT_LT((q1.head<3>() - q0.head<3>()).norm(), 1e-12);
      EXPECT_LT((q1.tail(model.nj()) - q0.tail(model.nj())).norm(), 1e-12);
      const Eigen::Quaterniond a(q1[3], q1[4], q1[5], q1[6]), b(q0[3], q0[4], q0[5], q0[6]);
      EXPECT_NEAR(std::abs(a.dot(b)), 1.0, 1e-12);
    }
  }
}

TEST_P(ConfigSpace, ShortestRotationEitherSign) {
  const Model& model = this->model();
  std::mt19937 rng(13);
  const Eigen::VectorXd q0 = random_q(model, rng), v = random_v(model, rng);
  Eigen::VectorXd q1(model.nq()), back(model.nv());
  integrate(model, q0, v, 0.05, q1);
  q1.segment<4>(3) *= -1;  // the same orientation
  difference(model, q0, q1, 0.05, back);
  EXPECT_LT((back - v).norm(), 1e-10 * v.norm());
}

INSTANTIATE_TEST_SUITE_P(Robots, ConfigSpace, ::testing::ValuesIn(robot_paths()), robot_label);

}  // namespace
}  // namespace frugal::model::testing

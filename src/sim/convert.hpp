#pragma once
// Conversions between MuJoCo's state arrays (qpos, qvel of one mjData) and frugal's state vectors,
// in one place (tested in tests/sim/test_convert.cpp). Plain arrays only: nothing here needs MuJoCo.
//
// frugal's convention (model.hpp) is MuJoCo's free-joint layout:
//   q = [p_base (world, m); quat_base (w, x, y, z), base→world; joints (rad)]          size 7 + nj
//   v = [v_base (world, m/s); ω_base (base frame, rad/s); q̇_joints (rad/s)]           size 6 + nj
// Joint j of frugal is the j-th hinge joint of the MJCF in model order. The layout below records
// where each of them lives in qpos/qvel, so a model whose free joint is not first, or which has
// other (unactuated) joints, still converts correctly.
#include <Eigen/Core>
#include <stdexcept>
#include <vector>

namespace frugal::sim {

struct StateLayout {
  int base_qpos = 0, base_qvel = 0;     // addresses of the free joint in qpos / qvel
  std::vector<int> joint_qpos, joint_qvel;  // addresses of frugal joint j in qpos / qvel
  int nj() const { return static_cast<int>(joint_qpos.size()); }
  int nq() const { return 7 + nj(); }
  int nv() const { return 6 + nj(); }
};

// MuJoCo → frugal. q and v must have sizes nq and nv. No heap allocation.
inline void to_frugal(const StateLayout& L, const double* qpos, const double* qvel, Eigen::Ref<Eigen::VectorXd> q,
                      Eigen::Ref<Eigen::VectorXd> v) {
  for (int i = 0; i < 7; ++i) q[i] = qpos[L.base_qpos + i];
  for (int i = 0; i < 6; ++i) v[i] = qvel[L.base_qvel + i];
  for (int j = 0; j < L.nj(); ++j) {
    q[7 + j] = qpos[L.joint_qpos[j]];
    v[6 + j] = qvel[L.joint_qvel[j]];
  }
}

// frugal → MuJoCo: writes the free joint and the actuated joints; other entries are left alone.
inline void to_mujoco(const StateLayout& L, const Eigen::Ref<const Eigen::VectorXd>& q,
                      const Eigen::Ref<const Eigen::VectorXd>& v, double* qpos, double* qvel) {
  for (int i = 0; i < 7; ++i) qpos[L.base_qpos + i] = q[i];
  for (int i = 0; i < 6; ++i) qvel[L.base_qvel + i] = v[i];
  for (int j = 0; j < L.nj(); ++j) {
    qpos[L.joint_qpos[j]] = q[7 + j];
    qvel[L.joint_qvel[j]] = v[6 + j];
  }
}

// Joint part of a frugal q (or v) out of MuJoCo's qpos (or qvel), e.g. for the servo references.
inline void joints_from_mujoco(const std::vector<int>& address, const double* x, Eigen::Ref<Eigen::VectorXd> out) {
  for (size_t j = 0; j < address.size(); ++j) out[static_cast<Eigen::Index>(j)] = x[address[j]];
}

}  // namespace frugal::sim

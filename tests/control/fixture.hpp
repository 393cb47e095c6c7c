#pragma once
// Shared set-up of the controller tests: the default humanoid and the kid (URDF: mimic grippers,
// passive toes), perturbed states around the nominal posture, a hand reference near the current
// hand pose, and the KKT check of the controller's QP.
#include <Eigen/Core>
#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <string>

#include "control/controller.hpp"
#include "model/model.hpp"
#include "qp/solver.hpp"

namespace frugal::control::testing {

inline const model::Model& humanoid() {
  static const model::Model model = model::Model::load();
  return model;
}

inline const model::Model& kid() {
  static const model::Model model = model::Model::load(std::string(FRUGAL_SOURCE_DIR) + "/models/kid/robot.json");
  return model;
}

struct State {
  Eigen::VectorXd q, v;
};

// Nominal posture with joints moved by up to ±joint_rad (kept inside their limits), the base moved
// by a few mm and tilted slightly, and velocities of up to ±speed (rad/s, m/s). Mimic followers
// keep their couplings (q_f = o + m q_d, q̇_f = m q̇_d).
inline State perturbed_state(const model::Model& model, unsigned seed, double joint_rad = 0.05, double speed = 0.3) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  State s;
  s.q = model.nominal_q();
  for (const auto& j : model.joints()) {
    double qj = s.q[j.q_index] + joint_rad * unit(rng);
    if (j.upper > j.lower) qj = std::clamp(qj, j.lower + 0.02, j.upper - 0.02);
    s.q[j.q_index] = qj;
  }
  Eigen::VectorXd base = Eigen::VectorXd::Zero(model.nv());
  for (int i = 0; i < 3; ++i) base[i] = 0.003 * unit(rng);
  for (int i = 3; i < 6; ++i) base[i] = 0.02 * unit(rng);
  Eigen::VectorXd q1(model.nq());
  model::integrate(model, s.q, base, 1.0, q1);
  s.q = q1;
  s.v = Eigen::VectorXd::Zero(model.nv());
  for (int i = 0; i < model.nv(); ++i) s.v[i] = speed * unit(rng);
  for (int k : model.mimic_joints()) {
    const model::Joint& f = model.joints()[k];
    const model::Joint& d = model.joints()[f.driver];
    s.q[f.q_index] = f.offset + f.multiplier * s.q[d.q_index];
    s.v[f.v_index] = f.multiplier * s.v[d.v_index];
  }
  return s;
}

// The pose of a frame (default: the left hand) at q displaced by offset_m, fixed orientation, with a
// moving position reference.
inline FrameReference hand_reference_near(const model::Model& model, const Eigen::VectorXd& q, const Eigen::VectorXd& v,
                                          const Eigen::Vector3d& offset_m, model::FrameId frame = -1) {
  model::Data data(model);
  model::compute_terms(model, data, q, v);
  FrameReference ref;
  ref.pose = model::frame_pose(model, data, frame < 0 ? model.left_hand() : frame);
  ref.pose.p += offset_m;
  ref.velocity << 0.05, -0.1, 0.08, 0, 0, 0;
  ref.acceleration << 0.3, 0.2, -0.4, 0, 0, 0;
  return ref;
}

// The KKT conditions of the controller's last QP at its solution (scaled by the linear term).
inline void expect_kkt(const WholeBodyController& c) {
  const qp::Solver& solver = c.solver();
  const qp::KKTResiduals kkt =
      qp::kkt_residuals(c.G(), c.a(), c.C(), c.l(), c.u(), c.xl(), c.xu(), solver.x(), solver.active_set());
  const double scale = 1 + c.a().cwiseAbs().maxCoeff();
  EXPECT_LT(kkt.stationarity, 1e-7 * scale);
  EXPECT_LT(kkt.primal, 1e-6);
  EXPECT_LT(kkt.complementarity, 1e-6 * scale);
  EXPECT_LT(kkt.dual_sign, 1e-7 * scale);
}

}  // namespace frugal::control::testing

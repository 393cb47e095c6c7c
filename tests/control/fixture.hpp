#pragma once
// Shared set-up of the controller tests: the default humanoid, perturbed states around the
// nominal posture, and a hand reference near the current hand pose.
#include <Eigen/Core>
#include <algorithm>
#include <random>

#include "control/controller.hpp"
#include "model/model.hpp"

namespace frugal::control::testing {

inline const model::Model& humanoid() {
  static const model::Model model = model::Model::load();
  return model;
}

struct State {
  Eigen::VectorXd q, v;
};

// Nominal posture with joints moved by up to ±joint_rad (kept inside their limits), the base moved
// by a few mm and tilted slightly, and velocities of up to ±speed (rad/s, m/s).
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

}  // namespace frugal::control::testing

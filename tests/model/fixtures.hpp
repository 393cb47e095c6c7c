#pragma once
// Shared helpers of the model-layer tests: the two robots the tests run on and random states.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <map>
#include <memory>
#include <random>
#include <string>

#include "model/model.hpp"

namespace frugal::model::testing {

// The shipped humanoid (MJCF), the shipped kid (URDF) and the small test robot (tests/model/data):
// every property test runs on the three.
inline std::string humanoid_path() { return default_robot_path(); }
inline std::string kid_robot_path() { return std::string(FRUGAL_SOURCE_DIR) + "/models/kid/robot.json"; }
inline std::string tiny_path() { return std::string(FRUGAL_SOURCE_DIR) + "/tests/model/data/robot.json"; }
inline std::vector<std::string> robot_paths() { return {humanoid_path(), kid_robot_path(), tiny_path()}; }

// Loading is a few ms; share one Model per file across the tests of a binary.
inline const Model& cached_model(const std::string& path) {
  static std::map<std::string, std::unique_ptr<Model>> cache;
  auto& slot = cache[path];
  if (!slot) slot = std::make_unique<Model>(Model::load(path));
  return *slot;
}

inline std::string robot_label(const ::testing::TestParamInfo<std::string>& info) {
  return info.param == humanoid_path() ? "humanoid" : info.param == kid_robot_path() ? "kid" : "tiny";
}

// A random configuration around the nominal one: arbitrary base orientation and position,
// joints moved by up to ±0.6 rad (kept inside finite limits).
inline Eigen::VectorXd random_q(const Model& model, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1, 1);
  Eigen::VectorXd q = model.nominal_q();
  q.head<3>() += Eigen::Vector3d(u(rng), u(rng), u(rng)) * 0.5;
  Eigen::Vector4d quat(u(rng), u(rng), u(rng), u(rng));
  q.segment<4>(3) = quat.normalized();
  for (const Joint& j : model.joints()) {
    double x = q[j.q_index] + 0.6 * u(rng);
    if (std::isfinite(j.lower)) x = std::max(x, j.lower);
    if (std::isfinite(j.upper)) x = std::min(x, j.upper);
    q[j.q_index] = x;
  }
  return q;
}

// A random velocity: base up to 1 m/s and 2 rad/s, joints up to 3 rad/s.
inline Eigen::VectorXd random_v(const Model& model, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1, 1);
  Eigen::VectorXd v(model.nv());
  for (int i = 0; i < model.nv(); ++i) v[i] = u(rng) * (i < 3 ? 1.0 : i < 6 ? 2.0 : 3.0);
  return v;
}

class RobotTest : public ::testing::TestWithParam<std::string> {
 protected:
  const Model& model() const { return cached_model(GetParam()); }
};

}  // namespace frugal::model::testing

#pragma once
// CoM task: the centre of mass tracks a point (held where it was at reset in the paper's scenario;
// walking gives it a moving reference). Three dense rows of the objective,
//     J_com v̇ = c̈* − k (c − c*) − 2√k (ċ − ċ*) − J̇_com v        (world, m/s²)
// weighted [w_xy, w_xy, w_z].
//   matrix part: J_com (3×nv) and the weights;  vector part: s from the measured state.
#include "control/config_problem.hpp"
#include "control/layout.hpp"
#include "control/pd.hpp"
#include "model/model.hpp"

namespace frugal::control {

struct ComTaskConfig {
  double gain = 100;         // k [1/s²] (paper Table III)
  double weight_xy = 1000;   // horizontal rows (paper Table II)
  double weight_z = 200;     // vertical row
};

// Ranges: gain and weights finite and >= 0.
void check(const ComTaskConfig& config, ConfigChecker checker);

// Desired motion of a point at one instant (world).
struct PointReference {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();      // m
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();      // m/s
  Eigen::Vector3d acceleration = Eigen::Vector3d::Zero();  // m/s², fed forward
};

class ComTask {
 public:
  static constexpr int kRows = 3;

  explicit ComTask(const ComTaskConfig& config);

  const ComTaskConfig& config() const { return config_; }
  Slot rows() const { return rows_; }
  void place(Slot rows) { rows_ = rows; }

  const PointReference& target() const { return target_; }
  void set_target(const PointReference& target);  // throws std::invalid_argument for NaN/Inf
  void hold(const model::Data& data);             // at rest at the CoM of the last compute_terms

  // Matrix part: J_com into rows (3×nv), the weights into weights (3).
  void update_rows(const model::Data& data, Eigen::Ref<model::Matrix3X> rows, Eigen::Ref<Eigen::VectorXd> weights) const;
  // Vector part: s (3) for the state (data, v).
  void update_targets(const model::Data& data, const Eigen::Ref<const Eigen::VectorXd>& v,
                      Eigen::Ref<Eigen::VectorXd> s) const;

 private:
  ComTaskConfig config_;
  PdGains gains_;
  Slot rows_;
  PointReference target_;
};

}  // namespace frugal::control

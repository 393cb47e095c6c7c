#pragma once
// Frame task: a frame of the robot (the left hand in the paper's scenario; the same type serves a
// second hand or a swing foot) tracks an SE(3) reference. Six dense rows of the objective,
//     [J_lin; J_ang] v̇ = g̈* − k e − 2√k ė − J̇v     (world-aligned, [p̈; ω̇])
// with e = [p − p*; log(R R*ᵀ)] (pd.hpp), weighted per row by [w_pos ×3, w_ori ×3].
//   matrix part (at a refresh of G and C): the frame Jacobian J (6×nv) and the weights;
//   vector part (every period):            s from the measured state and the current target,
//                                          against the possibly frozen J.
#include <string>

#include "control/config_problem.hpp"
#include "control/layout.hpp"
#include "control/pd.hpp"
#include "model/model.hpp"

namespace frugal::control {

struct FrameTaskConfig {
  // A frame of the robot description ("left_hand", "right_hand", "left_foot", "right_foot", "torso") or an
  // MJCF site name.
  std::string frame = "left_hand";
  double gain = 18000;              // k [1/s²] of position and orientation (paper Table III, 200 Hz)
  double position_weight = 2000;    // per row (paper Table II)
  double orientation_weight = 5000;
};

// Desired motion of a frame at one instant, world-aligned.
struct FrameReference {
  model::Pose pose;
  model::Vector6 velocity = model::Vector6::Zero();      // [ṗ (m/s); ω (rad/s)]
  model::Vector6 acceleration = model::Vector6::Zero();  // [p̈ (m/s²); ω̇ (rad/s²)], fed forward
};

// Ranges: gain and weights finite and >= 0 (k = 0: the reference's acceleration fed forward, no
// feedback); a frame name. With the model: that the frame exists.
void check(const FrameTaskConfig& config, ConfigChecker checker);
void check(const FrameTaskConfig& config, const model::Model& model, ConfigChecker checker);

// The frame a configuration names: a description frame or an MJCF site. Throws
// std::invalid_argument naming it when there is none.
model::FrameId resolve_frame(const model::Model& model, const std::string& name);

class FrameTask {
 public:
  static constexpr int kRows = 6;

  FrameTask(const model::Model& model, const FrameTaskConfig& config);

  const FrameTaskConfig& config() const { return config_; }
  model::FrameId frame() const { return frame_; }
  // Its rows among the dense task rows (assigned by the controller when it builds the QP).
  Slot rows() const { return rows_; }
  void place(Slot rows) { rows_ = rows; }

  const FrameReference& target() const { return target_; }
  void set_target(const FrameReference& target);  // throws std::invalid_argument for NaN/Inf
  // The target at rest at the frame's pose in data (the state of the last compute_terms).
  void hold(const model::Model& model, const model::Data& data);

  // Matrix part: J into rows (6×nv), the row weights into weights (6).
  void update_rows(const model::Model& model, model::Data& data, Eigen::Ref<model::Matrix6X> rows,
                   Eigen::Ref<Eigen::VectorXd> weights) const;
  // Vector part: s (6) for the state in data.
  void update_targets(const model::Model& model, model::Data& data, Eigen::Ref<Eigen::VectorXd> s) const;

 private:
  FrameTaskConfig config_;
  model::FrameId frame_;
  PdGains gains_;
  Slot rows_;
  FrameReference target_;
};

}  // namespace frugal::control

#pragma once
// Contact acceleration: an active contact's frame is held by 6 equality rows of C,
//     J v̇ = ẍ* − k e − 2√k ė − J̇v          (world-aligned, [p̈; ω̇]; force columns zero)
// a PD toward its target pose (the pose at reset: the foot stays where it stands, and drift or a
// slip is pulled back rather than integrated). An inactive contact's rows are relaxed to
// (−∞, +∞): they stay in C, constraining nothing, so that switching costs no refresh.
//   matrix part: J of the contact's frame (from Contact);  vector part: the bounds.
#include "control/config_problem.hpp"
#include "control/contact.hpp"
#include "control/layout.hpp"
#include "control/pd.hpp"
#include "control/tasks/frame_task.hpp"
#include "model/model.hpp"

namespace frugal::control {

struct ContactAccelerationConfig {
  double gain = 100;  // k [1/s²] of the PD on the contact frame's pose error
};

// Ranges: gain finite and >= 0.
void check(const ContactAccelerationConfig& config, ConfigChecker checker);

class ContactAcceleration {
 public:
  static constexpr int kRows = 6;

  explicit ContactAcceleration(const ContactAccelerationConfig& config);

  const ContactAccelerationConfig& config() const { return config_; }
  Slot rows() const { return rows_; }
  void place(Slot rows) { rows_ = rows; }

  const FrameReference& target() const { return target_; }
  void set_target(const FrameReference& target);  // throws std::invalid_argument for NaN/Inf
  void hold(const model::Model& model, const model::Data& data, const Contact& contact);  // at rest where it is

  // Matrix part: its rows of C (6×n): the contact frame's J on the v̇ columns.
  void update_rows(const Contact& contact, Eigen::Ref<model::Matrix6X> rows) const;
  // Vector part: its bounds (6 each): l = u = s when the contact is active, (−∞, +∞) when not.
  void update_bounds(const model::Model& model, model::Data& data, const Contact& contact, Eigen::Ref<Eigen::VectorXd> lower,
                     Eigen::Ref<Eigen::VectorXd> upper) const;

 private:
  ContactAccelerationConfig config_;
  PdGains gains_;
  Slot rows_;
  FrameReference target_;
};

}  // namespace frugal::control

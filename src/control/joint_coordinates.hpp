#pragma once
// The QP's joint coordinates: which joint accelerations are variables of the QP, which joints have a
// torque row, and how both relate to the model's v, for robots with mimic joints (URDF <mimic>, MJCF
// joint equalities, the description's mimic_joints; model::Joint resolves chains to the ultimate
// driver): q_f = o + m q_d, hence q̇_f = m q̇_d and q̈_f = m q̈_d (linear: no drift term).
//
// Write v = T v_r, where v_r holds the base and the independent joints (servoed and passive, in
// model order) and T (nv × nv_r) is the identity on them plus m_f in the driver's column of each
// follower's row. The simulated robot holds the couplings with constraint forces J_eqᵀλ (J_eq T = 0),
// so multiplying the equations of motion by Tᵀ removes λ:
//     Tᵀ (M v̇ + h − J_cᵀ f) = Tᵀ Sᵀ τ        (base rows: unchanged; a driver's row: its own plus
//                                               m_f × each follower's; followers: no row, no motor)
// Two ways to use it (ControllerConfig::mimic_joints, docs/controller.md for the measured choice):
//   eliminate: the QP's accelerations are v̇_r (v̇ = T v̇_r): every Jacobian J becomes J T and M becomes
//              Tᵀ M T; followers are neither variables nor rows;
//   constrain: the QP keeps the model's v̇ with one equality row per follower, v̇_f − m v̇_d = 0
//              (constraints/mimic_coupling), and the equations of motion Tᵀ (M v̇ + h − J_cᵀ f).
// A robot without followers has T = I either way: nothing is copied or changed.
#include <Eigen/Core>
#include <vector>

#include "model/model.hpp"

namespace frugal::control {

enum class MimicMethod { Eliminate, Constrain };
const char* to_string(MimicMethod method);  // "eliminate", "constrain"

class JointCoordinates {
 public:
  struct Follower {
    int joint = -1;            // index into model.joints()
    int v = -1;                // its index in the model's v
    int driver_joint = -1;     // the ultimate driver (servoed or passive)
    int driver_reduced = -1;   // the driver's index in v_r
    int driver_variable = -1;  // the driver's index among the QP's acceleration variables
    int variable = -1;         // constrain: the follower's own variable; eliminate: -1
    double multiplier = 0;     // m
  };

  JointCoordinates(const model::Model& model, MimicMethod method);

  MimicMethod method() const { return method_; }
  bool identity() const { return followers_.empty(); }   // no mimic joint: T = I
  bool eliminated() const { return !identity() && method_ == MimicMethod::Eliminate; }
  int model_nv() const { return model_nv_; }
  int nv() const { return 6 + static_cast<int>(variable_joints_.size()); }        // QP accelerations
  int nj() const { return static_cast<int>(variable_joints_.size()); }            // of which joints
  int reduced_nv() const { return 6 + static_cast<int>(torque_joints_.size()); }  // rows of Tᵀ(…)
  // model.joints() index of joint variable i (QP variable 6 + i).
  const std::vector<int>& variable_joints() const { return variable_joints_; }
  // model.joints() index of the joint of torque row i (v_r index 6 + i): the servoed and passive joints.
  const std::vector<int>& torque_joints() const { return torque_joints_; }
  const std::vector<Follower>& followers() const { return followers_; }

  // X (k × model nv) → X T_qp (k × nv()): X T when eliminated, X otherwise. No heap allocation.
  void to_variables(const Eigen::Ref<const Eigen::MatrixXd>& X, Eigen::Ref<Eigen::MatrixXd> out) const;
  // X (model nv × k) → Tᵀ X (reduced_nv() × k). No heap allocation.
  void to_reduced_rows(const Eigen::Ref<const Eigen::MatrixXd>& X, Eigen::Ref<Eigen::MatrixXd> out) const;
  void to_reduced_vector(const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> out) const;
  // The QP's accelerations (nv()) → the model's v̇ (model nv): T v̇_r when eliminated. No heap allocation.
  void to_model(const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> v) const;

 private:
  MimicMethod method_;
  int model_nv_ = 0;
  std::vector<int> variable_joints_, torque_joints_;
  std::vector<int> variable_v_, reduced_v_;  // model v index of each QP variable / each v_r entry (base included)
  std::vector<Follower> followers_;
};

}  // namespace frugal::control

#pragma once
// Posture task: every joint toward a target configuration (the nominal standing posture),
//     v̇_j = −k (q_j − q*_j) − 2√k q̇_j          weighted w_j,
// one diagonal term per joint acceleration of the QP (JointCoordinates::variable_joints()), kept as a
// diagonal (½ w_j (v̇_j − s_j)² adds w_j to G_jj and −w_j s_j to a_j) instead of rows of R. With mimic
// joints eliminated, a follower's term w_f (m v̇_d − s_f)² is one in its driver's v̇_d, folded into the
// driver's: weight w_d + Σ w_f m², target (w_d s_d + Σ w_f m s_f) / that weight (the same objective as
// with the followers kept as variables).
//   matrix part: the per-joint weights;  vector part: s from the measured state.
#include <map>
#include <string>
#include <vector>

#include "control/config_problem.hpp"
#include "control/joint_coordinates.hpp"
#include "control/layout.hpp"
#include "control/pd.hpp"
#include "model/model.hpp"

namespace frugal::control {

struct PostureTaskConfig {
  double gain = 50;      // k [1/s²] (paper Table III)
  double weight = 5000;  // per joint (paper Table II)
  // Weights for the joints of joint groups of the robot description, replacing `weight` there; a
  // joint in two listed groups must get the same weight from both. Default: the tracking arm free.
  std::map<std::string, double> group_weights = {{"left_arm", 1.0}};
};

// Ranges: gain and weights finite and >= 0. With the model: the groups exist and agree.
void check(const PostureTaskConfig& config, ConfigChecker checker);
void check(const PostureTaskConfig& config, const model::Model& model, ConfigChecker checker);

class PostureTask {
 public:
  // Throws for unknown groups.
  PostureTask(const model::Model& model, const JointCoordinates& coordinates, const PostureTaskConfig& config);

  const PostureTaskConfig& config() const { return config_; }
  // Its variables: the joint accelerations (assigned by the controller).
  Slot variables() const { return variables_; }
  void place(Slot variables) { variables_ = variables; }

  const Eigen::VectorXd& target() const { return target_; }  // q* (nq; only the joints are used)
  void set_target(const Eigen::Ref<const Eigen::VectorXd>& q_target);
  const Eigen::VectorXd& weights() const { return weights_; }  // per joint variable (followers folded in)
  const std::vector<int>& joints() const { return joints_; }   // model.joints() index of each variable

  // Matrix part: the weights (one per joint variable).
  void update_weights(Eigen::Ref<Eigen::VectorXd> weights) const { weights = weights_; }
  // Vector part: s (one per joint variable) for the measured state (q: nq, v: nv).
  void update_targets(const model::Model& model, const Eigen::Ref<const Eigen::VectorXd>& q,
                      const Eigen::Ref<const Eigen::VectorXd>& v, Eigen::Ref<Eigen::VectorXd> s) const;

 private:
  PostureTaskConfig config_;
  PdGains gains_;
  Slot variables_;
  Eigen::VectorXd target_;
  Eigen::VectorXd weights_;
  std::vector<int> joints_;
  Eigen::VectorXd joint_weights_;  // per joint of the model (nj), the configuration's
  struct Follower {
    int joint, variable;           // an eliminated follower, its driver's joint variable
    double multiplier;
  };
  std::vector<Follower> followers_;
  std::vector<char> has_followers_;  // per joint variable
};

}  // namespace frugal::control

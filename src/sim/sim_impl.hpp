#pragma once
// Internal to src/sim (and its tests and benchmarks): the MuJoCo objects behind Simulator.
#include <mujoco/mujoco.h>

#include <Eigen/Core>
#include <vector>

#include "sim/convert.hpp"
#include "sim/simulator.hpp"

namespace frugal::sim {

struct SimImpl {
  mjModel* m = nullptr;
  mjData* d = nullptr;
  model::RobotDescription robot;
  StateLayout layout;
  std::vector<int> joint_actuator;       // motor actuator driving frugal joint j
  std::vector<double> actuator_gear;     // its gear: ctrl = τ / gear
  Eigen::VectorXd kp, kv, torque_limit;  // servo of joint j, from the description
  Eigen::VectorXd q, v;                  // measured state, frugal convention
  Eigen::VectorXd q_ref, v_ref, tau_ff, tau;  // servo inputs and the last applied torques
  Eigen::VectorXd nominal_q;             // keyframe posture with the soles on the floor
  std::vector<Push> pushes;
  std::vector<int> push_body;            // MuJoCo body id of pushes[i]
  int base_body = -1, torso_body = -1;
  std::vector<char> is_foot_body;        // per MuJoCo body: carries a sole-corner site
  std::vector<int> contact_sites;        // sole corners, left 4 then right 4
  double fall_height = 0.5;
  bool fallen = false;
  double time = 0;                       // own clock: s since reset(), the pushes' time base
  int divergence_warning = -1;           // the mjtWarning that made the state invalid (-1: none)
  int divergence_info = 0;               // its mjWarningStat::lastinfo (a DOF, a buffer size)
  double divergence_time = -1;

  SimImpl() = default;
  SimImpl(const SimImpl&) = delete;
  SimImpl& operator=(const SimImpl&) = delete;
  ~SimImpl() {
    if (d) mj_deleteData(d);
    if (m) mj_deleteModel(m);
  }
};

// Loads the description's MJCF; throws std::runtime_error naming the file on failure.
mjModel* load_mjcf(const model::RobotDescription& robot);

}  // namespace frugal::sim

#pragma once
// Internal to src/sim (and its tests and benchmarks): the MuJoCo objects behind Simulator.
#include <mujoco/mujoco.h>

#include <Eigen/Core>
#include <vector>

#include "model/mujoco_loader.hpp"
#include "sim/convert.hpp"
#include "sim/simulator.hpp"

namespace frugal::sim {

struct SimImpl {
  model::MjModelPtr owned;               // our own copy of the model (model/robot_build.hpp)
  mjModel* m = nullptr;                  // = owned.get()
  mjData* d = nullptr;
  model::RobotDescription robot;
  StateLayout layout;
  Eigen::VectorXd kp, kv, torque_limit;  // servo of joint j (0 for passive and mimic joints)
  Eigen::VectorXd q, v;                  // measured state, frugal convention
  model::ServoReference reference;       // what the servos follow, since it was set
  long reference_steps = 0;              // physics steps taken on it
  Eigen::VectorXd q_ref, v_ref, tau;     // its sample at the current step, and the last applied torques
  Eigen::VectorXd nominal_q;             // the description's posture with the soles on the floor
  std::vector<Push> pushes;
  std::vector<int> push_body;            // MuJoCo body id of pushes[i]
  int base_body = -1, torso_body = -1;
  std::vector<char> is_foot_body;        // per MuJoCo body: may touch the floor (floor_contact_bodies)
  std::vector<int> contact_sites;        // contact points, the left foot's then the right foot's
  std::vector<signed char> geom_foot;    // per MuJoCo geom: 0 left foot, 1 right foot, -1 neither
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
  }
};

}  // namespace frugal::sim

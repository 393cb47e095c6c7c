#pragma once
// Internal to src/model (and tests/bench of this layer): the MuJoCo objects behind Model and Data.
// Nothing above the model layer includes this header.
#include <mujoco/mujoco.h>

#include <Eigen/Core>
#include <string>
#include <vector>

#include "model/model.hpp"
#include "model/mujoco_loader.hpp"

namespace frugal::model {

struct ModelImpl {
  MjModelPtr owned;                  // controller's copy (model/robot_build.hpp): constraints disabled
  mjModel* m = nullptr;              // = owned.get()
  // *m with no geoms and no sites, for mj_kinematics only: a shallow copy (the same arrays) that
  // makes it place the bodies, their inertial frames and the joints' axes, and skip the geoms
  // (which nothing of the controller reads) and the sites (compute_terms places the ones asked for).
  mjModel bodies_only{};
  RobotDescription description;
  std::vector<Joint> joints;         // every hinge, in model order
  std::vector<int> joint_mj_id;      // MuJoCo joint id of joints[j]
  std::vector<int> servoed, passive, mimic;  // indices into joints by kind
  std::vector<FrameId> contact_points, left_contacts, right_contacts;
  FrameId left_hand = -1, right_hand = -1, left_foot = -1, right_foot = -1, torso = -1;
  Eigen::VectorXd nominal_q;
  double total_mass = 0;
  Eigen::Vector3d gravity = Eigen::Vector3d::Zero();
  ModelImpl() = default;
  ModelImpl(const ModelImpl&) = delete;
  ModelImpl& operator=(const ModelImpl&) = delete;
};

struct DataImpl {
  const ModelImpl* owner = nullptr;  // the model this Data was made for (checked on use)
  mjData* d = nullptr;
  // Spatial accelerations of all bodies for the current (q, v) with v̇ = 0 and without gravity,
  // in MuJoCo's com-based layout [angular; linear] (nbody×6, row i = body i). These give the
  // drifts J̇v of any point: J̇v is exactly the acceleration at zero v̇ minus gravity.
  Eigen::Matrix<double, Eigen::Dynamic, 6, Eigen::RowMajor> cacc_drift;
  DataImpl() = default;
  DataImpl(const DataImpl&) = delete;
  DataImpl& operator=(const DataImpl&) = delete;
  ~DataImpl() {
    if (d) mj_deleteData(d);
  }
};

}  // namespace frugal::model

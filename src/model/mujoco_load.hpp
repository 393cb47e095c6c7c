#pragma once
// Internal to src/model and src/sim (and their tests): the one way frugal loads an MJCF into MuJoCo.
// MuJoCo 2.2.2's XML loader keeps global state (the last parsed model), so two threads must never
// load at once; parallel studies build a controller model and a simulator in every run, so both
// layers load through this function and its single lock.
#include <mujoco/mujoco.h>

#include <string>

namespace frugal::model {

// mj_loadXML(path) under the process-wide load lock. Returns nullptr and sets error to MuJoCo's
// message on failure. The first call also installs frugal's MuJoCo warning handler (see the .cpp).
mjModel* load_mjcf_locked(const std::string& mjcf_path, std::string& error);

// For tests: how many loads went through load_mjcf_locked, and the most that ever ran at once
// (1 as long as the lock holds).
struct MujocoLoadStats {
  long loads = 0;
  int max_concurrent = 0;
};
MujocoLoadStats mujoco_load_stats();

}  // namespace frugal::model

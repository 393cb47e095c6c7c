#include "model/mujoco_load.hpp"

#include <algorithm>
#include <atomic>
#include <mutex>

namespace frugal::model {
namespace {

std::mutex g_load_mutex;
bool g_handler_installed = false;  // guarded by g_load_mutex
std::atomic<long> g_loads{0};
std::atomic<int> g_in_flight{0}, g_max_in_flight{0};

// MuJoCo prints every warning (e.g. "Nan, Inf or huge value in QACC") on stdout and appends it to
// MUJOCO_LOG.TXT in the working directory, from whichever thread steps. frugal reads mjData.warning
// after every physics step instead and reports it as the run's outcome (sim::Simulator), so the
// default handler is replaced by a silent one.
void quiet_warning(const char*) {}

}  // namespace

mjModel* load_mjcf_locked(const std::string& mjcf_path, std::string& error) {
  std::lock_guard<std::mutex> lock(g_load_mutex);
  // Set once, before any model exists: every later step (any thread) happens after this load.
  if (!g_handler_installed) {
    mju_user_warning = quiet_warning;
    g_handler_installed = true;
  }
  const int now = g_in_flight.fetch_add(1) + 1;
  int seen = g_max_in_flight.load();
  while (now > seen && !g_max_in_flight.compare_exchange_weak(seen, now)) {
  }
  char buffer[1024] = "";
  mjModel* m = mj_loadXML(mjcf_path.c_str(), nullptr, buffer, sizeof buffer);
  g_in_flight.fetch_sub(1);
  g_loads.fetch_add(1);
  error = buffer;
  return m;
}

MujocoLoadStats mujoco_load_stats() { return {g_loads.load(), g_max_in_flight.load()}; }

}  // namespace frugal::model

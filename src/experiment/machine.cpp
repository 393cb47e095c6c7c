#include "experiment/machine.hpp"

#include <fmt/format.h>

#include <fstream>
#include <thread>

namespace frugal::experiment {

MachineInfo machine_info() {
  MachineInfo m;
  std::ifstream cpuinfo("/proc/cpuinfo");
  std::string line;
  while (std::getline(cpuinfo, line)) {
    if (line.rfind("model name", 0) == 0) {
      const auto colon = line.find(':');
      if (colon != std::string::npos) {
        m.cpu_model = line.substr(colon + 1);
        m.cpu_model.erase(0, m.cpu_model.find_first_not_of(" \t"));
      }
      break;
    }
  }
  if (m.cpu_model.empty()) m.cpu_model = "unknown CPU";
  m.logical_cpus = static_cast<int>(std::thread::hardware_concurrency());
#if defined(__OPTIMIZE__) && defined(NDEBUG)
  m.build = "Release (optimized, NDEBUG)";
#elif defined(__OPTIMIZE__)
  m.build = "optimized with assertions (not NDEBUG)";
#else
  m.build = "Debug (unoptimized): effort figures are not representative";
#endif
#if defined(__clang__)
  m.compiler = fmt::format("clang {}.{}.{}", __clang_major__, __clang_minor__, __clang_patchlevel__);
#elif defined(__GNUC__)
  m.compiler = fmt::format("gcc {}.{}.{}", __GNUC__, __GNUC_MINOR__, __GNUC_PATCHLEVEL__);
#else
  m.compiler = "unknown compiler";
#endif
  return m;
}

}  // namespace frugal::experiment

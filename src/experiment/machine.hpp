#pragma once
// frugal::experiment — what the studies' figures were measured on: the CPU, the build, the compiler.
#include <string>

namespace frugal::experiment {

struct MachineInfo {
  std::string cpu_model;     // lscpu's "Model name" (from /proc/cpuinfo)
  int logical_cpus = 0;
  std::string build;         // "Release (optimized, NDEBUG)" or what the binary was compiled as
  std::string compiler;
};
MachineInfo machine_info();

}  // namespace frugal::experiment

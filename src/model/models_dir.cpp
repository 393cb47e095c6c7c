#include "model/models_dir.hpp"

#include <cstdlib>
#include <filesystem>
#include <system_error>

#ifndef FRUGAL_MODELS_DIR
#define FRUGAL_MODELS_DIR ""
#endif
#ifndef FRUGAL_INSTALL_MODELS_DIR
#define FRUGAL_INSTALL_MODELS_DIR ""
#endif
#ifndef FRUGAL_INSTALL_MODELS_RELDIR
#define FRUGAL_INSTALL_MODELS_RELDIR "share/frugal/models"
#endif

namespace frugal::model {

namespace fs = std::filesystem;

std::string models_dir() {
  if (const char* env = std::getenv("FRUGAL_MODELS_DIR"); env && *env) return env;
  std::error_code ec;
  const auto is_dir = [&ec](const fs::path& p) { return !p.empty() && fs::is_directory(p, ec); };
  // Linux: the running program's own path.
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path beside = (exe.parent_path().parent_path() / FRUGAL_INSTALL_MODELS_RELDIR).lexically_normal();
    if (is_dir(beside)) return beside.string();
  }
  if (is_dir(FRUGAL_MODELS_DIR)) return FRUGAL_MODELS_DIR;
  if (is_dir(FRUGAL_INSTALL_MODELS_DIR)) return FRUGAL_INSTALL_MODELS_DIR;
  return FRUGAL_MODELS_DIR;
}

}  // namespace frugal::model

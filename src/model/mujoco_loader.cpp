#include "model/mujoco_loader.hpp"

#include <unistd.h>

#include <atomic>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace frugal::model {
namespace {

struct VfsDeleter {
  void operator()(mjVFS* v) const {
    mj_deleteVFS(v);
    delete v;
  }
};

std::atomic<long> g_loads{0};
std::atomic<int> g_in_flight{0}, g_max_in_flight{0};
bool g_handler_installed = false;  // guarded by mujoco_load_mutex()

// MuJoCo prints every warning (e.g. "Nan, Inf or huge value in QACC") on stdout and appends it to
// MUJOCO_LOG.TXT in the working directory, from whichever thread steps. frugal reads mjData.warning
// after every physics step instead and reports it as the run's outcome (sim::Simulator), so the
// default handler is replaced by a silent one.
void quiet_warning(const char*) {}

// mj_loadXML with the lock held by the caller: counted, and the handler set before any model exists
// (every later step, in any thread, happens after this load).
mjModel* load_xml_locked(const std::string& path, const mjVFS* vfs, char* error, int error_size) {
  if (!g_handler_installed) {
    mju_user_warning = quiet_warning;
    g_handler_installed = true;
  }
  const int now = g_in_flight.fetch_add(1) + 1;
  int seen = g_max_in_flight.load();
  while (now > seen && !g_max_in_flight.compare_exchange_weak(seen, now)) {
  }
  mjModel* m = mj_loadXML(path.c_str(), vfs, error, error_size);
  g_in_flight.fetch_sub(1);
  g_loads.fetch_add(1);
  return m;
}

std::string read_and_remove(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  in.close();
  std::error_code ec;
  std::filesystem::remove(p, ec);
  return s.str();
}

}  // namespace

std::mutex& mujoco_load_mutex() {
  static std::mutex m;
  return m;
}

MujocoLoadStats mujoco_load_stats() { return {g_loads.load(), g_max_in_flight.load()}; }

CompileResult compile_file(const std::string& path) {
  CompileResult r;
  char error[1024] = "";
  std::lock_guard<std::mutex> lock(mujoco_load_mutex());
  r.model.reset(load_xml_locked(path, nullptr, error, sizeof error));
  if (!r.model) r.error = error[0] ? error : "mj_loadXML failed";
  return r;
}

CompileResult compile_text(const std::string& path, const std::string& text, const std::vector<std::string>& assets,
                           bool save_xml) {
  CompileResult r;
  char error[1024] = "";
  std::lock_guard<std::mutex> lock(mujoco_load_mutex());
  std::unique_ptr<mjVFS, VfsDeleter> vfs(new mjVFS);  // ~2 MB of names: not on the stack
  mj_defaultVFS(vfs.get());
  const std::string main_name = std::filesystem::path(path).filename().string();
  if (mj_makeEmptyFileVFS(vfs.get(), main_name.c_str(), static_cast<int>(text.size())) != 0) {
    r.error = "cannot put " + main_name + " into MuJoCo's VFS";
    return r;
  }
  const int main_index = mj_findFileVFS(vfs.get(), main_name.c_str());
  std::memcpy(vfs->filedata[main_index], text.data(), text.size());
  for (const std::string& a : assets) {
    // 2.2.2's mj_addFileVFS(vfs, dir, file) opens `file` from the working directory; (NULL, full path)
    // opens the path and stores the file name.
    const int rc = mj_addFileVFS(vfs.get(), nullptr, a.c_str());
    if (rc == 2) continue;  // the same file name twice: the caller checked that they are one file
    if (rc != 0) {
      r.error = "cannot put " + a + " into MuJoCo's VFS (code " + std::to_string(rc) + ")";
      return r;
    }
  }
  r.model.reset(load_xml_locked(path, vfs.get(), error, sizeof error));
  if (!r.model) {
    r.error = error[0] ? error : "mj_loadXML failed";
    return r;
  }
  if (save_xml) {
    static std::atomic<int> counter{0};
    const auto tmp = std::filesystem::temp_directory_path() /
                     ("frugal_model_" + std::to_string(::getpid()) + "_" + std::to_string(counter++) + ".xml");
    if (!mj_saveLastXML(tmp.string().c_str(), r.model.get(), error, sizeof error)) {
      r.error = std::string("mj_saveLastXML failed: ") + error;
      r.model.reset();
      std::error_code ec;
      std::filesystem::remove(tmp, ec);
      return r;
    }
    r.saved = read_and_remove(tmp);
  }
  return r;
}

}  // namespace frugal::model

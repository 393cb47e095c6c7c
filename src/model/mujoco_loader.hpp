#pragma once
// Internal to src/model and src/sim: every MuJoCo model compile of frugal goes through here, under
// one global mutex. MuJoCo 2.2.2's XML loader is not thread-safe (its parser keeps global state, and
// mj_saveLastXML writes the model the last mj_loadXML of any thread parsed), and a VFS is only used
// inside that lock.
#include <mujoco/mujoco.h>

#include <memory>
#include <mutex>
#include <string>
#include <vector>

namespace frugal::model {

struct MjModelDeleter {
  void operator()(mjModel* m) const {
    if (m) mj_deleteModel(m);
  }
};
using MjModelPtr = std::unique_ptr<mjModel, MjModelDeleter>;

// The one lock around mj_loadXML, mj_saveLastXML and VFS use. The first compile also replaces
// MuJoCo's warning print by a silent handler (see the .cpp).
std::mutex& mujoco_load_mutex();

// For tests: how many mj_loadXML calls went through this file (compile_file and compile_text alike),
// and the most that ever ran at once (1 as long as the lock holds).
struct MujocoLoadStats {
  long loads = 0;
  int max_concurrent = 0;
};
MujocoLoadStats mujoco_load_stats();

struct CompileResult {
  MjModelPtr model;      // null on failure
  std::string error;     // MuJoCo's message on failure
  std::string saved;     // with save_xml: mj_saveLastXML's MJCF of the compiled model
};

// Compiles a model file from disk as it is.
CompileResult compile_file(const std::string& path);

// Compiles `text` as if it were the file `path`: the text is the VFS's main file, so the files it
// refers to (includes, meshes) are looked up as for `path` (MuJoCo 2.2.2 strips a VFS name to its file
// name and falls back to the disk, relative to path's directory). `assets` are files put into the VFS
// as well (found by file name, whatever directory the text gives). With save_xml, the compiled model
// is written back as MJCF (through a temporary file, which 2.2.2 requires) inside the same lock.
CompileResult compile_text(const std::string& path, const std::string& text, const std::vector<std::string>& assets,
                           bool save_xml);

}  // namespace frugal::model

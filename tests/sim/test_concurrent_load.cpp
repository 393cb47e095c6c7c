// Every MuJoCo model load, the controller's (model::Model) and the simulator's alike, for an MJCF
// and for a URDF robot, goes through the one lock of src/model/mujoco_loader.cpp, also when parallel
// runs load at the same moment; and no other file of src/ calls MuJoCo's loader.
#include <gtest/gtest.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "model/model.hpp"
#include "model/mujoco_loader.hpp"
#include "sim/simulator.hpp"

namespace {

const std::string kKid = std::string(FRUGAL_SOURCE_DIR) + "/models/kid/robot.json";

// One run's loads: the controller's model and the simulator, which steps once.
bool load_model_and_simulator(const std::string& robot) {
  const frugal::model::Model model = frugal::model::Model::load(robot);
  frugal::sim::Simulator sim(model.description());
  sim.step();
  return model.nq() == sim.nq() && sim.q().allFinite();
}

// mj_loadXML calls of one load_model_and_simulator(robot) (a URDF compiles twice per build).
long loads_per_run(const std::string& robot) {
  const long before = frugal::model::mujoco_load_stats().loads;
  EXPECT_TRUE(load_model_and_simulator(robot));
  return frugal::model::mujoco_load_stats().loads - before;
}

TEST(MujocoLoad, ModelsAndSimulatorsOfBothRobotsLoadedFromManyThreadsTakeTheOneLock) {
  const std::string humanoid = frugal::model::default_robot_path();
  const long per_humanoid = loads_per_run(humanoid), per_kid = loads_per_run(kKid);
  ASSERT_GE(per_humanoid, 2);  // at least the model's and the simulator's
  ASSERT_GE(per_kid, 2);
  const frugal::model::MujocoLoadStats before = frugal::model::mujoco_load_stats();
  constexpr int kThreads = 6, kRounds = 2;
  std::atomic<int> ready{0};
  std::atomic<int> failures{0};
  std::vector<std::string> errors(kThreads);
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t)
    threads.emplace_back([&, t] {
      ready.fetch_add(1);
      while (ready.load() < kThreads) std::this_thread::yield();  // start together
      for (int r = 0; r < kRounds; ++r) {
        try {
          if (!load_model_and_simulator(t % 2 ? kKid : humanoid)) failures.fetch_add(1);
        } catch (const std::exception& e) {
          errors[t] = e.what();
          failures.fetch_add(1);
        }
      }
    });
  for (auto& th : threads) th.join();
  EXPECT_EQ(failures.load(), 0) << errors[0] << errors[1];
  const frugal::model::MujocoLoadStats after = frugal::model::mujoco_load_stats();
  // Every load of every thread was counted by the lock's function ...
  EXPECT_EQ(after.loads - before.loads, kRounds * (kThreads / 2) * (per_humanoid + per_kid));
  // ... and never two at once.
  EXPECT_EQ(after.max_concurrent, 1);
}

TEST(MujocoLoad, AFailedLoadReportsMujocosMessage) {
  const frugal::model::CompileResult r = frugal::model::compile_file("/nonexistent/robot.xml");
  EXPECT_EQ(r.model, nullptr);
  EXPECT_NE(r.error.find("nonexistent"), std::string::npos) << r.error;
}

// The lock only holds if nothing else calls MuJoCo's loader: src/ names mj_loadXML, mj_loadModel,
// mj_saveLastXML and the VFS functions in mujoco_loader.cpp only.
TEST(MujocoLoad, NoFileOfSrcButTheLoaderCallsMujocosLoader) {
  const char* kCalls[] = {"mj_loadXML(", "mj_loadModel(", "mj_saveLastXML(", "mj_addFileVFS(", "mj_makeEmptyFileVFS("};
  int files = 0;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(std::string(FRUGAL_SOURCE_DIR) + "/src")) {
    if (!entry.is_regular_file()) continue;
    const std::string ext = entry.path().extension().string();
    if (ext != ".cpp" && ext != ".hpp") continue;
    ++files;
    if (entry.path().filename() == "mujoco_loader.cpp") continue;
    std::ifstream in(entry.path());
    std::stringstream text;
    text << in.rdbuf();
    for (const char* call : kCalls)
      EXPECT_EQ(text.str().find(call), std::string::npos) << entry.path() << " calls " << call << " outside the load lock";
  }
  EXPECT_GT(files, 20);
}

}  // namespace

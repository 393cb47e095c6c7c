// Every MuJoCo model load, the controller's (model::Model) and the simulator's alike, goes through
// the one lock of src/model/mujoco_load.cpp, also when parallel runs load at the same moment.
#include <gtest/gtest.h>

#include <atomic>
#include <string>
#include <thread>
#include <vector>

#include "model/model.hpp"
#include "model/mujoco_load.hpp"
#include "sim/simulator.hpp"

namespace {

TEST(MujocoLoad, ModelsAndSimulatorsLoadedFromManyThreadsAtOnceTakeTheOneLock) {
  const frugal::model::MujocoLoadStats before = frugal::model::mujoco_load_stats();
  constexpr int kThreads = 6, kRounds = 3;
  std::atomic<int> ready{0};
  std::atomic<int> failures{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t)
    threads.emplace_back([&] {
      ready.fetch_add(1);
      while (ready.load() < kThreads) std::this_thread::yield();  // start together
      for (int r = 0; r < kRounds; ++r) {
        try {
          const frugal::model::Model model = frugal::model::Model::load();
          frugal::sim::Simulator sim(model.description());
          sim.step();
          if (model.nq() != sim.nq() || !sim.q().allFinite()) failures.fetch_add(1);
        } catch (const std::exception&) {
          failures.fetch_add(1);
        }
      }
    });
  for (auto& th : threads) th.join();
  EXPECT_EQ(failures.load(), 0);
  const frugal::model::MujocoLoadStats after = frugal::model::mujoco_load_stats();
  // Two loads per round (the controller's model and the simulator's): none bypassed the lock ...
  EXPECT_EQ(after.loads - before.loads, 2L * kThreads * kRounds);
  // ... and never two at once.
  EXPECT_EQ(after.max_concurrent, 1);
}

TEST(MujocoLoad, AFailedLoadReportsMujocosMessage) {
  std::string error;
  EXPECT_EQ(frugal::model::load_mjcf_locked("/nonexistent/robot.xml", error), nullptr);
  EXPECT_NE(error.find("nonexistent"), std::string::npos) << error;
}

}  // namespace

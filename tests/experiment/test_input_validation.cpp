// Every value checked where it enters (issue 17): configuration files and RunConfig values outside
// their documented ranges are reported at once with the file, the field, the value and the range;
// MuJoCo's divergence is a truthful outcome with finite outputs; killed runs' temporaries are
// removed on resume; an unusable study directory fails before any run.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "experiment/io.hpp"
#include "experiment/run.hpp"
#include "experiment/study.hpp"
#include "study_fake.hpp"

namespace fs = std::filesystem;
using namespace frugal::experiment;

namespace {

std::string fresh_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("frugal_test_input_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d.string();
}

std::string write(const std::string& dir, const std::string& name, const std::string& text) {
  const std::string path = dir + "/" + name;
  std::ofstream(path) << text;
  return path;
}

// The error of reading a config file (empty when it reads).
std::string config_error(const std::string& text) {
  static int n = 0;
  const std::string dir = fresh_dir("config");
  const std::string path = write(dir, "run" + std::to_string(n++) + ".json", text);
  try {
    read_run_config(path);
    return "";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.rfind(path, 0), 0u) << "the message must start with the file name: " << what;
    return what;
  }
}

void expect_has(const std::string& text, const std::string& part) {
  EXPECT_NE(text.find(part), std::string::npos) << "missing \"" << part << "\" in: " << text;
}

std::string validation_error(const RunConfig& c) {
  try {
    validate(c);
    return "";
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
}

}  // namespace

TEST(ConfigFile, QpSettingsOutOfRangeNameFileFieldValueAndRange) {
  std::string e = config_error(R"({"controller": {"qp": {"max_iterations": 0}}})");
  expect_has(e, "controller.qp.max_iterations: must be an integer in [1, 10000000], got 0");
  e = config_error(R"({"controller": {"qp": {"max_iterations": -1}}})");
  expect_has(e, "controller.qp.max_iterations: must be an integer in [1, 10000000], got -1");
  e = config_error(R"({"controller": {"qp": {"feasibility_tol": -1}}})");
  expect_has(e, "controller.qp.feasibility_tol: must be in (0, 1), got -1");
  EXPECT_EQ(config_error(R"({"controller": {"qp": {"max_iterations": 50, "feasibility_tol": 1e-7}}})"), "");
}

TEST(ConfigFile, TinyPhysicsStepIsRejectedInsteadOfRunningForEver) {
  const std::string e = config_error(R"({"sim": {"timestep_s": 1e-9}})");
  expect_has(e, "sim.timestep_s: must be in [1e-05, 0.01] s, got 1e-09");
  // Within the step range, the number of physics steps of a run is bounded too.
  const std::string steps = config_error(R"({"sim": {"timestep_s": 1e-5}, "duration_s": 3600})");
  expect_has(steps, "duration_s: at a physics step of 1e-05 s and 200 Hz is 360000000 physics steps, more than the limit of 10000000");
  expect_has(steps, "got 3600 s");
}

TEST(ConfigFile, NumberBeyondADoubleNamesTheFileAndLine) {
  const std::string e = config_error("{\n  \"controller\": {\n    \"hand\": {\"gain\": 1e400}\n  }\n}\n");
  expect_has(e, ":3: number 1e400 is outside the range of a double");
  EXPECT_EQ(e.find("json.exception"), std::string::npos) << e;
}

TEST(ConfigFile, EveryProblemOfAFileIsReportedAtOnce) {
  const std::string e = config_error(
      R"({"controller": {"qp": {"max_iterations": 0}, "hand": {"gain": "high", "gian": 3}, "com": {"weight_z": 1e300},
                         "posture": {"group_weights": {"left_arm": "x"}}},
          "sim": {"timestep_s": 1e-9}, "square": {"side_m": 1e300}, "duration_s": 1e9})");
  expect_has(e, "8 problems:");
  expect_has(e, "controller.hand.gain: expected a number, got string \"high\"");
  expect_has(e, "controller.hand.gian: unknown key, set to 3");
  expect_has(e, "controller.posture.group_weights.left_arm: expected a number, got string \"x\"");
  expect_has(e, "controller.com.weight_z: must be in [0, 1e+08], got 1e+300");
  expect_has(e, "controller.qp.max_iterations: must be an integer in [1, 10000000], got 0");
  expect_has(e, "sim.timestep_s: must be in [1e-05, 0.01] s, got 1e-09");
  expect_has(e, "square.side_m: must be in (0, 1] m, got 1e+300");
  expect_has(e, "duration_s: must be in (0, 3600] s, got 1e+09");
}

TEST(RunConfigRanges, EdgeValuesOfTheIssueAreClearErrors) {
  for (const double d : {1e9, 1e7, 1e300}) {
    RunConfig c;
    c.duration_s = d;
    const std::string e = validation_error(c);
    expect_has(e, "duration_s: must be in (0, 3600] s");
    EXPECT_THROW(run_simulation(c), std::invalid_argument);  // before any allocation for the run
  }
  RunConfig c;
  c.square.side_m = 1e300;
  expect_has(validation_error(c), "square.side_m: must be in (0, 1] m, got 1e+300");
  c = {};
  c.duration_s = 1e-4;
  expect_has(validation_error(c), "duration_s: must hold at least one control period");
  c = {};
  c.controller.hand.gain = 1e300;  // every QP term would overflow
  c.controller.frame_tasks.push_back({"right_hand", 100, 1e9, 1});
  const std::string gains = validation_error(c);
  expect_has(gains, "controller.hand.gain: must be in [0, 1e+07] 1/s^2, got 1e+300");
  expect_has(gains, "controller.frame_tasks[0].position_weight: must be in [0, 1e+08], got 1e+09");
  c = {};
  c.controller.control_frequency_hz = 500;
  c.sim.timestep_s = 0.01;
  expect_has(validation_error(c), "controller.control_frequency_hz: must be at most the physics rate");
  c = {};
  c.controller.qp.max_iterations = 0;
  c.controller.qp.feasibility_tol = std::nan("");
  const std::string both = validation_error(c);
  expect_has(both, "2 problems:");
  expect_has(both, "controller.qp.feasibility_tol: must be in (0, 1), got nan");
  EXPECT_EQ(validation_error(RunConfig{}), "");
}

TEST(RunSummaryJson, DivergenceRoundTripsAndOldSummariesStillRead) {
  RunSummary s;
  s.fell = true;
  s.fall_time_s = 1.012;
  s.diverged = true;
  s.divergence = "Nan, Inf or huge value in QACC at DOF 0 (MuJoCo reset the state)";
  s.control_periods = 203;
  s.duration_s = 1.015;
  s.seed = 18446744073709551615ull;
  const nlohmann::json j = to_json(s);
  EXPECT_EQ(j.at("diverged"), true);
  const RunSummary back = summary_from_json(j);
  EXPECT_TRUE(back.diverged);
  EXPECT_EQ(back.divergence, s.divergence);
  EXPECT_EQ(back.seed, s.seed);
  nlohmann::json old = j;
  old.erase("diverged");
  old.erase("divergence");
  EXPECT_FALSE(summary_from_json(old).diverged);
}

// ---- MuJoCo's divergence is reported, at the controller's time, with finite outputs ----------------

namespace {

void expect_finite_files(const std::string& dir) {
  std::ifstream csv(dir + "/trajectory.csv");
  std::string line;
  ASSERT_TRUE(std::getline(csv, line));  // header
  int rows = 0;
  while (std::getline(csv, line)) {
    ++rows;
    std::stringstream ss(line);
    std::string cell;
    int col = 0;
    while (std::getline(ss, cell, ',')) {
      ++col;
      if (col == 15) continue;  // qp_status, a word
      std::size_t used = 0;
      const double v = std::stod(cell, &used);
      ASSERT_EQ(used, cell.size()) << "row " << rows << " column " << col << ": " << cell;
      ASSERT_TRUE(std::isfinite(v)) << "row " << rows << " column " << col << ": " << cell;
    }
  }
  EXPECT_GT(rows, 0);
  std::ifstream in(dir + "/summary.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  std::function<void(const nlohmann::json&, const std::string&)> walk = [&](const nlohmann::json& v,
                                                                            const std::string& at) {
    if (v.is_object())
      for (auto it = v.begin(); it != v.end(); ++it) walk(it.value(), at + "." + it.key());
    else if (v.is_array())
      for (const auto& e : v) walk(e, at + "[]");
    else if (v.is_null())
      EXPECT_TRUE(at == ".divergence") << at << " is null";
    else if (v.is_number_float())
      EXPECT_TRUE(std::isfinite(v.get<double>())) << at;
  };
  walk(j, "");
}

}  // namespace

// 1e7 N blows the accelerations up (MuJoCo: "Nan, Inf or huge value in QACC", then its silent reset);
// 1e8 N throws the robot onto the floor within 2 ms, which the fall detection sees first. Either way
// the run ends at the push, not at MuJoCo's clock after its reset (0.002 s before).
TEST(Divergence, HugePushesEndTheRunAtTheirTime) {
  for (const double force : {1e7, 1e8}) {
    const std::string dir = fresh_dir("push" + std::to_string(static_cast<int>(std::log10(force))));
    RunConfig c;
    c.duration_s = 2.0;
    c.push = frugal::sim::Push{Eigen::Vector3d(0, force, 0), 1.0, 0.1, ""};
    const RunSummary s = run_simulation(c, dir);
    EXPECT_TRUE(s.fell) << force;
    if (force == 1e7) {
      EXPECT_TRUE(s.diverged);
      EXPECT_NE(s.divergence.find("QACC"), std::string::npos) << s.divergence;
    }
    EXPECT_FALSE(s.meets_accuracy);
    // The push starts at t = 1 s: the time is the controller's, not MuJoCo's clock after its reset.
    EXPECT_GE(s.fall_time_s, 1.0) << force;
    EXPECT_LT(s.fall_time_s, 1.1) << force;
    EXPECT_LE(s.fall_time_s, s.duration_s + 1e-12);
    EXPECT_LT(s.control_periods, 400);
    EXPECT_EQ(s.diverged, !s.divergence.empty());
    expect_finite_files(dir);
    std::ifstream in(dir + "/summary.json");
    const nlohmann::json j = nlohmann::json::parse(in);
    EXPECT_EQ(j.at("fell"), true);
    EXPECT_EQ(j.at("diverged"), s.diverged);
    if (s.diverged) EXPECT_EQ(j.at("divergence").get<std::string>(), s.divergence);
    EXPECT_NEAR(j.at("fall_time_s").get<double>(), s.fall_time_s, 1e-12);
  }
}

TEST(Divergence, AModeratePushIsNoDivergence) {
  RunConfig c;
  c.duration_s = 1.5;
  c.push = frugal::sim::Push{Eigen::Vector3d(0, 50, 0), 1.0, 0.1, ""};
  const RunSummary s = run_simulation(c);
  EXPECT_FALSE(s.diverged);
  EXPECT_FALSE(s.fell);
}

// ---- leftovers of killed runs, unusable output directories ----------------------------------------

namespace {

// A PID that no process has: a child that has exited and was reaped.
long dead_pid() {
  const pid_t child = ::fork();
  if (child == 0) ::_exit(0);
  int status = 0;
  ::waitpid(child, &status, 0);
  return child;
}

}  // namespace

TEST(StaleTemporaries, OnlyThoseOfDeadProcessesAreRemoved) {
  const std::string dir = fresh_dir("stale");
  fs::create_directories(dir + "/noise/runs");
  const std::string dead = std::to_string(dead_pid()), self = std::to_string(::getpid());
  const std::string stale = write(dir + "/noise/runs", ".f200_k18000.json.tmp." + dead + ".3", "half");
  const std::string stale_top = write(dir, ".summary.json.tmp." + dead + ".0", "half");
  const std::string own = write(dir + "/noise/runs", ".a.json.tmp." + self + ".0", "mine");
  const std::string live = write(dir + "/noise", ".b.csv.tmp.1.0", "pid 1 is alive");
  const std::string other = write(dir + "/noise/runs", ".c.json.tmp.x1.0", "not the pattern");
  const std::string kept = write(dir + "/noise/runs", "f200.json", "{}");
  EXPECT_EQ(remove_stale_temporaries(dir, 2), 2);
  EXPECT_FALSE(fs::exists(stale));
  EXPECT_FALSE(fs::exists(stale_top));
  EXPECT_TRUE(fs::exists(own));
  EXPECT_TRUE(fs::exists(live));
  EXPECT_TRUE(fs::exists(other));
  EXPECT_TRUE(fs::exists(kept));
  EXPECT_EQ(remove_stale_temporaries(dir + "/missing"), 0);
}

TEST(StaleTemporaries, AResumedStudyRemovesThoseOfAKilledOne) {
  const std::string dir = fresh_dir("resume");
  fs::create_directories(dir + "/noise/runs");
  const std::string stale =
      write(dir + "/noise/runs", ".f200_k18000.json.tmp." + std::to_string(dead_pid()) + ".0", "");
  frugal::testing::FakeLoop fake;
  run_study(StudyKind::Noise, frugal::testing::quick_options(dir, fake));
  EXPECT_GT(fake.calls.load(), 0);
  EXPECT_FALSE(fs::exists(stale));
}

TEST(StudyOutput, AnUnusableDirectoryFailsBeforeAnyRun) {
  const std::string dir = fresh_dir("unusable");
  const std::string file = write(dir, "a_file", "not a directory");
  frugal::testing::FakeLoop fake;
  const StudyOptions o = frugal::testing::quick_options(file + "/results", fake);
  try {
    run_study(StudyKind::Noise, o);
    ADD_FAILURE() << "no error for an --out below a file";
  } catch (const std::runtime_error& e) {
    expect_has(e.what(), "output directory '" + o.out_dir + "' is not usable");
  }
  EXPECT_EQ(fake.calls.load(), 0);
}

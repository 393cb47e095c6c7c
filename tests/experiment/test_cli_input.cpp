// The command line's edge values (issue 17), end to end through the built CLI (tests/common/cli.hpp):
// each ends in a clear error naming the flag or file, the value and the valid range, or in a truthful
// result.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "common/cli.hpp"

namespace fs = std::filesystem;

namespace {

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("frugal_test_cli_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

using Result = frugal::testing::CliResult;

// Every run here is time-limited: a run that would never end fails instead of hanging the suite.
Result run_frugal(const std::string& args, int timeout_s = 120, const fs::path& cwd = {}) {
  return frugal::testing::run_frugal(args, timeout_s, cwd);
}

void expect_has(const std::string& text, const std::string& part) {
  EXPECT_NE(text.find(part), std::string::npos) << "missing \"" << part << "\" in: " << text;
}

std::string write(const fs::path& path, const std::string& text) {
  std::ofstream(path) << text;
  return path.string();
}

}  // namespace

TEST(CliInput, DurationBeyondItsRangeIsAClearError) {
  REQUIRE_CLI();
  const fs::path dir = fresh_dir("duration");
  for (const char* d : {"1e9", "1e7", "1e300"}) {
    const Result r = run_frugal(std::string("simulate --duration ") + d + " --out '" + (dir / d).string() + "'");
    EXPECT_EQ(r.code, 2) << d;
    expect_has(r.err, std::string("frugal: error: --duration ") + d + ": must be in (0, 3600] s, got ");
    EXPECT_FALSE(fs::exists(dir / d / "summary.json")) << d;
  }
}

TEST(CliInput, SquareSideBeyondItsRangeIsAClearError) {
  REQUIRE_CLI();
  const fs::path dir = fresh_dir("side");
  const Result r = run_frugal("simulate --side 1e300 --duration 0.5 --out '" + dir.string() + "'");
  EXPECT_EQ(r.code, 2);
  expect_has(r.err, "--side 1e300: must be in (0, 1] m, got 1e+300");
  EXPECT_FALSE(fs::exists(dir / "trajectory.csv"));
}

TEST(CliInput, SeedOutsideUnsigned64BitsIsAClearError) {
  REQUIRE_CLI();
  const fs::path dir = fresh_dir("seed");
  for (const char* s : {"-1", "18446744073709551616", "1e3", "12abc"}) {
    const Result r = run_frugal(std::string("simulate --noise 1e-3 --duration 0.05 --seed '") + s + "' --out '" +
                                dir.string() + "'");
    EXPECT_EQ(r.code, 2) << s;
    expect_has(r.err, std::string("--seed ") + s + ": the noise seed must be an integer in [0, 18446744073709551615]");
  }
  // The largest one is a seed like any other.
  const Result ok = run_frugal("simulate --noise 1e-3 --duration 0.05 --seed 18446744073709551615 --out '" +
                               dir.string() + "'");
  ASSERT_EQ(ok.code, 0) << ok.err;
  std::ifstream in(dir / "summary.json");
  EXPECT_EQ(nlohmann::json::parse(in).at("seed").get<std::uint64_t>(), 18446744073709551615ull);
}

TEST(CliInput, RenderDistanceNanIsAClearError) {
  REQUIRE_CLI();
  const fs::path dir = fresh_dir("render");
  for (const std::string flag : {"--distance nan", "--distance -1", "--elevation inf", "--azimuth nan"}) {
    const Result r = run_frugal("render " + flag + " --out '" + (dir / "robot.png").string() + "'");
    EXPECT_NE(r.code, 0) << flag;
    expect_has(r.err, flag.substr(0, flag.find(' ')));
    expect_has(r.err, "must be a number in");
    EXPECT_FALSE(fs::exists(dir / "robot.png")) << flag;
  }
}

TEST(CliInput, ConfigFileProblemsNameTheFileFieldValueAndRange) {
  REQUIRE_CLI();
  const fs::path dir = fresh_dir("config");
  struct Case {
    const char* json;
    const char* expected;
  };
  const Case cases[] = {
      {R"({"controller": {"qp": {"max_iterations": 0}}})",
       "controller.qp.max_iterations: must be an integer in [1, 10000000], got 0"},
      {R"({"controller": {"qp": {"max_iterations": -1}}})", "controller.qp.max_iterations: must be an integer in [1, 10000000], got -1"},
      {R"({"controller": {"qp": {"feasibility_tol": -1}}})", "controller.qp.feasibility_tol: must be in (0, 1), got -1"},
      {R"({"sim": {"timestep_s": 1e-9}})", "sim.timestep_s: must be in [1e-05, 0.01] s, got 1e-09"},
      {R"({"controller": {"hand": {"gain": -3}}})", "controller.hand.gain: must be in [0, 1e+07] 1/s^2, got -3"},
      {"{\"duration_s\":\n 1e400}", ":2: number 1e400 is outside the range of a double"},
  };
  int i = 0;
  for (const Case& c : cases) {
    const std::string file = write(dir / ("run" + std::to_string(i++) + ".json"), c.json);
    const Result r =
        run_frugal("simulate --config '" + file + "' --duration 0.05 --out '" + (dir / "out").string() + "'");
    EXPECT_EQ(r.code, 2) << c.json;
    expect_has(r.err, "frugal: error: " + file);
    expect_has(r.err, c.expected);
  }
  // Every problem of the file at once (the file is checked on its own, before the flags).
  const std::string file =
      write(dir / "many.json", R"({"controller": {"qp": {"max_iterations": 0}}, "sim": {"timestep_s": 1e-9}})");
  const Result r = run_frugal("simulate --config '" + file + "' --side 2 --out '" + (dir / "out").string() + "'");
  EXPECT_EQ(r.code, 2);
  expect_has(r.err, "2 problems:");
  expect_has(r.err, "controller.qp.max_iterations: must be an integer in [1, 10000000], got 0");
  expect_has(r.err, "sim.timestep_s: must be in [1e-05, 0.01] s, got 1e-09");
  EXPECT_FALSE(fs::exists(dir / "out" / "summary.json"));
}

TEST(CliInput, HugePushesEndTheRunAtTheirTime) {
  REQUIRE_CLI();
  for (const char* force : {"1e7", "1e8"}) {
    const fs::path dir = fresh_dir(std::string("push") + force);
    const Result r =
        run_frugal(std::string("simulate --duration 2 --push-force ") + force + " --out '" + dir.string() + "'", 120,
                   dir);
    ASSERT_EQ(r.code, 0) << r.err;
    // 1e7 N: MuJoCo's QACC warning; 1e8 N: the robot is on the floor 2 ms after the push.
    expect_has(r.out, std::string(force) == "1e7" ? "DIVERGED at t = 1.0" : "FELL at t = 1.0");
    EXPECT_EQ(r.out.find("stood for the whole run"), std::string::npos) << r.out;
    EXPECT_EQ(r.out.find("WARNING"), std::string::npos) << "MuJoCo's own print: " << r.out;
    std::ifstream in(dir / "summary.json");
    const nlohmann::json j = nlohmann::json::parse(in);
    EXPECT_EQ(j.at("fell"), true) << force;
    EXPECT_EQ(j.at("diverged"), std::string(force) == "1e7") << force;
    EXPECT_GE(j.at("fall_time_s").get<double>(), 1.0) << force;
    EXPECT_LT(j.at("fall_time_s").get<double>(), 1.1) << force;
    EXPECT_FALSE(fs::exists(dir / "MUJOCO_LOG.TXT"));
  }
}

TEST(CliInput, QpBoundsErrorNamesTheFileWithExactNumbers) {
  REQUIRE_CLI();
  const fs::path dir = fresh_dir("qp");
  const std::string file = write(dir / "l_above_u.qp",
                                 "1 1\nG 1\n0 0 1.0\na 1\n0.0\nC 1\n0 0 1.0\nl 1\n1e-9\nu 1\n0\nlb 1\n-inf\nub 1\ninf\n"
                                 "c0 0.0\nend\n");
  const Result r = run_frugal("qp solve '" + file + "'");
  EXPECT_NE(r.code, 0);
  expect_has(r.err, file);
  expect_has(r.err, "1e-09");
  EXPECT_EQ(r.err.find("0.000000"), std::string::npos) << r.err;
}

TEST(CliInput, StudyIntoAnUnusableDirectoryFailsAtOnce) {
  REQUIRE_CLI();
  const fs::path dir = fresh_dir("study");
  const std::string file = write(dir / "a_file", "x");
  const Result r = run_frugal("study noise --quick --no-progress --out '" + file + "/results'", 60);
  EXPECT_EQ(r.code, 2);
  expect_has(r.err, "output directory '" + file + "/results' is not usable");
}

TEST(CliInput, RobotFlagProblemsNameTheFileAndTheField) {
  REQUIRE_CLI();
  const fs::path dir = fresh_dir("robot");
  std::ifstream shipped(std::string(FRUGAL_SOURCE_DIR) + "/models/humanoid/robot.json");
  std::stringstream text;
  text << shipped.rdbuf();
  std::string huge = text.str();
  const std::string fall = "\"fall_height_m\": 0.5";
  ASSERT_NE(huge.find(fall), std::string::npos);
  std::string far = huge;
  huge.replace(huge.find(fall), fall.size(), "\"fall_height_m\": 1e400");
  far.replace(far.find(fall), fall.size(), "\"fall_height_m\": 1e300");
  // Beside the shipped model, so that only the edited value is wrong.
  const fs::path models = fs::path(FRUGAL_SOURCE_DIR) / "models" / "humanoid";
  fs::copy(models, dir / "h", fs::copy_options::recursive);
  const std::string huge_file = write(dir / "h" / "huge.json", huge), far_file = write(dir / "h" / "far.json", far);
  struct Case {
    std::string robot, expected;
  };
  const Case cases[] = {
      {(dir / "missing.json").string(), "cannot open the file"},
      {(dir / "h").string(), "is a directory, not a robot description file"},
      {huge_file, "number 1e400 (line "},
      {far_file, "field \"fall_height_m\": expected a finite number ≥ -1000 and ≤ 1000 [m], got 1e+300"},
  };
  for (const Case& c : cases) {
    const Result r = run_frugal("simulate --robot '" + c.robot + "' --duration 0.05 --out '" + (dir / "out").string() + "'");
    EXPECT_NE(r.code, 0) << c.robot;
    expect_has(r.err, "robot description " + fs::path(c.robot).lexically_normal().string());
    expect_has(r.err, c.expected);
    EXPECT_EQ(r.err.find("json.exception"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir / "out" / "summary.json"));
  }
}

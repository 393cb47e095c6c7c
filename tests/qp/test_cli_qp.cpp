// `frugal qp solve` and `frugal qp replay` end to end, through the built CLI (tests/common/cli.hpp:
// `make test` builds it; a missing binary fails these tests).
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "../../bench/qp_family.hpp"
#include "common/cli.hpp"
#include "qp/qp_file.hpp"

namespace fs = std::filesystem;

namespace {

using Result = frugal::testing::CliResult;
using frugal::testing::run_frugal;

fs::path testdata_dir() {
  if (const char* env = std::getenv("FRUGAL_TESTDATA")) return env;
  return FRUGAL_TESTDATA_DIR;
}

}  // namespace

TEST(CliQp, SolveJsonMatchesTheReferenceObjective) {
  REQUIRE_CLI();
  const fs::path file = testdata_dir() / "maros_meszaros" / "HS21.qp";
  if (!fs::exists(file)) GTEST_SKIP() << "test data not found: " << file;
  const Result r = run_frugal("qp solve '" + file.string() + "' --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["status"], "optimal");
  EXPECT_NEAR(j["objective"].get<double>(), -99.96, 1e-9);  // reference, c0 = -100 included
  ASSERT_EQ(j["x"].size(), 2u);
  EXPECT_NEAR(j["x"][0].get<double>(), 2.0, 1e-9);
  EXPECT_NEAR(j["x"][1].get<double>(), 0.0, 1e-9);
  EXPECT_GE(j["iterations"].get<int>(), 1);
  EXPECT_GT(j["solve_time_us"].get<double>(), 0.0);
  for (const char* k : {"stationarity", "primal", "complementarity", "dual_sign"}) EXPECT_LE(j["kkt"][k].get<double>(), 1e-9) << k;
}

TEST(CliQp, SolveHumanSummaryAndNonConvexStatus) {
  REQUIRE_CLI();
  const fs::path dir = testdata_dir() / "maros_meszaros";
  if (!fs::exists(dir / "QAFIRO.qp")) GTEST_SKIP() << "test data not found";
  Result r = run_frugal("qp solve '" + (dir / "HS35.qp").string() + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("optimal"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("1.111111111"), std::string::npos) << r.out;  // reference 1.1111111e-01
  // A semidefinite G is an outcome (non_convex), not an error; --proximal solves it.
  r = run_frugal("qp solve '" + (dir / "QAFIRO.qp").string() + "' --json");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["status"], "non_convex");
  r = run_frugal("qp solve '" + (dir / "QAFIRO.qp").string() + "' --json --proximal");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["status"], "optimal");
  EXPECT_NEAR(j["objective"].get<double>(), -1.5907818, 1e-6 * 1.6);
}

TEST(CliQp, BadInputIsANonZeroExitWithAMessage) {
  REQUIRE_CLI();
  Result r = run_frugal("qp solve /nonexistent/x.qp");
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.err.find("/nonexistent/x.qp"), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty());
  const fs::path bad = fs::temp_directory_path() / ("frugal_cli_bad_" + std::to_string(::getpid()) + ".qp");
  std::ofstream(bad) << "2 1\nG 1\n0 0 1.0\na 3\n";
  r = run_frugal("qp solve '" + bad.string() + "' --json");
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.err.find(bad.string() + ":4: expected count 2 after 'a', found '3'"), std::string::npos) << r.err;
  fs::remove(bad);
  r = run_frugal("qp replay /nonexistent/dir");
  EXPECT_NE(r.code, 0);
  EXPECT_FALSE(r.err.empty());
}

TEST(CliQp, ReplayReportsTimingIterationsAndDeviation) {
  REQUIRE_CLI();
  const fs::path dir = fs::temp_directory_path() / ("frugal_cli_replay_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const frugal::bench::QpFamily family;
  frugal::qp::Problem p;
  for (int k = 0; k < 30; ++k) {
    family.fill(k, p);
    char name[32];
    std::snprintf(name, sizeof name, "step_%04d.qp", k);
    frugal::qp::write_qp_file((dir / name).string(), p);
  }
  Result r = run_frugal("qp replay '" + dir.string() + "' --update-ratio 10 --warm-start --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["problems"], 30);
  EXPECT_EQ(j["update_ratio"], 10);
  EXPECT_EQ(j["warm_start"], true);
  EXPECT_EQ(j["statuses"]["optimal"], 30);
  EXPECT_GT(j["median_solve_us"].get<double>(), 0.0);
  EXPECT_LE(j["median_solve_us"].get<double>(), j["p99_solve_us"].get<double>());
  EXPECT_LE(j["median_solve_us"].get<double>(), j["median_total_us"].get<double>());
  EXPECT_GT(j["max_deviation_inf"].get<double>(), 0.0);  // frozen matrices move the solution
  ASSERT_EQ(j["steps"].size(), 30u);
  EXPECT_EQ(j["steps"][0]["name"], "step_0000");
  EXPECT_EQ(j["steps"][0]["refactorized"], true);
  EXPECT_EQ(j["steps"][1]["refactorized"], false);
  EXPECT_EQ(j["steps"][10]["refactorized"], true);
  EXPECT_LE(j["steps"][10]["deviation_inf"].get<double>(), 1e-7);  // a fresh factorization: exact
  r = run_frugal("qp replay '" + dir.string() + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("median"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("p99"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("optimal 30"), std::string::npos) << r.out;
  fs::remove_all(dir);
}

// The inputs that broke the reader or the solver (tests/qp/data/fuzz_findings, found by mutation
// fuzzing at 80aa533, README there; tests/qp/data/fuzz_regressions, found by scripts/fuzz.sh since):
// each one must get a correct answer or a truthful status, at a cost bounded by its size.
//   - every input passes the fuzz target's checks (fuzz/qp_input_check.hpp);
//   - the solver's answer on each finding: the expected status, and for Optimal the exact optimum
//     of tests/qp/exact_qp.py (rational arithmetic) and an independent check of the KKT conditions;
//   - `frugal qp solve FILE --json` (and `qp replay` on the directory) within a few seconds and a
//     few tens of MB: the cost the findings describe was minutes and gigabytes.
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "../../fuzz/qp_input_check.hpp"
#include "qp/qp_file.hpp"
#include "qp/solver.hpp"

namespace fs = std::filesystem;
using frugal::qp::Problem;
using frugal::qp::Status;

namespace {

fs::path data_dir() {
  if (const char* env = std::getenv("FRUGAL_TESTDATA")) return env;
  return FRUGAL_TESTDATA_DIR;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::vector<fs::path> inputs() {
  std::vector<fs::path> files;
  for (const char* dir : {"fuzz_findings", "fuzz_regressions"})
    for (const auto& e : fs::recursive_directory_iterator(data_dir() / dir))
      if (e.is_regular_file() && e.path().extension() != ".md") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  return files;
}

// Runs argv with stdout and stderr to files; its wall time, peak RSS and exit code.
struct ProcessRun {
  int code = -1;
  double seconds = 0;
  long max_rss_kb = 0;
  std::string out, err;
};
ProcessRun run_process(const std::vector<std::string>& argv) {
  const fs::path out = fs::temp_directory_path() / ("frugal_findings_out_" + std::to_string(::getpid()));
  const fs::path err = fs::temp_directory_path() / ("frugal_findings_err_" + std::to_string(::getpid()));
  ProcessRun r;
  const auto t0 = std::chrono::steady_clock::now();
  const pid_t pid = ::fork();
  if (pid == 0) {
    std::freopen(out.c_str(), "w", stdout);
    std::freopen(err.c_str(), "w", stderr);
    std::vector<char*> args;
    for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    ::execv(args[0], args.data());
    ::_exit(127);
  }
  int status = 0;
  rusage ru{};
  ::wait4(pid, &status, 0, &ru);
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.max_rss_kb = ru.ru_maxrss;
  r.out = slurp(out);
  r.err = slurp(err);
  fs::remove(out);
  fs::remove(err);
  return r;
}

// The exact optimum by tests/qp/exact_qp.py, from the solver's x as the candidate.
nlohmann::json exact_optimum(const fs::path& file, const Eigen::VectorXd& x) {
  std::vector<std::string> argv = {"/usr/bin/python3", std::string(FRUGAL_SOURCE_DIR) + "/tests/qp/exact_qp.py", file.string()};
  for (Eigen::Index j = 0; j < x.size(); ++j) {
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.17g", x[j]);
    argv.push_back(buf);
  }
  const ProcessRun r = run_process(argv);
  EXPECT_EQ(r.code, 0) << r.err;
  return nlohmann::json::parse(r.out);
}

}  // namespace

// Every input that ever failed passes what the fuzz target checks.
TEST(FuzzFindings, EveryInputThatEverFailedPassesTheChecks) {
  const std::vector<fs::path> files = inputs();
  ASSERT_GE(files.size(), 22u) << "fuzz inputs not found under " << data_dir();
  for (const fs::path& f : files) EXPECT_EQ(frugal::fuzz::check_qp_input(slurp(f)), "") << f;
}

// The solver's answer on each finding of the mutation fuzzing: what it must be, checked against
// the exact optimum and an independent KKT check.
TEST(FuzzFindings, EachFindingGetsACorrectAnswerOrATruthfulStatus) {
  struct Expect {
    const char* file;
    const char* parse_error;  // the start of the reader's message after "FILE:", or nullptr
    bool exact = true;        // compare with exact_qp.py (small n only)
  };
  const Expect cases[] = {
      {"wrong_optimal_HS35_G1e-150.qp", nullptr},
      {"wrong_optimal_HS268_G1e-16.qp", nullptr},     // x* ≈ 1e16: a primal residual of 40 is rounding there
      {"wrong_infeasible_HS35_G1e-16.qp", nullptr},   // x = 0 is feasible: optimal, not infeasible
      {"wrong_optimal_HS35_a1e150.qp", nullptr},
      {"wrong_optimal_a1.8e308.qp", nullptr},         // x* = (0, 2), objective 16
      {"wrong_optimal_primal_inf_C1e307.qp", nullptr},
      {"wrong_optimal_row_1e155.qp", nullptr},        // x* = (1, 0)
      {"nan_objective_bounds1e300.qp", nullptr},      // x* ≈ 1e300: the objective is +inf, not NaN
      {"slow_diag_n2000.qp", nullptr, false},         // separable: x = clamp(−a/g) but x0 ≥ 1
      {"parser_accepts_plusminus.qp", "3: expected number, found '+-1.0'"},
      {"hang_diag_n10000.qp", "1: expected n and m whose dense G (n×n) and C (m×n) fit in 256 MiB"},
      {"slow_header_only_10000.qp", "1: expected n and m whose dense G"},
      {"slow_header_only_10000_m10000.qp", "1: expected n and m whose dense G"},
  };
  for (const Expect& c : cases) {
    SCOPED_TRACE(c.file);
    const fs::path file = data_dir() / "fuzz_findings" / c.file;
    ASSERT_TRUE(fs::exists(file)) << file;
    if (c.parse_error) {
      try {
        frugal::qp::read_qp_file(file.string());
        ADD_FAILURE() << "accepted";
      } catch (const frugal::qp::ParseError& e) {
        EXPECT_EQ(std::string(e.what()).rfind(file.string() + ":" + c.parse_error, 0), 0u) << e.what();
      }
      continue;
    }
    const Problem p = frugal::qp::read_qp_file(file.string());
    frugal::qp::Solver s;
    s.setup(p.n(), p.m());
    ASSERT_EQ(s.factorize(p.G, p.C), Status::NotSolved);
    ASSERT_EQ(s.solve(p.a, p.l, p.u, p.xl, p.xu), Status::Optimal);
    EXPECT_FALSE(std::isnan(s.info().objective));
    const frugal::qp::KKTResiduals r = frugal::fuzz::independent_relative_kkt(p, s.x(), s.active_set(), 1e-9);
    EXPECT_LE(r.stationarity, 1e-9);
    EXPECT_LE(r.primal, 1e-9);
    EXPECT_LE(r.complementarity, 1e-9);
    EXPECT_LE(r.dual_sign, 1e-9);
    if (!c.exact) continue;
    const nlohmann::json exact = exact_optimum(file, s.x());
    ASSERT_TRUE(exact.contains("x")) << exact.dump();
    double x_inf = 0, dev = 0;
    for (int j = 0; j < p.n(); ++j) {
      const double xj = exact["x"][j].get<double>();
      x_inf = std::max(x_inf, std::abs(xj));
      dev = std::max(dev, std::abs(xj - s.x()[j]));
    }
    // (S268's G has a condition number near 1e5: 1e-10 leaves room for what that costs.)
    EXPECT_LE(dev, 1e-10 * x_inf) << "exact " << exact.dump();
    if (exact["objective"].is_null()) {
      EXPECT_EQ(s.info().objective + p.c0, std::numeric_limits<double>::infinity());
    } else {
      const double f = exact["objective"].get<double>();
      EXPECT_NEAR(s.info().objective + p.c0, f + p.c0, 1e-12 * std::max(1.0, std::abs(f)));
    }
  }
  // slow_diag_n2000: x0 ≥ 1 holds x0 at 1, every other x_j = −a_j/G_jj = −1.
  const Problem p = frugal::qp::read_qp_file((data_dir() / "fuzz_findings" / "slow_diag_n2000.qp").string());
  frugal::qp::Solver s;
  s.setup(p.n(), p.m());
  ASSERT_EQ(s.factorize(p.G, p.C), Status::NotSolved);
  ASSERT_EQ(s.solve(p.a, p.l, p.u, p.xl, p.xu), Status::Optimal);
  Eigen::VectorXd expected = Eigen::VectorXd::Constant(p.n(), -1.0);
  expected[0] = 1.0;
  EXPECT_EQ(s.x(), expected);
}

// The cost of each finding through the CLI, as measured with /usr/bin/time -v in the issue: they
// took up to 205 s and 11.7 GB. Bounds far above what they take now (well under a second, a
// few MB above the CLI's own 7 MB, the 32 MB of slow_diag_n2000's dense G), not timings.
TEST(FuzzFindings, TheCliHandlesEachFindingCheaply) {
  const std::string frugal = std::string(FRUGAL_BINARY_DIR) + "/frugal";
  ASSERT_TRUE(fs::exists(frugal)) << frugal << " not built";
  for (const auto& e : fs::directory_iterator(data_dir() / "fuzz_findings")) {
    const fs::path f = e.path();
    std::vector<std::string> argv = {frugal, "qp", e.is_directory() ? "replay" : "solve", f.string(), "--json"};
    if (f.extension() == ".md") continue;
    const ProcessRun r = run_process(argv);
    SCOPED_TRACE(f.filename().string());
    std::printf("  %-40s exit %d, %.3f s, peak RSS %.1f MB\n", f.filename().c_str(), r.code, r.seconds, r.max_rss_kb / 1024.0);
    std::fflush(stdout);  // (else the next fork's child writes the buffer again)
    EXPECT_LT(r.seconds, 10.0);
    EXPECT_LT(r.max_rss_kb, 96 * 1024);
    if (r.code == 0) {
      const auto j = nlohmann::json::parse(r.out);
      if (!e.is_directory()) EXPECT_EQ(j["status"], "optimal");
    } else {
      // A clear error naming the file and a line (the CLI's exit code for errors is 2).
      EXPECT_EQ(r.code, 2);
      EXPECT_NE(r.err.find(".qp:"), std::string::npos) << r.err;
    }
  }
}

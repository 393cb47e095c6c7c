// replay(): the controller's frozen-matrix schedule on a recorded sequence. Checked against
// independent fresh solves: R = 1 cold reproduces the exact solutions bit for bit, warm starts
// reach the same optimum in fewer iterations, and a frozen step is the exact optimum of the
// frozen-matrix QP (G, C of its block's first problem with its own vectors).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "../../bench/qp_family.hpp"
#include "peak_memory.hpp"
#include "qp/qp_file.hpp"
#include "qp/replay.hpp"

namespace fs = std::filesystem;
using frugal::bench::QpFamily;
using frugal::qp::Problem;
using frugal::qp::ReplayOptions;
using frugal::qp::Status;

namespace {

const std::vector<Problem>& sequence() {
  static const std::vector<Problem> seq = QpFamily().sequence(120);
  return seq;
}

int count(const frugal::qp::ReplayResult& r, Status s) { return r.status_counts[static_cast<int>(s)]; }

}  // namespace

TEST(Replay, ColdEveryProblemReproducesTheExactSolutions) {
  ReplayOptions o;
  o.update_ratio = 1;
  const auto r = frugal::qp::replay(sequence(), o);
  ASSERT_EQ(r.steps.size(), sequence().size());
  EXPECT_EQ(count(r, Status::Optimal), int(sequence().size()));
  EXPECT_EQ(r.deviations_compared, int(sequence().size()));
  EXPECT_EQ(r.exact_not_optimal, 0);
  EXPECT_EQ(r.max_deviation_inf, 0.0);  // same data, same algorithm: bit-identical
  for (const auto& s : r.steps) {
    EXPECT_TRUE(s.refactorized);
    EXPECT_GT(s.factorize_us, 0.0);
    EXPECT_GT(s.solve_us, 0.0);
  }
  EXPECT_GT(r.mean_iterations, 10.0);
  EXPECT_LE(r.median_solve_us, r.p99_solve_us);
  EXPECT_LE(r.median_solve_us, r.median_total_us);
  EXPECT_LE(r.p99_solve_us, r.p99_total_us);
}

TEST(Replay, WarmStartReachesTheSameOptimumInFewerIterations) {
  for (int r : {1, 5}) {
    SCOPED_TRACE("update ratio " + std::to_string(r));
    ReplayOptions cold, warm;
    cold.update_ratio = warm.update_ratio = r;
    warm.warm_start = true;
    const auto rc = frugal::qp::replay(sequence(), cold);
    const auto rw = frugal::qp::replay(sequence(), warm);
    EXPECT_EQ(count(rw, Status::Optimal), int(sequence().size()));
    // Both solve the same (frozen-matrix) problems to the same unique optimum.
    EXPECT_LE(rw.max_deviation_inf - rc.max_deviation_inf, 1e-7);
    for (std::size_t k = 0; k < rw.steps.size(); ++k)
      EXPECT_NEAR(rw.steps[k].deviation_inf, rc.steps[k].deviation_inf, 1e-7) << k;
    // After a refactorization the warm start re-adds its whole active set (each add counts as an
    // iteration), so it only saves the drops; with frozen matrices it keeps its factorized state.
    if (r == 1) EXPECT_LT(rw.mean_iterations, rc.mean_iterations);
    else EXPECT_LT(rw.mean_iterations, 0.5 * rc.mean_iterations);
    std::printf("R = %d: mean iterations cold %.1f, warm %.1f\n", r, rc.mean_iterations, rw.mean_iterations);
  }
}

TEST(Replay, FrozenStepsSolveTheFrozenMatrixQpExactly) {
  ReplayOptions o;
  o.update_ratio = 10;
  o.warm_start = true;
  o.keep_solutions = true;
  const auto& seq = sequence();
  const auto r = frugal::qp::replay(seq, o);
  frugal::qp::Solver s;
  s.setup(QpFamily::kN, QpFamily::kM);
  double frozen_max = 0;
  for (std::size_t k = 0; k < seq.size(); ++k) {
    const auto& st = r.steps[k];
    EXPECT_EQ(st.refactorized, k % 10 == 0) << k;
    ASSERT_EQ(st.status, Status::Optimal) << k;
    const Problem& block = seq[k - k % 10];
    ASSERT_EQ(s.factorize(block.G, block.C), Status::NotSolved);
    ASSERT_EQ(s.solve(seq[k].a, seq[k].l, seq[k].u, seq[k].xl, seq[k].xu), Status::Optimal);
    EXPECT_LE((st.x - s.x()).lpNorm<Eigen::Infinity>(), 1e-7 * (1 + s.x().lpNorm<Eigen::Infinity>())) << k;
    if (k % 10) frozen_max = std::max(frozen_max, st.deviation_inf);
    else EXPECT_LE(st.deviation_inf, 1e-7) << k;
  }
  // Freezing changes the answer (the matrices drift), but only a little on a slow sequence.
  EXPECT_GT(frozen_max, 1e-9);
  EXPECT_EQ(r.max_deviation_inf, frozen_max);
  std::printf("R = 10 warm: max deviation from the exact solutions %.3e, mean iterations %.2f\n", frozen_max,
              r.mean_iterations);
}

TEST(Replay, FromADirectoryOfQpFilesInNameOrder) {
  const fs::path dir = fs::temp_directory_path() / ("frugal_replay_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const auto& seq = sequence();
  std::vector<Problem> first(seq.begin(), seq.begin() + 25);
  for (std::size_t k = 0; k < first.size(); ++k) {
    char name[32];
    std::snprintf(name, sizeof name, "step_%04zu.qp", k);
    frugal::qp::write_qp_file((dir / name).string(), first[k]);
  }
  std::ofstream(dir / "notes.txt") << "ignored";
  ASSERT_EQ(frugal::qp::list_qp_files(dir.string()).size(), first.size());
  ReplayOptions o;
  o.update_ratio = 5;
  o.warm_start = true;
  const auto from_files = frugal::qp::replay_directory(dir.string(), o);
  const auto in_memory = frugal::qp::replay(first, o);
  ASSERT_EQ(from_files.steps.size(), first.size());
  for (std::size_t k = 0; k < first.size(); ++k) {
    char name[32];
    std::snprintf(name, sizeof name, "step_%04zu", k);
    EXPECT_EQ(from_files.steps[k].name, name);
    EXPECT_EQ(from_files.steps[k].iterations, in_memory.steps[k].iterations) << k;
    EXPECT_EQ(from_files.steps[k].deviation_inf, in_memory.steps[k].deviation_inf) << k;  // files are exact
  }
  fs::remove_all(dir);
}

TEST(Replay, Misuse) {
  std::vector<Problem> mixed(sequence().begin(), sequence().begin() + 3);
  ReplayOptions o;
  o.update_ratio = 0;
  EXPECT_THROW(frugal::qp::replay(mixed, o), std::invalid_argument);
  EXPECT_THROW(frugal::qp::replay({}, {}), std::invalid_argument);
  mixed[2].C.conservativeResize(91, Eigen::NoChange);
  mixed[2].l.conservativeResize(91);
  mixed[2].u.conservativeResize(91);
  try {
    frugal::qp::replay(mixed, {});
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(mixed[2].name), std::string::npos) << e.what();
  }
  EXPECT_THROW(frugal::qp::list_qp_files("/nonexistent/frugal"), std::runtime_error);
  const fs::path empty = fs::temp_directory_path() / ("frugal_replay_empty_" + std::to_string(::getpid()));
  fs::create_directories(empty);
  EXPECT_THROW(frugal::qp::list_qp_files(empty.string()), std::runtime_error);  // no .qp files
  fs::remove_all(empty);
}

TEST(Replay, MedianAndPercentile) {
  EXPECT_EQ(frugal::qp::median({3, 1, 2}), 2);
  EXPECT_EQ(frugal::qp::median({4, 1, 3, 2}), 2.5);
  std::vector<double> v(100);
  for (int i = 0; i < 100; ++i) v[i] = 100 - i;  // 1..100 reversed
  EXPECT_EQ(frugal::qp::percentile_nearest_rank(v, 0.99), 99);
  EXPECT_EQ(frugal::qp::percentile_nearest_rank(v, 1.0), 100);
  EXPECT_EQ(frugal::qp::percentile_nearest_rank(v, 0.0), 1);
  EXPECT_TRUE(std::isnan(frugal::qp::median({})));
}

// Every file's header is compared with the first one's before the file is parsed: the fuzz finding
// (one recorded controller QP whose header says n = 10000) and a header that fits the reader's
// budget but not the sequence are rejected at that file's header line, cheaply.
TEST(Replay, AWrongHeaderIsRejectedBeforeTheFileIsRead) {
  const fs::path finding = fs::path(FRUGAL_TESTDATA_DIR) / "fuzz_findings" / "slow_replay_header_10000";
  ASSERT_TRUE(fs::exists(finding / "000040.qp")) << finding;
  const fs::path dir = fs::temp_directory_path() / ("frugal_replay_header_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::copy(finding, dir);
  for (const auto& e : fs::directory_iterator(dir)) fs::permissions(e.path(), fs::perms::owner_write, fs::perm_options::add);
  for (const char* bad_header : {"", "73 92"}) {
    if (*bad_header) {
      std::ifstream in(dir / "000040.qp");
      std::stringstream ss;
      ss << in.rdbuf();
      std::string text = ss.str();
      const auto at = text.find("10000 92");
      ASSERT_NE(at, std::string::npos);
      text.replace(at, 8, bad_header);
      std::ofstream(dir / "000040.qp") << text;
    }
    const std::string file = (dir / "000040.qp").string();
    const auto cost = frugal::testing::run_in_child([&] {
      try {
        frugal::qp::replay_directory(dir.string());
      } catch (const frugal::qp::ParseError& e) {
        const std::string what = e.what();
        if (what.rfind(file + ":2: expected ", 0) != 0) throw;
        return *bad_header ? what.find("expected dimensions '72 92' as in 000033.qp") != std::string::npos
                           : what.find("fit in 256 MiB") != std::string::npos;
      }
      return false;
    });
    EXPECT_TRUE(cost.ok) << bad_header << ": " << cost.error;
    EXPECT_LT(cost.extra_peak_kb, 16 * 1024) << bad_header;
  }
  fs::remove_all(dir);
}

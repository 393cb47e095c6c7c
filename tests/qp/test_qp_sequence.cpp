// The .qps sequence format (qp/qp_sequence.hpp): exact round trip, shared patterns, clear errors; and
// the recorded closed-loop sequences of the benchmarks (bench/data/qp_sequences/) load and every QP in
// them solves optimal with small KKT residuals, cold and replayed as the benchmark does.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>

#include "qp/qp_sequence.hpp"
#include "qp/replay.hpp"
#include "qp/solver.hpp"

namespace fs = std::filesystem;
using namespace frugal::qp;

namespace {

std::string temp_path(const std::string& name) {
  return (fs::temp_directory_path() / ("frugal_test_qps_" + name + "_" + std::to_string(::getpid()) + ".qps")).string();
}

Problem small_problem(int k) {
  Problem p;
  p.G = Eigen::MatrixXd::Zero(3, 3);
  p.G << 4, 1, 0, 1, 3, 0, 0, 0, 2;
  p.G(2, 2) += 0.1 * k;
  p.a = Eigen::Vector3d(1, -2, 0.5 * k);
  p.C = Eigen::MatrixXd::Zero(2, 3);
  p.C << 1, 1, 0, 0, 1, -1;
  if (k == 2) p.C(1, 0) = 0.25;  // a new pattern for C only
  const double inf = std::numeric_limits<double>::infinity();
  p.l = Eigen::Vector2d(-1, 0);
  p.u = Eigen::Vector2d(inf, 0);
  p.xl = Eigen::Vector3d(-inf, -1, -inf);
  p.xu = Eigen::Vector3d(inf, 1, 1e-3 * k);
  p.c0 = 0.125 * k;
  return p;
}

void expect_same(const Problem& a, const Problem& b) {
  EXPECT_EQ(a.G, b.G);
  EXPECT_EQ(a.a, b.a);
  EXPECT_EQ(a.C, b.C);
  EXPECT_EQ(a.l, b.l);
  EXPECT_EQ(a.u, b.u);
  EXPECT_EQ(a.xl, b.xl);
  EXPECT_EQ(a.xu, b.xu);
  EXPECT_EQ(a.c0, b.c0);
}

std::string read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}
void write_bytes(const std::string& path, const std::string& b) { std::ofstream(path, std::ios::binary) << b; }

void expect_parse_error(const std::string& path, const std::string& part) {
  try {
    read_qp_sequence(path);
    ADD_FAILURE() << "no error, expected " << part;
  } catch (const ParseError& e) {
    EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
  }
}

}  // namespace

TEST(QpSequence, RoundTripIsExactAndSharesPatterns) {
  std::vector<Problem> ps;
  for (int k = 0; k < 4; ++k) ps.push_back(small_problem(k));
  const std::string path = temp_path("round");
  write_qp_sequence(path, ps);
  const std::vector<Problem> back = read_qp_sequence(path);
  ASSERT_EQ(back.size(), ps.size());
  for (std::size_t k = 0; k < ps.size(); ++k) expect_same(ps[k], back[k]);
  EXPECT_EQ(back[3].name, "000003");
  // Header 20 bytes; per problem 1 flag byte, 14 doubles of vectors (112 bytes), the values of G (4
  // upper nonzeros) and C (4, 5 in problem 2), and a pattern (4 + 4 per entry) where it is new: G in
  // problem 0 only, C in problems 0, 2 and 3 (3 is back to 4 entries).
  const std::size_t expected = 20 + (1 + 52 + 52 + 112) + (1 + 32 + 32 + 112) + (1 + 32 + 64 + 112) + (1 + 32 + 52 + 112);
  EXPECT_EQ(fs::file_size(path), expected);

  // Damaged files: clear errors naming the problem.
  const std::string good = read_bytes(path);
  write_bytes(path, "NOTAQPS!" + good.substr(8));
  expect_parse_error(path, "magic");
  write_bytes(path, good.substr(0, good.size() - 3));
  expect_parse_error(path, "truncated");
  write_bytes(path, good + "x");
  expect_parse_error(path, "trailing bytes");
  std::string reuse = good;
  reuse[20] = 1;  // problem 0 claims G's pattern of a previous problem
  write_bytes(path, reuse);
  expect_parse_error(path, "problem 0: a pattern reused");
  std::remove(path.c_str());

  std::vector<Problem> bad = ps;
  bad[1].G(0, 1) = 7;  // asymmetric
  EXPECT_THROW(write_qp_sequence(path, bad), std::invalid_argument);
  bad = ps;
  bad[2].a.resize(4);
  EXPECT_THROW(write_qp_sequence(path, bad), std::invalid_argument);
  EXPECT_FALSE(fs::exists(path));
}

// The recorded sequences of bench/data/qp_sequences: every QP solves optimal cold with small KKT
// residuals; replayed frozen and warm as the benchmark does, every solve is optimal too.
TEST(QpSequence, RecordedBenchSequencesSolveOptimal) {
  for (const char* name : {"walk", "push"}) {
    SCOPED_TRACE(name);
    const std::string path = std::string(FRUGAL_SOURCE_DIR) + "/bench/data/qp_sequences/" + name + ".qps";
    const std::vector<Problem> seq = read_qp_sequence(path);
    ASSERT_GE(seq.size(), 100u);
    Solver solver;
    solver.setup(seq.front().n(), seq.front().m());
    int with_inequality = 0;
    for (const Problem& p : seq) {
      solver.factorize(p.G, p.C);
      ASSERT_EQ(solver.solve(p.a, p.l, p.u, p.xl, p.xu), Status::Optimal) << p.name;
      const KKTResiduals& r = solver.info().kkt_relative;
      EXPECT_LT(r.stationarity, 1e-9) << p.name;
      EXPECT_LT(r.primal, 1e-9) << p.name;
      EXPECT_LT(r.complementarity, 1e-9) << p.name;
      EXPECT_LT(r.dual_sign, 1e-9) << p.name;
      int inequalities = 0;
      for (const ActiveConstraint& a : solver.active_set()) inequalities += a.side != ActiveConstraint::Side::Equal;
      with_inequality += inequalities > 0;
    }
    // Both sequences were chosen for their binding inequalities.
    EXPECT_GT(with_inequality, static_cast<int>(seq.size()) / 10);
    for (int ratio : {5, 20}) {
      ReplayOptions o;
      o.update_ratio = ratio;
      o.warm_start = true;
      const ReplayResult r = replay(seq, o);
      EXPECT_EQ(r.status_counts[static_cast<int>(Status::Optimal)], static_cast<int>(seq.size())) << ratio;
      // Each frozen solve was compared with its own exact solve (how far apart they are is what the
      // benchmark reports: up to thousands of N of contact force in the pushed sequence at R = 20).
      EXPECT_EQ(r.deviations_compared, static_cast<int>(seq.size())) << ratio;
      EXPECT_TRUE(std::isfinite(r.max_deviation_inf)) << ratio;
    }
  }
}

// Settings::factor_precision = Single: J in float, products in double, the solution refined in
// double. Checked against the double solver on the controller-like family (cold and warm under
// frozen matrices), on the recorded walk and push sequences, and on the Maros–Meszaros problems the
// double solver passes: Optimal means the double check confirmed it (independent residuals small),
// x agrees with the double solve to a stated tolerance, and where single precision does not make
// it, the status says so (never a wrong Optimal).
#include <gtest/gtest.h>

#include <Eigen/QR>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <map>
#include <random>
#include <stdexcept>
#include <string>

#include "../../bench/qp_family.hpp"
#include "qp/qp_file.hpp"
#include "qp/qp_sequence.hpp"
#include "qp/replay.hpp"
#include "qp/solver.hpp"

namespace frugal::qp {
namespace {

Settings single() {
  Settings s;
  s.factor_precision = FactorPrecision::Single;
  return s;
}

// ‖x_single − x_double‖∞ relative to max(1, ‖x_double‖∞): what the refinement leaves.
constexpr double kAgreement = 1e-4;
// How many of the strictly convex Maros–Meszaros problems single precision does not solve (measured).
constexpr int kMarosMeszarosSingleFailures = 1;  // QPCBOEI1 (numerical_failure)

double relative_gap(const Eigen::VectorXd& xs, const Eigen::VectorXd& xd) {
  return (xs - xd).lpNorm<Eigen::Infinity>() / std::max(1.0, xd.lpNorm<Eigen::Infinity>());
}

// The independent residuals (solver.hpp's kkt_residuals) of an Optimal single-precision solve are of
// the double solve's size.
void expect_confirmed(const Problem& p, const Solver& s, const std::string& what) {
  const KKTResiduals r = kkt_residuals(p.G, p.a, p.C, p.l, p.u, p.xl, p.xu, s.x(), s.active_set());
  // (Against the size of the terms that cancel in Gx + a − Cᵀy − z, as the solver's check.)
  Eigen::VectorXd terms = p.a.cwiseAbs() + p.G.cwiseAbs() * s.x().cwiseAbs();
  for (const ActiveConstraint& c : s.active_set()) {
    if (c.kind == ActiveConstraint::Kind::Row) terms += std::abs(c.multiplier) * p.C.row(c.index).transpose().cwiseAbs();
    else terms[c.index] += std::abs(c.multiplier);
  }
  const double scale = std::max(1.0, terms.maxCoeff());
  EXPECT_LE(r.stationarity, 1e-6 * scale) << what;
  // (As the solver's check: a violation against the row's size times ‖x‖∞, here the largest row's.)
  const double row = p.m() > 0 ? p.C.rowwise().norm().maxCoeff() : 1.0;
  EXPECT_LE(r.primal, 1e-6 * std::max(1.0, row) * std::max(1.0, s.x().lpNorm<Eigen::Infinity>())) << what;
  EXPECT_LE(r.dual_sign, 1e-9 * scale) << what;
}

TEST(Precision, SettingIsValidated) {
  Settings s;
  s.factor_precision = static_cast<FactorPrecision>(7);
  Solver solver;
  try {
    solver.setup(3, 1, s);
    FAIL() << "an invalid factor_precision was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("factor_precision"), std::string::npos) << e.what();
  }
  EXPECT_EQ(to_string(FactorPrecision::Single), "single");
  EXPECT_EQ(to_string(FactorPrecision::Double), "double");
  EXPECT_EQ(Settings{}.factor_precision, FactorPrecision::Double);
}

// The controller-like family: every problem cold (a factorization each), and frozen for 10 problems
// with warm starts (the controller's cheap end), single against double.
TEST(Precision, ControllerFamilyMatchesDouble) {
  const bench::QpFamily family;
  constexpr int kCount = 300, kRatio = 10;
  Solver sd, ss, wd, ws;
  sd.setup(family.n(), family.m());
  ss.setup(family.n(), family.m(), single());
  wd.setup(family.n(), family.m());
  ws.setup(family.n(), family.m(), single());
  Problem p;
  double worst_cold = 0, worst_warm = 0;
  for (int k = 0; k < kCount; ++k) {
    family.fill(k, p);
    ASSERT_EQ(sd.factorize(p.G, p.C), Status::NotSolved);
    ASSERT_EQ(ss.factorize(p.G, p.C), Status::NotSolved);
    ASSERT_EQ(sd.solve(p.a, p.l, p.u, p.xl, p.xu), Status::Optimal) << k;
    ASSERT_EQ(ss.solve(p.a, p.l, p.u, p.xl, p.xu), Status::Optimal) << "cold " << k;
    expect_confirmed(p, ss, "cold " + std::to_string(k));
    worst_cold = std::max(worst_cold, relative_gap(ss.x(), sd.x()));
    if (k % kRatio == 0) {
      ASSERT_EQ(wd.factorize(p.G, p.C), Status::NotSolved);
      ASSERT_EQ(ws.factorize(p.G, p.C), Status::NotSolved);
    }
    // Frozen G and C from the block's first problem, this problem's vectors.
    const Status std_ = wd.solve(p.a, p.l, p.u, p.xl, p.xu, &wd.active_set());
    const Status sts = ws.solve(p.a, p.l, p.u, p.xl, p.xu, &ws.active_set());
    ASSERT_EQ(std_, Status::Optimal) << k;
    ASSERT_EQ(sts, Status::Optimal) << "warm " << k;
    worst_warm = std::max(worst_warm, relative_gap(ws.x(), wd.x()));
  }
  EXPECT_LE(worst_cold, kAgreement);
  EXPECT_LE(worst_warm, kAgreement);
  std::printf("family, %d problems: max relative |x_single - x_double| cold %.2e, warm frozen (r = %d) %.2e\n", kCount,
              worst_cold, kRatio, worst_warm);
}

// The recorded closed-loop sequences, replayed frozen and warm as the benchmark does: every single
// solve is Optimal and x agrees with the double replay's.
TEST(Precision, RecordedSequencesMatchDouble) {
  for (const char* name : {"walk", "push"}) {
    const std::string path = std::string(FRUGAL_SOURCE_DIR) + "/bench/data/qp_sequences/" + name + ".qps";
    const std::vector<Problem> seq = read_qp_sequence(path);
    ASSERT_FALSE(seq.empty()) << name;
    for (const int ratio : {1, 5, 20}) {
      ReplayOptions o;
      o.update_ratio = ratio;
      o.warm_start = true;
      o.compare_exact = false;
      o.keep_solutions = true;
      const ReplayResult d = replay(seq, o);
      o.settings = single();
      const ReplayResult s = replay(seq, o);
      ASSERT_EQ(d.steps.size(), s.steps.size());
      double worst = 0;
      for (std::size_t k = 0; k < s.steps.size(); ++k) {
        ASSERT_EQ(d.steps[k].status, Status::Optimal) << name << " r=" << ratio << " step " << k;
        EXPECT_EQ(s.steps[k].status, Status::Optimal) << name << " r=" << ratio << " step " << k;
        if (s.steps[k].status == Status::Optimal) worst = std::max(worst, relative_gap(s.steps[k].x, d.steps[k].x));
      }
      EXPECT_LE(worst, kAgreement) << name << " r=" << ratio;
      std::printf("%s, r = %d, warm: max relative |x_single - x_double| %.2e\n", name, ratio, worst);
    }
  }
}

std::string mm_dir() {
  const char* env = std::getenv("FRUGAL_TESTDATA");
  return std::string(env && *env ? env : FRUGAL_TESTDATA_DIR) + "/maros_meszaros";
}

// The strictly convex Maros–Meszaros problems (all of which the double solver solves): single
// precision either gives Optimal, confirmed by the independent residuals and close to the double x,
// or says NumericalFailure. Which ones it solves is pinned, so that a regression shows.
TEST(Precision, MarosMeszarosOptimalOrSaysSo) {
  ASSERT_TRUE(std::filesystem::exists(mm_dir() + "/reference.csv")) << mm_dir();
  int solved = 0, failed = 0, total = 0;
  std::string failures;
  for (const auto& entry : std::filesystem::directory_iterator(mm_dir())) {
    if (entry.path().extension() != ".qp") continue;
    const Problem p = read_qp_file(entry.path().string());
    const std::string name = entry.path().stem().string();
    Solver d;
    d.setup(p.n(), p.m());
    if (d.factorize(p.G, p.C) != Status::NotSolved) continue;  // PSD: the proximal tests' problems
    if (d.solve(p.a, p.l, p.u, p.xl, p.xu) != Status::Optimal) continue;
    Solver s;
    s.setup(p.n(), p.m(), single());
    ASSERT_EQ(s.factorize(p.G, p.C), Status::NotSolved) << name;
    const Status st = s.solve(p.a, p.l, p.u, p.xl, p.xu);
    ++total;
    if (st == Status::Optimal) {
      ++solved;
      expect_confirmed(p, s, name);
      const double objective_gap = std::abs(s.info().objective - d.info().objective);
      EXPECT_LE(objective_gap, 1e-6 * std::max(1.0, std::abs(d.info().objective))) << name;
    } else {
      ++failed;
      failures += " " + name;
      EXPECT_TRUE(st == Status::NumericalFailure || st == Status::MaxIterations) << name << ": " << to_string(st);
    }
    std::printf("  %-10s n=%4d m=%4d  %s (double: %d iterations, single: %d)\n", name.c_str(), p.n(), p.m(),
                std::string(to_string(st)).c_str(), d.info().iterations, s.info().iterations);
  }
  std::printf("Maros–Meszaros strictly convex: single precision optimal on %d of %d; not optimal:%s\n", solved, total,
              failures.c_str());
  EXPECT_GE(total, 19);
  EXPECT_EQ(failed, kMarosMeszarosSingleFailures) << failures;
}

// Hessians up to too ill-conditioned for a float J (κ(G) up to 1e14, so κ(L) = 1e7 against float's
// 6e-8): the single solve either agrees with the double one (the refinement converged and the
// check confirmed it) or says it did not make it, never an Optimal with another x.
TEST(Precision, IllConditionedIsNotAWrongOptimal) {
  const int n = 12, m = 4;
  int optimal = 0, failed = 0;
  for (const double decades : {4.0, 8.0, 10.0, 12.0, 14.0}) {
    std::mt19937 rng(5);
    std::normal_distribution<double> g;
    const Eigen::MatrixXd Q = Eigen::MatrixXd::NullaryExpr(n, n, [&] { return g(rng); });
    const Eigen::MatrixXd U = Eigen::HouseholderQR<Eigen::MatrixXd>(Q).householderQ();
    Eigen::VectorXd eig(n);
    for (int i = 0; i < n; ++i) eig[i] = std::pow(10.0, decades * i / (n - 1));
    Problem p;
    p.G = U * eig.asDiagonal() * U.transpose();
    p.G = 0.5 * (p.G + p.G.transpose()).eval();
    p.C = Eigen::MatrixXd::NullaryExpr(m, n, [&] { return g(rng); });
    p.a = Eigen::VectorXd::NullaryExpr(n, [&] { return 1e3 * g(rng); });
    const double inf = std::numeric_limits<double>::infinity();
    p.l = Eigen::VectorXd::Constant(m, 1.0);
    p.u = Eigen::VectorXd::Constant(m, inf);
    p.xl = Eigen::VectorXd::Constant(n, -inf);
    p.xu = Eigen::VectorXd::Constant(n, inf);
    Solver d, s;
    d.setup(n, m);
    s.setup(n, m, single());
    ASSERT_EQ(d.factorize(p.G, p.C), Status::NotSolved);
    ASSERT_EQ(s.factorize(p.G, p.C), Status::NotSolved);
    const Status sd = d.solve(p.a, p.l, p.u, p.xl, p.xu);
    const Status st = s.solve(p.a, p.l, p.u, p.xl, p.xu);
    if (st == Status::Optimal) {
      ++optimal;
      ASSERT_EQ(sd, Status::Optimal) << decades;
      EXPECT_LE(relative_gap(s.x(), d.x()), 1e-6) << "kappa(G) = 1e" << decades;
    } else {
      ++failed;
      EXPECT_EQ(st, Status::NumericalFailure) << decades;
    }
    std::printf("kappa(G) = 1e%g: double %s, single %s, relative |x_single - x_double| %.2e\n", decades,
                std::string(to_string(sd)).c_str(), std::string(to_string(st)).c_str(), relative_gap(s.x(), d.x()));
  }
  EXPECT_GE(optimal, 1);  // the well-conditioned end is solved
}

}  // namespace
}  // namespace frugal::qp

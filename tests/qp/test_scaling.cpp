// The solver's transformed path (solver.cpp, factorize_transformed): separable variables in closed
// form, equilibration when the magnitudes leave [2^-64, 2^64], and what it costs in memory.
// Checked against the same problems solved without the transformation (their solutions map
// exactly: scaling by powers of two), against known optima, and by an independent KKT check.
#include <gtest/gtest.h>
#include <malloc.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <random>

#include "../../fuzz/qp_input_check.hpp"
#include "qp/qp_file.hpp"
#include "qp/solver.hpp"
#include "random_qp.hpp"

namespace frugal::qp {
namespace {

using testing::KnownQP;
using testing::make_known_qp;
using testing::RandomSpec;

constexpr double kInf = std::numeric_limits<double>::infinity();

KnownQP random_known(std::mt19937& rng, int n, int m) {
  RandomSpec s;
  s.n = n;
  s.m = m;
  s.p_eq = 0.2;
  s.p_bounded = 0.6;
  s.cond = 1e3;
  return make_known_qp(s, rng);
}

double rel_diff(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  return (a - b).lpNorm<Eigen::Infinity>() / std::max(1e-300, b.lpNorm<Eigen::Infinity>());
}

void expect_confirmed(const Problem& p, const Solver& s, const char* what) {
  const KKTResiduals r = frugal::fuzz::independent_relative_kkt(p, s.x(), s.active_set(), s.settings().feasibility_tol);
  EXPECT_LE(r.stationarity, 1e-8) << what;
  EXPECT_LE(r.primal, 1e-8) << what;
  EXPECT_LE(r.complementarity, 1e-8) << what;
  EXPECT_LE(r.dual_sign, 1e-8) << what;
}

// A problem with separable variables appended (diagonal G, in no row of C, some bounded, some
// fixed) has the same solution on the original variables, and the closed form on the others;
// warm starts from its active set, update_G and update_C keep it so.
TEST(Transform, SeparableVariablesAreSolvedInClosedForm) {
  std::mt19937 rng(41);
  std::normal_distribution<double> N(0, 1);
  for (int trial = 0; trial < 20; ++trial) {
    const KnownQP k = random_known(rng, 12, 10);
    const Problem& base = k.p;
    const int extra = 7, n = base.n() + extra;
    Problem p;
    p.G = Eigen::MatrixXd::Zero(n, n);
    p.G.topLeftCorner(base.n(), base.n()) = base.G;
    p.C = Eigen::MatrixXd::Zero(base.m(), n);
    p.C.leftCols(base.n()) = base.C;
    p.a.resize(n);
    p.xl.resize(n);
    p.xu.resize(n);
    p.a.head(base.n()) = base.a;
    p.xl.head(base.n()) = base.xl;
    p.xu.head(base.n()) = base.xu;
    p.l = base.l;
    p.u = base.u;
    Eigen::VectorXd expected(extra);
    for (int e = 0; e < extra; ++e) {
      const int j = base.n() + e;
      p.G(j, j) = std::exp(N(rng));
      p.a[j] = 3 * N(rng);
      p.xl[j] = e % 3 == 0 ? -kInf : -0.5;
      p.xu[j] = e == 4 ? -0.5 : (e % 2 ? 0.5 : kInf);  // e = 4: fixed at −0.5
      expected[e] = std::clamp(-p.a[j] / p.G(j, j), p.xl[j], p.xu[j]);
    }
    Solver ref, s;
    ref.setup(base.n(), base.m());
    s.setup(n, p.m());
    ASSERT_EQ(ref.factorize(base.G, base.C), Status::NotSolved);
    ASSERT_EQ(s.factorize(p.G, p.C), Status::NotSolved);
    ASSERT_EQ(ref.solve(base.a, base.l, base.u, base.xl, base.xu), Status::Optimal);
    ASSERT_EQ(s.solve(p.a, p.l, p.u, p.xl, p.xu), Status::Optimal) << trial;
    EXPECT_LE(rel_diff(s.x().head(base.n()), ref.x()), 1e-12) << trial;
    EXPECT_EQ(s.x().tail(extra), expected) << trial;
    EXPECT_NEAR(s.info().objective,
                ref.info().objective + (0.5 * p.G.diagonal().tail(extra).cwiseProduct(expected) + p.a.tail(extra)).dot(expected),
                1e-10 * std::max(1.0, std::abs(ref.info().objective)));
    expect_confirmed(p, s, "cold");
    // A warm start from the active set (the separable variables' bounds included).
    const std::vector<ActiveConstraint> warm = s.active_set();
    ASSERT_EQ(s.solve(p.a, p.l, p.u, p.xl, p.xu, &warm), Status::Optimal);
    EXPECT_LE(rel_diff(s.x().head(base.n()), ref.x()), 1e-12) << trial;
    // update_G / update_C stay on the transformed path; a G that couples a separable variable
    // leaves it, and one that decouples it again comes back.
    Problem q = p;
    q.G.topLeftCorner(base.n(), base.n()) *= 2.0;
    ASSERT_EQ(s.update_G(q.G), Status::NotSolved);
    ASSERT_EQ(s.solve(q.a, q.l, q.u, q.xl, q.xu), Status::Optimal);
    expect_confirmed(q, s, "update_G");
    q.C.col(base.n() + 1) = Eigen::VectorXd::Constant(q.m(), 0.25);  // couples one through C
    ASSERT_EQ(s.update_C(q.C), Status::NotSolved);
    ASSERT_EQ(s.solve(q.a, q.l, q.u, q.xl, q.xu), Status::Optimal);
    expect_confirmed(q, s, "update_C");
    Solver fresh;
    fresh.setup(n, q.m());
    ASSERT_EQ(fresh.factorize(q.G, q.C), Status::NotSolved);
    ASSERT_EQ(fresh.solve(q.a, q.l, q.u, q.xl, q.xu), Status::Optimal);
    EXPECT_LE(rel_diff(s.x(), fresh.x()), 1e-10) << trial;
  }
}

// Powers of two scale a QP exactly: G → σ D G D, a → σ D a, C → E C D, rows' bounds → E·bounds,
// variables' bounds → D⁻¹·bounds, and then x → D⁻¹x. Problems scaled that way far outside
// [2^-64, 2^64] (rows, variables, the objective, together and apart) must give the scaled image of
// the unscaled solution, Optimal, with the multipliers mapped back.
TEST(Transform, EquilibrationRecoversTheUnscaledSolution) {
  std::mt19937 rng(43);
  std::uniform_int_distribution<int> coin(0, 1);
  int solved = 0;
  for (int trial = 0; trial < 60; ++trial) {
    const KnownQP k = random_known(rng, 10, 12);
    const Problem& p = k.p;
    Solver ref;
    ref.setup(p.n(), p.m());
    ASSERT_EQ(ref.factorize(p.G, p.C), Status::NotSolved);
    ASSERT_EQ(ref.solve(p.a, p.l, p.u, p.xl, p.xu), Status::Optimal);
    const int kind = trial % 4;  // rows, variables, objective, all three
    Eigen::VectorXd D = Eigen::VectorXd::Ones(p.n()), E = Eigen::VectorXd::Ones(p.m());
    double sigma = 1;
    if (kind == 0 || kind == 3)
      for (int i = 0; i < p.m(); ++i) E[i] = std::ldexp(1.0, coin(rng) ? 200 : -150);
    if (kind == 1 || kind == 3)
      for (int j = 0; j < p.n(); ++j) D[j] = std::ldexp(1.0, coin(rng) ? 90 : -70);
    if (kind == 2 || kind == 3) sigma = std::ldexp(1.0, coin(rng) ? 300 : -300);
    Problem q = p;
    q.G = sigma * D.asDiagonal() * p.G * D.asDiagonal();
    q.a = sigma * D.cwiseProduct(p.a);
    q.C = E.asDiagonal() * p.C * D.asDiagonal();
    q.l = E.cwiseProduct(p.l);
    q.u = E.cwiseProduct(p.u);
    q.xl = p.xl.cwiseQuotient(D);
    q.xu = p.xu.cwiseQuotient(D);
    // Rows of norm 2^-150 are below the default zero_row_tol, which would skip them as all-zero.
    Settings keep_rows;
    keep_rows.zero_row_tol = 0;
    Solver s;
    s.setup(q.n(), q.m(), keep_rows);
    ASSERT_EQ(s.factorize(q.G, q.C), Status::NotSolved) << trial;
    const Status st = s.solve(q.a, q.l, q.u, q.xl, q.xu);
    EXPECT_EQ(st, Status::Optimal) << "trial " << trial << " kind " << kind;
    if (st != Status::Optimal) continue;
    ++solved;
    const Eigen::VectorXd x_back = s.x().cwiseProduct(D);
    EXPECT_LE(rel_diff(x_back, ref.x()), 1e-9) << "trial " << trial << " kind " << kind;
    expect_confirmed(q, s, "scaled");
    // The multipliers map back too: y = E ỹ / σ for the rows, z = z̃ / (σ D) for the bounds.
    for (const ActiveConstraint& c : s.active_set()) {
      const bool row = c.kind == ActiveConstraint::Kind::Row;
      const double back = c.multiplier * (row ? E[c.index] / sigma : 1.0 / (sigma * D[c.index]));
      for (const ActiveConstraint& r : ref.active_set())
        if (r.kind == c.kind && r.index == c.index && r.side == c.side)
          EXPECT_NEAR(back, r.multiplier, 1e-7 * std::max(1.0, std::abs(r.multiplier))) << trial;
    }
  }
  EXPECT_EQ(solved, 60);
}

// The sweep: small Maros–Meszaros problems with G multiplied by factors from 1e-150 to
// 1e150 (27 of 36 answers were wrong). Every answer must be a confirmed Optimal (checked
// independently, in long double) or NumericalFailure, never Infeasible (each has a feasible point).
//
// The same in every build type: builds differ in rounding only (FMA contraction with
// -march=native and GNU mode, none on baseline x86-64, another order of sums under other -O
// levels or clang; -ffast-math is refused by solver.cpp, whose infinite bounds and finiteness
// checks need IEEE semantics). A status is decided by comparing relative residuals with 1e-6,
// so it cannot depend on those flags when every answer clears that line by a wide margin: an
// Optimal's residuals are ≤ 1e-7, a NumericalFailure's ≥ 1e-3. (G × 1e-8 stays unscaled, inside
// [2^-64, 2^64], and its x comes out of the dual steps from the unconstrained minimum near 1e8:
// about 1e-8 of relative residual, 40 times below the line.) The expected status of each case is
// written here, so every build CI runs (Release -march=native, the sanitizer build without it)
// checks the same table. (HS118 × 1e-150 is an LP in all but name: its unconstrained minimum lies
// near 1e154 and the dual steps from there lose every digit of the vertex near 100.)
TEST(Transform, MarosMeszarosWithGScaledFromTinyToHuge) {
  const std::filesystem::path dir = std::filesystem::path(FRUGAL_TESTDATA_DIR) / "maros_meszaros";
  const double factors[] = {1e-150, 1e-16, 1e-8, 1e8, 1e16, 1e150};
  struct Case {
    const char* name;
    const char* expected;  // one letter per factor: O optimal, F numerical_failure
  };
  const Case cases[] = {{"HS21", "OOOOOO"}, {"HS35", "OOOOOO"},   {"HS76", "OOOOOO"},
                        {"HS118", "FOOOOO"}, {"HS268", "OOOOOO"}, {"QPTEST", "OOOOOO"}};
  int optimal = 0;
  for (const Case& c : cases) {
    const Problem base = read_qp_file((dir / (std::string(c.name) + ".qp")).string());
    for (int f = 0; f < 6; ++f) {
      const double factor = factors[f];
      SCOPED_TRACE(std::string(c.name) + " G x " + std::to_string(factor));
      Problem p = base;
      p.G *= factor;
      Solver s;
      s.setup(p.n(), p.m());
      ASSERT_EQ(s.factorize(p.G, p.C), Status::NotSolved);
      const Status st = s.solve(p.a, p.l, p.u, p.xl, p.xu);
      const KKTResiduals& rel = s.info().kkt_relative;
      const double worst = std::max({rel.stationarity, rel.primal, rel.complementarity, rel.dual_sign});
      std::printf("  %-7s G x %-7g %-17s worst relative KKT residual %.1e, objective %.10g\n", c.name, factor,
                  std::string(to_string(st)).c_str(), worst, s.info().objective);
      EXPECT_EQ(st, c.expected[f] == 'O' ? Status::Optimal : Status::NumericalFailure) << to_string(st);
      EXPECT_FALSE(std::isnan(s.info().objective));
      EXPECT_TRUE(s.x().allFinite());
      if (st != Status::Optimal) {
        EXPECT_GE(worst, 1e-3);  // far from the line: no build can call it Optimal
        continue;
      }
      ++optimal;
      EXPECT_LE(worst, 1e-7);  // far from the line: no build can call it a failure
      const KKTResiduals r = frugal::fuzz::independent_relative_kkt(p, s.x(), s.active_set(), 1e-9);
      EXPECT_LE(std::max({r.stationarity, r.primal, r.complementarity, r.dual_sign}), 1e-7);
    }
  }
  std::printf("  %d of 36 optimal, the others numerical_failure\n", optimal);
}

// Memory follows what the solver uses: n = 4000 variables with a diagonal G and one row on a
// single variable (3999 separable) costs O(n), where the fourteen dense n×n work matrices would be
// 1.8 GB; a coupled problem beyond the budget gets a clear error before anything is allocated.
TEST(Transform, LargeSeparableProblemCostsLinearMemory) {
  const int n = 4000;
  Eigen::MatrixXd G = Eigen::MatrixXd::Zero(n, n);
  G.diagonal().setOnes();
  Eigen::MatrixXd C = Eigen::MatrixXd::Zero(1, n);
  C(0, 0) = 1.0;
  const Eigen::VectorXd a = Eigen::VectorXd::Ones(n), l = Eigen::VectorXd::Ones(1), u = Eigen::VectorXd::Constant(1, kInf);
  const Eigen::VectorXd xl = Eigen::VectorXd::Constant(n, -kInf), xu = Eigen::VectorXd::Constant(n, kInf);
  const std::size_t before = mallinfo2().uordblks + mallinfo2().hblkhd;
  Solver s;
  s.setup(n, 1);
  ASSERT_EQ(s.factorize(G, C), Status::NotSolved);
  ASSERT_EQ(s.solve(a, l, u, xl, xu), Status::Optimal);
  const std::size_t after = mallinfo2().uordblks + mallinfo2().hblkhd;
  const double mb = double(after - before) / (1 << 20);
  std::printf("  n = %d, one row: the solver holds %.2f MB\n", n, mb);
  EXPECT_LT(mb, 4.0);
  Eigen::VectorXd expected = -a;
  expected[0] = 1.0;
  EXPECT_EQ(s.x(), expected);
}

TEST(Transform, BeyondTheDenseBudgetIsAClearError) {
  // The copies of C: 2·m·n doubles.
  Solver s;
  try {
    s.setup(20000, 20000);
    ADD_FAILURE() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("n = 20000, m = 20000 needs 6484 MiB for the copies of C, above the limit of 2048 MiB"),
              std::string::npos) << e.what();
  }
  // The work matrices of n coupled variables: G (zero pages from calloc, only its diagonal and one
  // coupling written) is 4400×4400; the error comes before anything of that size is allocated.
  const int n = 4400;
  double* storage = static_cast<double*>(std::calloc(std::size_t(n) * n, sizeof(double)));
  ASSERT_NE(storage, nullptr);
  Eigen::Map<Eigen::MatrixXd> G(storage, n, n);
  for (int j = 0; j < n; ++j) G(j, j) = 1.0;
  G(n - 1, 0) = G(0, n - 1) = 0.5;  // couples the first and the last: nothing is separable
  s.setup(n, 0);
  try {
    s.factorize(G, Eigen::MatrixXd::Zero(0, n));
    ADD_FAILURE() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("4400 coupled variables need 2067 MiB of dense work storage"), std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("above the limit of 2048 MiB (n ≤ 4376"), std::string::npos) << e.what();
  }
  std::free(storage);
}

// The identity scaling costs nothing: inside the band the controller-like problems take the
// direct path, bit for bit as without the transform machinery (equilibrate off gives the same x).
TEST(Transform, InsideTheBandNothingIsTransformed) {
  std::mt19937 rng(47);
  for (int trial = 0; trial < 10; ++trial) {
    const KnownQP k = random_known(rng, 30, 40);
    const Problem& p = k.p;
    Settings off;
    off.equilibrate = false;
    Solver a, b;
    a.setup(p.n(), p.m());
    b.setup(p.n(), p.m(), off);
    ASSERT_EQ(a.factorize(p.G, p.C), Status::NotSolved);
    ASSERT_EQ(b.factorize(p.G, p.C), Status::NotSolved);
    ASSERT_EQ(a.solve(p.a, p.l, p.u, p.xl, p.xu), Status::Optimal);
    ASSERT_EQ(b.solve(p.a, p.l, p.u, p.xl, p.xu), Status::Optimal);
    EXPECT_EQ(a.x(), b.x());
    EXPECT_EQ(a.info().iterations, b.info().iterations);
  }
}

// A linear term of 1.8e302 on x₀ (QPTEST, found by the fuzzer) pushes x onto the vertex of the two
// rows, with multipliers of 9e301 and 4.5e299 whose terms cancel in x₁'s stationarity to their
// rounding (about 1e284): the per-variable scale of the check counts those terms, so the vertex is
// confirmed — and a point off the vertex by 1e-6 is still rejected.
TEST(Transform, HugeLinearTermOnOneVariableGivesTheVertex) {
  Problem p;
  p.G.resize(2, 2);
  p.G << 8, 2, 2, 10;
  p.a.resize(2);
  p.a << 1.7976931348623157e302, -8;
  p.C.resize(2, 2);
  p.C << 2, 0.01, -1, 2;
  p.l.resize(2);
  p.l << 2, -kInf;
  p.u.resize(2);
  p.u << kInf, 6;
  p.xl = Eigen::VectorXd::Zero(2);
  p.xu.resize(2);
  p.xu << 20, kInf;
  Solver s;
  s.setup(2, 2);
  ASSERT_EQ(s.factorize(p.G, p.C), Status::NotSolved);
  ASSERT_EQ(s.solve(p.a, p.l, p.u, p.xl, p.xu), Status::Optimal);
  // The vertex 2x₀ + 0.01x₁ = 2, −x₀ + 2x₁ = 6.
  const double x0 = 0.985 / 1.0025, x1 = 3 + x0 / 2;
  EXPECT_NEAR(s.x()[0], x0, 1e-12);
  EXPECT_NEAR(s.x()[1], x1, 1e-12);
  ASSERT_EQ(s.active_set().size(), 2u);
  for (const ActiveConstraint& c : s.active_set()) EXPECT_GT(c.multiplier, 1e299);
  expect_confirmed(p, s, "vertex");
  Eigen::VectorXd off = s.x();
  off[1] += 1e-6;
  const KKTResiduals r = frugal::fuzz::independent_relative_kkt(p, off, s.active_set(), s.settings().feasibility_tol);
  EXPECT_GT(std::max(r.primal, r.complementarity), 1e-8);
}

}  // namespace
}  // namespace frugal::qp

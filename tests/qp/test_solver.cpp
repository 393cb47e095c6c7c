// Solver lifecycle: warm start, frozen factorizations, partial updates, misuse, statuses,
// settings that change the work, proximal mode, and no heap allocation.
// GCC 12 reports false -Wmaybe-uninitialized positives inside Eigen's AVX-512 packet code.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <random>

#include "common/no_malloc.hpp"
#include "qp/solver.hpp"
#include "random_qp.hpp"

FRUGAL_DEFINE_ALLOCATION_COUNTER
// Under NDEBUG Eigen's EIGEN_RUNTIME_NO_MALLOC check is inert and Eigen allocates with std::malloc,
// so this binary also counts every malloc (tests/common/no_malloc.hpp).
FRUGAL_DEFINE_MALLOC_COUNTER

namespace frugal::qp {
namespace {

using testing::KnownQP;
using testing::make_known_qp;
using testing::RandomSpec;

constexpr double kInf = std::numeric_limits<double>::infinity();

// A controller-sized problem: n = 72, ~18 equalities, two-sided rows, bounds, wide Hessian spread.
KnownQP controller_like(std::mt19937& rng) {
  RandomSpec s;
  s.n = 72;
  s.m = 92;
  s.p_eq = 0.2;
  s.p_active = 0.2;
  s.p_bounded = 0.6;
  s.p_bound_active = 0.2;
  s.cond = 5e5;
  return make_known_qp(s, rng);
}

// A slowly varying sequence of vectors around p (equalities stay equalities).
struct Drift {
  Eigen::VectorXd da, dl, dxl;
};
Drift make_drift(const Problem& p, std::mt19937& rng) {
  std::normal_distribution<double> N(0, 1);
  Drift d{Eigen::VectorXd(p.n()), Eigen::VectorXd(p.m()), Eigen::VectorXd(p.n())};
  for (int i = 0; i < p.n(); ++i) d.da[i] = N(rng), d.dxl[i] = N(rng);
  for (int i = 0; i < p.m(); ++i) d.dl[i] = N(rng);
  return d;
}
Problem drifted(const Problem& p, const Drift& d, int k, double rate) {
  Problem q = p;
  const double t = rate * k;
  q.a += t * d.da;
  // Shift both sides of a row by the same amount (keeps l ≤ u and equalities equal).
  q.l += 0.1 * t * d.dl;
  q.u += 0.1 * t * d.dl;
  q.xl += 0.1 * t * d.dxl;
  q.xu += 0.1 * t * d.dxl;
  return q;
}

// The vectors of p moved along with a feasible point: x* → x (rows of C, possibly changed, keep
// the slack they had at x*, so that dependent equalities stay consistent), a → a + da.
void follow_point(Problem& q, const Problem& p, const Eigen::VectorXd& x_star, const Eigen::VectorXd& x,
                  const Eigen::VectorXd& da) {
  const Eigen::VectorXd shift = q.C * x - p.C * x_star;
  q.l = p.l + shift, q.u = p.u + shift;
  q.xl = p.xl + (x - x_star), q.xu = p.xu + (x - x_star);
  q.a = p.a + da;
}

double rel_diff(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  return (a - b).lpNorm<Eigen::Infinity>() / std::max(1.0, b.lpNorm<Eigen::Infinity>());
}

TEST(Solver, StatusNames) {
  EXPECT_EQ(to_string(Status::NotSolved), "not_solved");
  EXPECT_EQ(to_string(Status::Optimal), "optimal");
  EXPECT_EQ(to_string(Status::Infeasible), "infeasible");
  EXPECT_EQ(to_string(Status::MaxIterations), "max_iterations");
  EXPECT_EQ(to_string(Status::NonConvex), "non_convex");
  EXPECT_EQ(to_string(Status::NumericalFailure), "numerical_failure");
}

// Before the first solve the status says so (not a default "optimal"); factorize reports a status
// of its own (NotSolved: ready); a solve then sets the outcome, and a new factorization makes the
// status NotSolved again.
TEST(Solver, StatusIsNotSolvedUntilASolve) {
  EXPECT_EQ(Info{}.status, Status::NotSolved);
  Solver s;
  EXPECT_EQ(s.info().status, Status::NotSolved);
  s.setup(2, 1);
  EXPECT_EQ(s.info().status, Status::NotSolved);
  const Eigen::MatrixXd G = Eigen::MatrixXd::Identity(2, 2), C = Eigen::MatrixXd::Ones(1, 2);
  EXPECT_EQ(s.factorize(G, C), Status::NotSolved);
  EXPECT_EQ(s.info().status, Status::NotSolved);
  const Eigen::VectorXd a = Eigen::VectorXd::Constant(2, -1), l = Eigen::VectorXd::Constant(1, -kInf),
                        u = Eigen::VectorXd::Constant(1, 1), xl = Eigen::VectorXd::Constant(2, -kInf),
                        xu = Eigen::VectorXd::Constant(2, kInf);
  EXPECT_EQ(s.solve(a, l, u, xl, xu), Status::Optimal);
  EXPECT_EQ(s.info().status, Status::Optimal);
  EXPECT_EQ(s.update_C(C), Status::NotSolved);
  EXPECT_EQ(s.info().status, Status::NotSolved);
  Eigen::MatrixXd indefinite = G;
  indefinite(1, 1) = -1;
  EXPECT_EQ(s.update_G(indefinite), Status::NonConvex);
  EXPECT_EQ(s.info().status, Status::NonConvex);
  EXPECT_EQ(s.update_C(C), Status::NonConvex);  // still no factor of G
  EXPECT_EQ(s.factorize(G, C), Status::NotSolved);
}

// Settings out of range are rejected where they enter (setup, update_settings) with the field,
// the value and the valid range; the solver keeps its previous settings.
TEST(Solver, SettingsAreValidated) {
  struct Case {
    void (*edit)(Settings&);
    const char* message;
  };
  const Case cases[] = {
      {[](Settings& s) { s.max_iterations = 0; }, "max_iterations = 0 is out of range (valid: an integer ≥ 1)"},
      {[](Settings& s) { s.max_iterations = -1; }, "max_iterations = -1 is out of range (valid: an integer ≥ 1)"},
      {[](Settings& s) { s.feasibility_tol = -1; }, "feasibility_tol = -1 is out of range (valid: a finite number ≥ 0)"},
      {[](Settings& s) { s.feasibility_tol = std::nan(""); }, "feasibility_tol = nan is out of range"},
      {[](Settings& s) { s.feasibility_tol = kInf; }, "feasibility_tol = inf is out of range"},
      {[](Settings& s) { s.zero_row_tol = -1e-3; }, "zero_row_tol = -0.001 is out of range"},
      {[](Settings& s) { s.dependency_tol = -1; }, "dependency_tol = -1 is out of range"},
      {[](Settings& s) { s.dependent_residual_tol = -1; }, "dependent_residual_tol = -1 is out of range"},
      {[](Settings& s) { s.stationarity_check_tol = 0; }, "stationarity_check_tol = 0 is out of range (valid: a finite number > 0)"},
      {[](Settings& s) { s.proximal_epsilon = 0; }, "proximal_epsilon = 0 is out of range (valid: a finite number > 0)"},
      {[](Settings& s) { s.proximal_max_outer = 0; }, "proximal_max_outer = 0 is out of range (valid: an integer ≥ 1)"},
      {[](Settings& s) { s.proximal_tol = -1; }, "proximal_tol = -1 is out of range"},
      {[](Settings& s) { s.proximal_stationarity_tol = -1; }, "proximal_stationarity_tol = -1 is out of range"},
  };
  for (const Case& c : cases) {
    Settings bad;
    c.edit(bad);
    Solver s;
    try {
      s.setup(2, 1, bad);
      ADD_FAILURE() << c.message << ": setup accepted it";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(c.message), std::string::npos) << e.what();
    }
    s.setup(2, 1);
    EXPECT_THROW(s.update_settings(bad), std::invalid_argument) << c.message;
    EXPECT_EQ(s.settings().max_iterations, Settings{}.max_iterations);
    EXPECT_EQ(s.settings().feasibility_tol, Settings{}.feasibility_tol);
  }
  Settings edge;  // the ends of the ranges are valid
  edge.max_iterations = 1;
  edge.feasibility_tol = 0;
  edge.zero_row_tol = 0;
  Solver s;
  EXPECT_NO_THROW(s.setup(2, 1, edge));
  EXPECT_NO_THROW(s.update_settings(edge));
  EXPECT_EQ(s.settings().max_iterations, 1);
}

// A hand-checkable problem: min ½‖x‖² − x₀ − x₁ s.t. x₀ + x₁ ≤ 1, x₁ ≥ 0.8 (bound).
// Unconstrained optimum (1,1) violates the row; the row alone gives (0.5, 0.5), which violates
// the bound; with both active x = (0.2, 0.8), multipliers: row λ = 0.8, bound λ = 0.6... checked below
// through stationarity: x − (1,1) + λ_row (1,1) − λ_b e₁ = 0 → λ_row = 0.8, λ_b = 0.6.
TEST(Solver, HandChecked) {
  Solver s;
  s.setup(2, 1);
  Eigen::MatrixXd G = Eigen::MatrixXd::Identity(2, 2), C(1, 2);
  C << 1, 1;
  Eigen::VectorXd a(2), l(1), u(1), xl(2), xu(2);
  a << -1, -1;
  l << -kInf;
  u << 1;
  xl << -kInf, 0.8;
  xu << kInf, kInf;
  ASSERT_EQ(s.factorize(G, C), Status::NotSolved);
  ASSERT_EQ(s.solve(a, l, u, xl, xu), Status::Optimal);
  EXPECT_NEAR(s.x()[0], 0.2, 1e-14);
  EXPECT_NEAR(s.x()[1], 0.8, 1e-14);
  ASSERT_EQ(s.active_set().size(), 2u);
  for (const auto& c : s.active_set()) {
    if (c.kind == ActiveConstraint::Kind::Row) {
      EXPECT_EQ(c.side, ActiveConstraint::Side::Upper);
      EXPECT_NEAR(c.multiplier, 0.8, 1e-14);
    } else {
      EXPECT_EQ(c.index, 1);
      EXPECT_EQ(c.side, ActiveConstraint::Side::Lower);
      EXPECT_NEAR(c.multiplier, 0.6, 1e-14);
    }
  }
  // The same as dense multipliers (row at its upper bound: y < 0; x₁ at its lower bound: z₁ > 0).
  EXPECT_NEAR(s.row_multipliers()[0], -0.8, 1e-14);
  EXPECT_EQ(s.bound_multipliers()[0], 0.0);
  EXPECT_NEAR(s.bound_multipliers()[1], 0.6, 1e-14);
  EXPECT_NEAR(s.info().objective, 0.5 * (0.04 + 0.64) - 1.0, 1e-14);
  EXPECT_EQ(s.info().active_set_size, 2);
  EXPECT_GT(s.info().iterations, 0);
  EXPECT_GE(s.info().solve_time_us, 0.0);
}

// The dense multipliers: the hand-checked optimum mirrored (the signs flip), stationarity G x + a = Cᵀy + z on known optima of the random
// families (separable variables and equilibration included), and zeros before any solve.
TEST(Solver, DenseMultipliers) {
  {
    Solver s;
    s.setup(2, 1);
    EXPECT_EQ(s.row_multipliers().size(), 1);
    EXPECT_EQ(s.row_multipliers()[0], 0.0);
    // HandChecked's problem in w = −x: w₀ + w₁ ≥ −1 (the row at its lower bound) and w₁ ≤ −0.8 (the
    // bound at its upper side): the signs flip.
    Eigen::MatrixXd G = Eigen::MatrixXd::Identity(2, 2), C(1, 2);
    C << 1, 1;
    Eigen::VectorXd a = Eigen::VectorXd::Ones(2), l(1), u(1), xl(2), xu(2);
    xl << -kInf, -kInf;
    xu << kInf, -0.8;
    ASSERT_EQ(s.factorize(G, C), Status::NotSolved);
    l << -1;
    u << kInf;
    ASSERT_EQ(s.solve(a, l, u, xl, xu), Status::Optimal);
    EXPECT_NEAR(s.x()[1], -0.8, 1e-14);
    EXPECT_NEAR(s.row_multipliers()[0], 0.8, 1e-14);
    EXPECT_NEAR(s.bound_multipliers()[1], -0.6, 1e-14);
  }
  std::mt19937 rng(41);
  for (int family = 0; family < 3; ++family) {
    RandomSpec spec;
    spec.n = 30;
    spec.m = 40;
    spec.p_eq = 0.2;
    spec.p_active = 0.3;
    spec.p_bounded = 0.7;
    spec.p_bound_active = 0.3;
    spec.cond = family == 2 ? 1e6 : 1e2;
    KnownQP k = make_known_qp(spec, rng);
    Problem& p = k.p;
    if (family == 1) {  // separable variables: solved in closed form beside the inner solver
      const Eigen::VectorXd removed = p.C.col(spec.n - 1) * k.x_star[spec.n - 1];  // (x* stays feasible)
      p.l -= removed;
      p.u -= removed;
      p.C.col(spec.n - 1).setZero();
      p.G.row(spec.n - 1).setZero();
      p.G.col(spec.n - 1).setZero();
      p.G(spec.n - 1, spec.n - 1) = 2.0;
    }
    if (family == 2) p.G *= 0x1p80;  // out of band: solved equilibrated
    Solver s;
    s.setup(p.n(), p.m());
    ASSERT_EQ(s.factorize(p.G, p.C), Status::NotSolved);
    ASSERT_EQ(s.solve(p.a, p.l, p.u, p.xl, p.xu), Status::Optimal) << family;
    const Eigen::VectorXd& y = s.row_multipliers();
    const Eigen::VectorXd& z = s.bound_multipliers();
    const Eigen::VectorXd res = p.G * s.x() + p.a - p.C.transpose() * y - z;
    const double scale = std::max({1.0, p.a.lpNorm<Eigen::Infinity>(), (p.G * s.x()).lpNorm<Eigen::Infinity>()});
    EXPECT_LE(res.lpNorm<Eigen::Infinity>(), 1e-9 * scale) << family;
    if (family == 0) EXPECT_LE(rel_diff(s.x(), k.x_star), 1e-8);
    // Signs: y_i ≥ 0 only where the lower side can hold, ≤ 0 the upper; zero where inactive.
    const Eigen::VectorXd Cx = p.C * s.x();
    for (int i = 0; i < p.m(); ++i) {
      const double tol = 1e-7 * std::max(1.0, std::abs(Cx[i]));
      if (y[i] > 0) EXPECT_NEAR(Cx[i], p.l[i], tol) << family << " row " << i;
      if (y[i] < 0) EXPECT_NEAR(Cx[i], p.u[i], tol) << family << " row " << i;
    }
    for (int j = 0; j < p.n(); ++j) {
      if (z[j] > 0) EXPECT_EQ(s.x()[j], p.xl[j]) << family << " bound " << j;
      if (z[j] < 0) EXPECT_EQ(s.x()[j], p.xu[j]) << family << " bound " << j;
    }
  }
}

// At the vertex x = 0 of the two bounds (reached first from the unconstrained minimum (−1, −1)),
// the row x₁ − x₂/2 ≥ δ is violated by δ = 5e-8 and depends on the active set. Skipping it as
// redundant (its violation is below dependent_residual_tol·terms) returned x = 0 as Optimal; the
// dual step that drops the bound x₁ ≥ 0 leads to the optimum x = (δ, 0), row and x₂'s bound active.
// Cold, and warm-started from the two bounds.
TEST(Solver, DependentInequalityViolatedAtAVertexIsNotSkipped) {
  using K = ActiveConstraint::Kind;
  using S = ActiveConstraint::Side;
  constexpr double delta = 5e-8;
  Eigen::MatrixXd G = Eigen::MatrixXd::Identity(2, 2), C(1, 2);
  C << 1, -0.5;
  Eigen::VectorXd a = Eigen::VectorXd::Ones(2), l(1), u(1), xl = Eigen::VectorXd::Zero(2),
                  xu = Eigen::VectorXd::Constant(2, kInf);
  l << delta;
  u << kInf;
  const std::vector<ActiveConstraint> bounds = {{K::Bound, S::Lower, 0, 1.0}, {K::Bound, S::Lower, 1, 1.0}};
  for (const std::vector<ActiveConstraint>* warm : {static_cast<const std::vector<ActiveConstraint>*>(nullptr), &bounds}) {
    Solver s;
    s.setup(2, 1);
    ASSERT_EQ(s.factorize(G, C), Status::NotSolved);
    ASSERT_EQ(s.solve(a, l, u, xl, xu, warm), Status::Optimal);
    EXPECT_NEAR(s.x()[0], delta, 1e-15);
    EXPECT_NEAR(s.x()[1], 0.0, 1e-15);
    EXPECT_LE(s.info().kkt.primal, 1e-15);
    ASSERT_EQ(s.active_set().size(), 2u);
    for (const auto& c : s.active_set()) {
      if (c.kind == K::Row) {
        EXPECT_NEAR(c.multiplier, 1 + delta, 1e-12);
      } else {
        EXPECT_EQ(c.index, 1);
        EXPECT_NEAR(c.multiplier, 1.5 + 0.5 * delta, 1e-12);
      }
    }
    EXPECT_NEAR(s.info().objective, 0.5 * delta * delta + delta, 1e-15);
  }
}

// Warm start from the previous active set takes fewer iterations than cold on a slowly varying
// sequence, with the same solutions. Both with frozen matrices and with a refactorization per step.
TEST(Solver, WarmStartFewerIterations) {
  std::mt19937 rng(3);
  const KnownQP k = controller_like(rng);
  const Drift d = make_drift(k.p, rng);
  for (const bool refactorize : {false, true}) {
    Solver cold, warm;
    cold.setup(k.p.n(), k.p.m());
    warm.setup(k.p.n(), k.p.m());
    ASSERT_EQ(cold.factorize(k.p.G, k.p.C), Status::NotSolved);
    ASSERT_EQ(warm.factorize(k.p.G, k.p.C), Status::NotSolved);
    long it_cold = 0, it_warm = 0;
    std::vector<ActiveConstraint> ws;
    for (int step = 0; step < 60; ++step) {
      const Problem q = drifted(k.p, d, step, 0.01);
      if (refactorize) {
        ASSERT_EQ(cold.factorize(q.G, q.C), Status::NotSolved);
        ASSERT_EQ(warm.factorize(q.G, q.C), Status::NotSolved);
      }
      ASSERT_EQ(cold.solve(q.a, q.l, q.u, q.xl, q.xu), Status::Optimal) << step;
      ASSERT_EQ(warm.solve(q.a, q.l, q.u, q.xl, q.xu, step ? &ws : nullptr), Status::Optimal) << step;
      ws = warm.active_set();
      EXPECT_LE(rel_diff(warm.x(), cold.x()), 1e-9) << step;
      it_cold += cold.info().iterations;
      it_warm += warm.info().iterations;
    }
    std::printf("  refactorize=%d: cold %.1f, warm %.1f active-set changes per solve (mean over 60)\n", refactorize,
                it_cold / 60.0, it_warm / 60.0);
    if (refactorize) EXPECT_LT(it_warm, it_cold);
    else EXPECT_LT(it_warm * 4, it_cold) << "frozen matrices: the stored factorization should be reused";
  }
}

// The very first solve of a solver, warm-started from a wrong guess: the warm phase drops the guess
// (its multiplier comes out negative) before any dual loop has run. (A drop there once read the
// selection scales through a pointer that only a dual loop set: a crash.)
TEST(Solver, FirstSolveDropsAWrongWarmGuess) {
  Solver s;
  s.setup(2, 1);
  Eigen::MatrixXd G = Eigen::MatrixXd::Identity(2, 2), C(1, 2);
  C << 1, 1;
  ASSERT_EQ(s.factorize(G, C), Status::NotSolved);
  const Eigen::VectorXd a = Eigen::VectorXd::Zero(2), l = Eigen::VectorXd::Constant(1, -5),
                        u = Eigen::VectorXd::Constant(1, 5), xl = Eigen::VectorXd::Constant(2, -1),
                        xu = Eigen::VectorXd::Constant(2, 1);
  using K = ActiveConstraint::Kind;
  using S = ActiveConstraint::Side;
  const std::vector<ActiveConstraint> guess{{K::Bound, S::Lower, 0, 0.0}};  // x0 = −1: λ = −1 < 0
  ASSERT_EQ(s.solve(a, l, u, xl, xu, &guess), Status::Optimal);
  EXPECT_LE(s.x().lpNorm<Eigen::Infinity>(), 1e-12);
  EXPECT_TRUE(s.active_set().empty());
  EXPECT_EQ(s.info().iterations, 2);  // the add and the drop
  // The same after setup() again (new buffers).
  s.setup(2, 1);
  ASSERT_EQ(s.factorize(G, C), Status::NotSolved);
  ASSERT_EQ(s.solve(a, l, u, xl, xu, &guess), Status::Optimal);
  EXPECT_LE(s.x().lpNorm<Eigen::Infinity>(), 1e-12);
}

// A warm set may be stale or plain wrong: sides with an infinite bound, all-zero rows, duplicates,
// Equal for an inequality, constraints that are not active at the optimum. The answer is the same.
TEST(Solver, WarmStartFromJunkIsHarmless) {
  std::mt19937 rng(23);
  RandomSpec sp;
  sp.n = 30;
  sp.m = 40;
  sp.zero_rows = 3;
  const KnownQP k = make_known_qp(sp, rng);
  const Problem& p = k.p;
  Solver s;
  s.setup(p.n(), p.m());
  ASSERT_EQ(s.factorize(p.G, p.C), Status::NotSolved);
  ASSERT_EQ(s.solve(p.a, p.l, p.u, p.xl, p.xu), Status::Optimal);
  const Eigen::VectorXd x_cold = s.x();
  using K = ActiveConstraint::Kind;
  using S = ActiveConstraint::Side;
  std::vector<ActiveConstraint> junk;
  for (int i = 0; i < p.m(); ++i) {
    junk.push_back({K::Row, i % 2 ? S::Lower : S::Upper, i, 0.0});  // every row, arbitrary side
    junk.push_back({K::Row, S::Equal, i, 0.0});
  }
  for (int j = 0; j < p.n(); j += 2) junk.push_back({K::Bound, S::Upper, j, 0.0});
  const std::vector<ActiveConstraint> head(junk.begin(), junk.begin() + 10);
  junk.insert(junk.end(), head.begin(), head.end());  // duplicates
  for (int rep = 0; rep < 2; ++rep) {  // from scratch, then from the stored state
    if (rep == 0) {
      ASSERT_EQ(s.factorize(p.G, p.C), Status::NotSolved);
    }
    ASSERT_EQ(s.solve(p.a, p.l, p.u, p.xl, p.xu, &junk), Status::Optimal) << rep;
    EXPECT_LE(rel_diff(s.x(), x_cold), 1e-9) << rep;
    EXPECT_LE((s.x() - k.x_star).lpNorm<Eigen::Infinity>(), 1e-7 * std::max(1.0, k.x_star.lpNorm<Eigen::Infinity>()));
  }
}

// Random lifecycles (3000 solves): one solver sees, in random order, refactorizations, update_G,
// update_C, a setup() again, and solves that are cold or warm-started from the previous set, from
// junk or from its own active_set(), on drifting vectors, with frozen matrices in between. Every answer must be
// finite; an Optimal one must pass the independent KKT check on the matrices it was solved with and
// match a fresh solver's cold solve of the same problem. The problems mix equalities (dependent
// ones too), fixed variables, weakly active constraints, all-zero rows, and a G whose trailing
// variables are decoupled, at sizes that take the panel-product paths (n = 24, 48) too.
TEST(Solver, RandomLifecyclesMatchFreshColdSolves) {
  using K = ActiveConstraint::Kind;
  using S = ActiveConstraint::Side;
  int solves = 0, optimal = 0;
  for (int seed = 0; seed < 150; ++seed) {
    std::mt19937 rng(1000 + seed);
    std::uniform_real_distribution<double> U(0.0, 1.0);
    auto pick = [&](int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng); };
    RandomSpec sp;
    sp.n = seed % 10 == 0 ? (seed % 20 == 0 ? 24 : 48) : pick(1, 12);
    sp.m = pick(0, sp.n + 4);
    sp.p_fixed = 0.1 * U(rng);
    sp.p_weak = 0.3 * U(rng);
    sp.zero_rows = pick(0, 2);
    sp.dependent_eqs = pick(0, 2);
    sp.cond = std::pow(10.0, 1 + 4 * U(rng));
    const KnownQP known = make_known_qp(sp, rng);
    Problem p = known.p;
    const int n = p.n(), m = p.m();
    if (U(rng) < 0.3) {  // decoupled trailing variables: G = [G_kk 0; 0 D]
      const int k = pick(0, n);
      const Eigen::VectorXd d = p.G.diagonal();
      p.G.rightCols(n - k).setZero();
      p.G.bottomRows(n - k).setZero();
      for (int j = k; j < n; ++j) p.G(j, j) = d[j];
    }
    // The vectors drift around a point that moves and stays feasible, x* + t·dx: every side of a
    // row or bound keeps its slack at that point (so dependent equalities stay consistent).
    const Drift drift = make_drift(p, rng);
    Eigen::VectorXd dx(n);
    for (int j = 0; j < n; ++j) dx[j] = 2 * U(rng) - 1;  // (not VectorXd::Random: std::rand's state)
    auto at_step = [&](int step) {
      Problem q = p;
      q.G += 1e-3 * step * Eigen::MatrixXd::Identity(n, n);  // the matrices drift too
      q.C *= 1.0 + 1e-3 * step;
      follow_point(q, p, known.x_star, known.x_star + 0.02 * step * dx, 0.02 * step * drift.da);
      return q;
    };
    Solver s, fresh;
    s.setup(n, m);
    fresh.setup(n, m);
    Eigen::MatrixXd G = p.G, C = p.C;  // the matrices s is factorized with (frozen in between)
    ASSERT_EQ(s.factorize(G, C), Status::NotSolved) << seed;
    std::vector<ActiveConstraint> previous, junk;
    for (int step = 0; step < 20; ++step) {
      const Problem q = at_step(step);
      const double op = U(rng);
      if (op < 0.1) {
        G = q.G;
        ASSERT_EQ(s.update_G(G), Status::NotSolved);
      } else if (op < 0.2) {
        C = q.C;
        s.update_C(C);
      } else if (op < 0.3) {
        G = q.G, C = q.C;
        ASSERT_EQ(s.factorize(G, C), Status::NotSolved);
      } else if (op < 0.33) {
        s.setup(n, m);
        G = q.G, C = q.C;
        ASSERT_EQ(s.factorize(G, C), Status::NotSolved);
      }
      const std::vector<ActiveConstraint>* warm = nullptr;
      const double how = U(rng);
      if (how < 0.3 && !previous.empty()) {
        warm = &previous;
      } else if (how < 0.5) {
        junk.clear();
        for (int c = pick(0, n + 2); c > 0; --c) {
          const bool row = m > 0 && U(rng) < 0.5;
          junk.push_back({row ? K::Row : K::Bound, static_cast<S>(pick(0, 2)), row ? pick(0, m - 1) : pick(0, n - 1),
                          U(rng) - 0.5});
        }
        warm = &junk;
      } else if (how < 0.7) {
        warm = &s.active_set();
      }
      const Status st = s.solve(q.a, q.l, q.u, q.xl, q.xu, warm);
      ++solves;
      ASSERT_TRUE(s.x().allFinite()) << seed << " " << step;
      ASSERT_EQ(fresh.factorize(G, C), Status::NotSolved);
      const Status ref = fresh.solve(q.a, q.l, q.u, q.xl, q.xu);
      EXPECT_EQ(st, ref) << seed << " " << step;
      // With this step's own matrices the problem is feasible by construction; with frozen ones it
      // may not be (a feasible set that is a single point at a bound, moved by the old C).
      if (C == q.C) EXPECT_EQ(st, Status::Optimal) << seed << " " << step;
      if (st != Status::Optimal || ref != Status::Optimal) continue;
      ++optimal;
      const KKTResiduals r = kkt_residuals(G, q.a, C, q.l, q.u, q.xl, q.xu, s.x(), s.active_set());
      const double scale = std::max({1.0, q.a.lpNorm<Eigen::Infinity>(), (G * s.x()).lpNorm<Eigen::Infinity>()});
      EXPECT_LE(r.stationarity, 1e-7 * scale) << seed << " " << step;
      EXPECT_LE(r.primal, 1e-7 * std::max(1.0, s.x().lpNorm<Eigen::Infinity>())) << seed << " " << step;
      EXPECT_LE(r.dual_sign, 0.0) << seed << " " << step;
      EXPECT_LE(std::abs(s.info().objective - fresh.info().objective),
                1e-8 * std::max(1.0, std::abs(fresh.info().objective)))
          << seed << " " << step;
      previous.assign(s.active_set().begin(), s.active_set().end());
    }
  }
  EXPECT_GE(optimal, solves * 9 / 10);  // the checks above really ran
}

// A warm start that lists every row (m = 8: one block of C's tiles) leaves the dual loop no row to
// add at first, so it skips that block's Cx; rows dropped by partial steps must be watched again
// (drop_constraint revives the block). Without that, 16 of these 3000 problems (the first at seed
// 6) came back violating a dropped row.
TEST(Solver, WarmStartFromEveryRowMatchesCold) {
  using K = ActiveConstraint::Kind;
  using S = ActiveConstraint::Side;
  for (int seed = 0; seed < 3000; ++seed) {
    std::mt19937 rng(seed);
    RandomSpec sp;
    sp.n = 10;
    sp.m = 8;
    sp.p_eq = 0;
    sp.p_active = 0.9;
    sp.p_bounded = 0.9;
    const KnownQP k = make_known_qp(sp, rng);
    const Problem& p = k.p;
    Solver s;
    s.setup(p.n(), p.m());
    ASSERT_EQ(s.factorize(p.G, p.C), Status::NotSolved);
    ASSERT_EQ(s.solve(p.a, p.l, p.u, p.xl, p.xu), Status::Optimal) << seed;
    std::vector<ActiveConstraint> every_row;  // each row at the side its value is nearer to
    for (int i = 0; i < p.m(); ++i) {
      const double v = p.C.row(i).dot(s.x());
      every_row.push_back({K::Row, std::abs(v - p.l[i]) < std::abs(p.u[i] - v) ? S::Lower : S::Upper, i, 0.0});
    }
    std::normal_distribution<double> N(0.0, 1.0);
    Eigen::VectorXd a = p.a;
    for (int j = 0; j < p.n(); ++j) a[j] += 2.0 * N(rng);
    Solver cold;
    cold.setup(p.n(), p.m());
    ASSERT_EQ(cold.factorize(p.G, p.C), Status::NotSolved);
    ASSERT_EQ(cold.solve(a, p.l, p.u, p.xl, p.xu), Status::Optimal) << seed;  // x* stays feasible, G ≻ 0
    ASSERT_EQ(s.solve(a, p.l, p.u, p.xl, p.xu, &every_row), Status::Optimal) << seed;
    EXPECT_LE(s.info().kkt.primal, 1e-8) << seed;
    EXPECT_LE(rel_diff(s.x(), cold.x()), 1e-7) << seed;
  }
}

// Freezing G and C: solve(vectors_k) with the factorization of (G0, C0) is the exact optimum of
// the frozen-matrix QP (G0, a_k, C0, l_k, u_k), whatever the true matrices of step k are.
TEST(Solver, FrozenFactorizationIsExactForFrozenMatrices) {
  std::mt19937 rng(5);
  const KnownQP k = controller_like(rng);
  const Drift d = make_drift(k.p, rng);
  Solver frozen, fresh;
  frozen.setup(k.p.n(), k.p.m());
  ASSERT_EQ(frozen.factorize(k.p.G, k.p.C), Status::NotSolved);
  for (int step = 0; step < 20; ++step) {
    const Problem q = drifted(k.p, d, step, 0.02);
    ASSERT_EQ(frozen.solve(q.a, q.l, q.u, q.xl, q.xu, step ? &frozen.active_set() : nullptr), Status::Optimal);
    fresh.setup(q.n(), q.m());
    ASSERT_EQ(fresh.factorize(k.p.G, k.p.C), Status::NotSolved);
    ASSERT_EQ(fresh.solve(q.a, q.l, q.u, q.xl, q.xu), Status::Optimal);
    EXPECT_LE(rel_diff(frozen.x(), fresh.x()), 1e-9) << step;
    EXPECT_NEAR(frozen.info().objective, fresh.info().objective, 1e-9 * std::max(1.0, std::abs(fresh.info().objective)));
    EXPECT_LE(frozen.info().kkt.stationarity, 1e-7 * std::max(1.0, q.a.lpNorm<Eigen::Infinity>()));
    EXPECT_LE(frozen.info().kkt.primal, 1e-8);
  }
}

// Cold solves under frozen matrices reuse the equality block of the previous ones (from the
// second on): each must equal, bit for bit, a fresh solver's cold solve on the same matrices, also
// when the set of equalities (same count, other rows), the dependency tolerance (up to a block
// that adds nothing), the iteration cap or the matrices change in between.
TEST(Solver, FrozenColdSolvesReuseTheEqualityBlockExactly) {
  std::mt19937 rng(23);
  RandomSpec sp;
  sp.n = 40;
  sp.m = 50;
  sp.p_eq = 0.25;
  sp.p_fixed = 0.05;
  sp.dependent_eqs = 2;
  sp.cond = 1e4;
  const KnownQP k = make_known_qp(sp, rng);
  const Drift d = make_drift(k.p, rng);
  // The vectors follow a moving feasible point x* + t·dx (follow_point).
  Eigen::VectorXd dx(k.p.n());
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  for (int j = 0; j < k.p.n(); ++j) dx[j] = U(rng);
  const Eigen::MatrixXd G2 = k.p.G + 0.1 * Eigen::MatrixXd::Identity(k.p.n(), k.p.n()), C2 = 1.01 * k.p.C;
  auto at_step = [&](int step, const Eigen::MatrixXd& C) {
    Problem q = k.p;
    q.C = C;
    follow_point(q, k.p, k.x_star, k.x_star + 0.02 * step * dx, 0.02 * step * d.da);
    return q;
  };
  // An equality and an inequality row (both nonzero) that trade places at steps 6 and 7.
  int eq_row = -1, ineq_row = -1;
  for (int i = 0; i < k.p.m(); ++i) {
    if (k.p.C.row(i).norm() == 0) continue;
    if (k.p.l[i] == k.p.u[i] && eq_row < 0) eq_row = i;
    if (k.p.l[i] < k.p.u[i] && std::isfinite(k.p.l[i]) && ineq_row < 0) ineq_row = i;
  }
  ASSERT_GE(eq_row, 0);
  ASSERT_GE(ineq_row, 0);
  Solver frozen, fresh;
  frozen.setup(k.p.n(), k.p.m());
  fresh.setup(k.p.n(), k.p.m());
  ASSERT_EQ(frozen.factorize(k.p.G, k.p.C), Status::NotSolved);
  int optimal = 0;
  for (int step = 0; step < 20; ++step) {
    const bool second = step >= 17;  // new matrices: the kept block must not outlive its factorization
    if (step == 17) ASSERT_EQ(frozen.factorize(G2, C2), Status::NotSolved);
    const Eigen::MatrixXd& G = second ? G2 : k.p.G;
    const Eigen::MatrixXd& C = second ? C2 : k.p.C;
    Problem q = at_step(step, C);
    if (step == 6 || step == 7) {
      q.l[eq_row] -= 1.0;
      q.u[ineq_row] = q.l[ineq_row];  // active at the moving point: still feasible
    }
    // (0.3 skips some equalities of the block, 2 all of them: a block that adds nothing)
    const double tol = step == 10 || step == 11 ? 0.3 : step == 13 || step == 14 ? 2.0 : Settings{}.dependency_tol;
    const int cap = step == 12 ? 5 : Settings{}.max_iterations;
    Settings st;
    st.dependency_tol = tol;
    st.max_iterations = cap;
    for (Solver* s : {&frozen, &fresh}) s->update_settings(st);
    ASSERT_EQ(fresh.factorize(G, C), Status::NotSolved);
    const Status a = frozen.solve(q.a, q.l, q.u, q.xl, q.xu);
    const Status b = fresh.solve(q.a, q.l, q.u, q.xl, q.xu);
    EXPECT_EQ(a, b) << step;
    EXPECT_EQ(frozen.info().iterations, fresh.info().iterations) << step;
    EXPECT_EQ((frozen.x() - fresh.x()).lpNorm<Eigen::Infinity>(), 0.0) << step;
    ASSERT_EQ(frozen.active_set().size(), fresh.active_set().size()) << step;
    for (std::size_t i = 0; i < fresh.active_set().size(); ++i) {
      EXPECT_EQ(frozen.active_set()[i].index, fresh.active_set()[i].index) << step;
      EXPECT_EQ(frozen.active_set()[i].multiplier, fresh.active_set()[i].multiplier) << step;
    }
    optimal += b == Status::Optimal;
  }
  EXPECT_GE(optimal, 14);
  // Warm solves between two far-apart problems, many active-set changes each, until the rounding
  // guard has rebuilt the state from L⁻ᵀ with a block of equalities and warm constraints (whose
  // selection scales differ from the equality block's); then a cold solve must still match.
  const Problem qa = at_step(16, C2), qb = at_step(40, C2);
  std::vector<ActiveConstraint> list_a, list_b;
  ASSERT_EQ(frozen.solve(qa.a, qa.l, qa.u, qa.xl, qa.xu), Status::Optimal);
  list_a.assign(frozen.active_set().begin(), frozen.active_set().end());
  ASSERT_EQ(frozen.solve(qb.a, qb.l, qb.u, qb.xl, qb.xu), Status::Optimal);
  list_b.assign(frozen.active_set().begin(), frozen.active_set().end());
  long changes = 0;
  for (int i = 0; i < 400 && changes < 30L * k.p.n(); ++i) {
    const Problem& q = i % 2 ? qb : qa;
    frozen.solve(q.a, q.l, q.u, q.xl, q.xu, i % 2 ? &list_a : &list_b);
    changes += frozen.info().iterations;
  }
  ASSERT_GE(changes, 30L * k.p.n());
  ASSERT_EQ(fresh.factorize(G2, C2), Status::NotSolved);
  const Problem q = at_step(17, C2);
  EXPECT_EQ(frozen.solve(q.a, q.l, q.u, q.xl, q.xu), fresh.solve(q.a, q.l, q.u, q.xl, q.xu));
  EXPECT_EQ(frozen.info().iterations, fresh.info().iterations);
  EXPECT_EQ((frozen.x() - fresh.x()).lpNorm<Eigen::Infinity>(), 0.0);
}

// A warm list naming exactly the stored active set takes a shortcut (no target marking, no
// changes); it must still follow bounds that changed meaning: a new equality, a new fixed
// variable, an active bound that became infinite. Each case against a cold solve.
TEST(Solver, WarmListOfTheStoredSetFollowsNewBounds) {
  std::mt19937 rng(11);
  const KnownQP k = controller_like(rng);
  for (int variant = 0; variant < 3; ++variant) {
    Solver warm, cold;
    warm.setup(k.p.n(), k.p.m());
    cold.setup(k.p.n(), k.p.m());
    ASSERT_EQ(warm.factorize(k.p.G, k.p.C), Status::NotSolved);
    ASSERT_EQ(cold.factorize(k.p.G, k.p.C), Status::NotSolved);
    ASSERT_EQ(warm.solve(k.p.a, k.p.l, k.p.u, k.p.xl, k.p.xu), Status::Optimal);
    const std::vector<ActiveConstraint> list = warm.active_set();
    Problem q = k.p;
    const Eigen::VectorXd Cx = k.p.C * warm.x();
    bool changed = false;
    if (variant == 0) {  // an inactive inequality row becomes an equality slightly off the current value
      for (int i = 0; i < q.m() && !changed; ++i) {
        const bool active = std::any_of(list.begin(), list.end(), [&](const ActiveConstraint& c) {
          return c.kind == ActiveConstraint::Kind::Row && c.index == i;
        });
        if (!active && q.l[i] < q.u[i] && std::isfinite(q.l[i]) && std::isfinite(q.u[i]))
          q.l[i] = q.u[i] = Cx[i] + 1e-3, changed = true;
      }
    } else if (variant == 1) {  // a free variable gets fixed
      for (int j = 0; j < q.n() && !changed; ++j)
        if (q.xl[j] < q.xu[j] && std::isfinite(q.xl[j]) && std::isfinite(q.xu[j]) && q.xl[j] < warm.x()[j] &&
            warm.x()[j] < q.xu[j])
          q.xl[j] = q.xu[j] = warm.x()[j] + 1e-3, changed = true;
    } else {  // the bound of an active inequality row goes to infinity
      for (const ActiveConstraint& c : list)
        if (c.kind == ActiveConstraint::Kind::Row && c.side != ActiveConstraint::Side::Equal) {
          (c.side == ActiveConstraint::Side::Lower ? q.l[c.index] : q.u[c.index]) =
              c.side == ActiveConstraint::Side::Lower ? -kInf : kInf;
          changed = true;
          break;
        }
    }
    ASSERT_TRUE(changed) << variant;
    ASSERT_EQ(warm.solve(q.a, q.l, q.u, q.xl, q.xu, &list), Status::Optimal) << variant;
    ASSERT_EQ(cold.solve(q.a, q.l, q.u, q.xl, q.xu), Status::Optimal) << variant;
    EXPECT_LE(rel_diff(warm.x(), cold.x()), 1e-8) << variant;
    EXPECT_LE(warm.info().kkt.primal, 1e-8) << variant;
  }
}

// update_G / update_C give the same results as a full factorize of the new pair.
TEST(Solver, PartialUpdatesEqualFullFactorize) {
  std::mt19937 rng(9);
  const KnownQP k1 = controller_like(rng), k2 = controller_like(rng);
  const Problem& p = k1.p;
  Solver s, ref;
  s.setup(p.n(), p.m());
  ref.setup(p.n(), p.m());
  ASSERT_EQ(s.factorize(p.G, p.C), Status::NotSolved);
  ASSERT_EQ(s.solve(p.a, p.l, p.u, p.xl, p.xu), Status::Optimal);
  // New G, old C.
  ASSERT_EQ(s.update_G(k2.p.G), Status::NotSolved);
  ASSERT_EQ(ref.factorize(k2.p.G, p.C), Status::NotSolved);
  ASSERT_EQ(s.solve(p.a, p.l, p.u, p.xl, p.xu, &s.active_set()), ref.solve(p.a, p.l, p.u, p.xl, p.xu));
  EXPECT_LE(rel_diff(s.x(), ref.x()), 1e-10);
  // New C, kept G (k2's).
  Eigen::MatrixXd C2 = p.C + 0.05 * Eigen::MatrixXd::Random(p.m(), p.n());
  s.update_C(C2);
  ASSERT_EQ(ref.factorize(k2.p.G, C2), Status::NotSolved);
  const Status st = s.solve(p.a, p.l, p.u, p.xl, p.xu, &s.active_set());
  EXPECT_EQ(st, ref.solve(p.a, p.l, p.u, p.xl, p.xu));
  if (st == Status::Optimal) {
    EXPECT_LE(rel_diff(s.x(), ref.x()), 1e-10);
  }
  EXPECT_GE(s.info().factorize_time_us, 0.0);
}

// Cx runs on C's nonzero tiles, whose pattern is kept from one factorization to the next while it
// holds. A C whose zeros fill in, then reappear, must give the optimum of each problem, checked with
// KKT residuals computed from the user's matrices.
TEST(Solver, ZeroPatternOfCMayChangeBetweenFactorizations) {
  std::mt19937 rng(31);
  const KnownQP k = controller_like(rng);
  const Problem& p = k.p;
  Eigen::MatrixXd sparse = p.C;
  sparse.block(8, 0, 16, 30).setZero();   // two whole blocks of rows over 30 columns
  sparse.block(88, 10, 4, 40).setZero();  // the partial last block (m = 92)
  sparse.col(71).setZero();
  Solver s;
  s.setup(p.n(), p.m());
  const Eigen::MatrixXd* sequence[] = {&sparse, &p.C, &sparse, &p.C};
  for (const Eigen::MatrixXd* C : sequence) {
    ASSERT_EQ(s.factorize(p.G, *C), Status::NotSolved);
    Solver fresh;
    fresh.setup(p.n(), p.m());
    ASSERT_EQ(fresh.factorize(p.G, *C), Status::NotSolved);
    const Status st = s.solve(p.a, p.l, p.u, p.xl, p.xu);
    ASSERT_EQ(st, fresh.solve(p.a, p.l, p.u, p.xl, p.xu));
    if (st != Status::Optimal) continue;
    EXPECT_LE(rel_diff(s.x(), fresh.x()), 1e-10);
    const KKTResiduals r = kkt_residuals(p.G, p.a, *C, p.l, p.u, p.xl, p.xu, s.x(), s.active_set());
    EXPECT_LE(r.primal, 1e-7);
    EXPECT_LE(r.stationarity, 1e-6 * std::max(1.0, p.a.lpNorm<Eigen::Infinity>()));
  }
}

TEST(Solver, MisuseThrows) {
  Solver s;
  Eigen::MatrixXd G = Eigen::MatrixXd::Identity(3, 3), C = Eigen::MatrixXd::Ones(2, 3);
  Eigen::VectorXd a = Eigen::VectorXd::Zero(3), l = Eigen::VectorXd::Constant(2, -1), u = Eigen::VectorXd::Constant(2, 1);
  Eigen::VectorXd xl = Eigen::VectorXd::Constant(3, -kInf), xu = Eigen::VectorXd::Constant(3, kInf);
  EXPECT_THROW(s.solve(a, l, u, xl, xu), std::invalid_argument);  // before setup
  EXPECT_THROW(s.factorize(G, C), std::invalid_argument);        // before setup
  EXPECT_THROW(s.setup(0, 1), std::invalid_argument);
  s.setup(3, 2);
  EXPECT_THROW(s.solve(a, l, u, xl, xu), std::invalid_argument);  // before factorize
  EXPECT_THROW(s.factorize(Eigen::MatrixXd::Identity(4, 4), C), std::invalid_argument);
  EXPECT_THROW(s.factorize(G, Eigen::MatrixXd::Ones(3, 3)), std::invalid_argument);
  Eigen::MatrixXd Gnan = G;
  Gnan(1, 2) = std::nan("");
  EXPECT_THROW(s.factorize(Gnan, C), std::invalid_argument);
  Eigen::MatrixXd Cinf = C;
  Cinf(0, 0) = kInf;
  EXPECT_THROW(s.factorize(G, Cinf), std::invalid_argument);
  ASSERT_EQ(s.factorize(G, C), Status::NotSolved);
  EXPECT_THROW(s.update_G(Eigen::MatrixXd::Identity(2, 2)), std::invalid_argument);
  EXPECT_THROW(s.update_C(Eigen::MatrixXd::Ones(2, 2)), std::invalid_argument);
  EXPECT_THROW(s.solve(Eigen::VectorXd::Zero(2), l, u, xl, xu), std::invalid_argument);
  EXPECT_THROW(s.solve(a, Eigen::VectorXd::Zero(3), u, xl, xu), std::invalid_argument);
  Eigen::VectorXd bad = a;
  bad[0] = kInf;
  EXPECT_THROW(s.solve(bad, l, u, xl, xu), std::invalid_argument);  // a must be finite
  bad[0] = std::nan("");
  EXPECT_THROW(s.solve(bad, l, u, xl, xu), std::invalid_argument);
  Eigen::VectorXd lnan = l;
  lnan[1] = std::nan("");
  EXPECT_THROW(s.solve(a, lnan, u, xl, xu), std::invalid_argument);
  EXPECT_THROW(s.solve(a, u, l, xl, xu), std::invalid_argument);  // l > u
  EXPECT_THROW(s.solve(a, l, u, xu, xl), std::invalid_argument);  // xl > xu
  // Infinite bounds on the wrong side: a lower bound of +inf, an upper bound of −inf (even with
  // the other side infinite too, where lo − hi is NaN).
  for (const auto& [lo, hi] : {std::pair{kInf, kInf}, std::pair{-kInf, -kInf}}) {
    Eigen::VectorXd lw = l, uw = u, xlw = xl, xuw = xu;
    lw[0] = lo;
    uw[0] = hi;
    EXPECT_THROW(s.solve(a, lw, uw, xl, xu), std::invalid_argument) << lo << " " << hi;
    xlw[1] = lo;
    xuw[1] = hi;
    EXPECT_THROW(s.solve(a, l, u, xlw, xuw), std::invalid_argument) << lo << " " << hi;
  }
  try {
    s.solve(a, u, l, xl, xu);
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("l[0]"), std::string::npos) << e.what();
  }
  std::vector<ActiveConstraint> warm = {{ActiveConstraint::Kind::Row, ActiveConstraint::Side::Lower, 7, 0.0}};
  EXPECT_THROW(s.solve(a, l, u, xl, xu, &warm), std::invalid_argument);
  // After all that, the solver still works.
  EXPECT_EQ(s.solve(a, l, u, xl, xu), Status::Optimal);
}

// A G whose trailing variables are decoupled (diagonal rows) is factorized as a diagonal there.
// The same problem with the variables permuted so that no trailing block is decoupled takes the
// dense path; both must give the same optimum (and the all-diagonal G, and a decoupled block of
// size 1, the special cases of the detection).
TEST(Solver, DecoupledTrailingVariablesGiveTheDenseOptimum) {
  std::mt19937 rng(23);
  std::normal_distribution<double> N(0, 1);
  for (const int dense : {0, 1, 2, 5, 8}) {
    const int nd = 4, n = dense + nd, m = 6;
    Eigen::MatrixXd A = Eigen::MatrixXd::NullaryExpr(dense, dense, [&] { return N(rng); });
    Eigen::MatrixXd G = Eigen::MatrixXd::Zero(n, n);
    G.topLeftCorner(dense, dense) = A * A.transpose() + Eigen::MatrixXd::Identity(dense, dense);
    for (int j = dense; j < n; ++j) G(j, j) = 0.01 + std::abs(N(rng));
    const Eigen::MatrixXd C = Eigen::MatrixXd::NullaryExpr(m, n, [&] { return N(rng); });
    const Eigen::VectorXd a = Eigen::VectorXd::NullaryExpr(n, [&] { return N(rng); });
    Eigen::VectorXd l = Eigen::VectorXd::Constant(m, -0.5), u = Eigen::VectorXd::Constant(m, 0.5);
    l[0] = u[0] = 0.2;  // one equality
    const Eigen::VectorXd xl = Eigen::VectorXd::Constant(n, -0.3), xu = Eigen::VectorXd::Constant(n, 0.3);
    // Permutation: the decoupled variables first, so that the last variable is coupled (when dense ≥ 2).
    Eigen::VectorXi perm(n);
    for (int j = 0; j < n; ++j) perm[j] = (j + nd) % n;  // new index of old variable j
    Eigen::PermutationMatrix<Eigen::Dynamic> P(perm);
    const Eigen::MatrixXd Gp = P * G * P.transpose(), Cp = C * P.transpose();
    const Eigen::VectorXd ap = P * a, xlp = P * xl, xup = P * xu;
    Solver s, sp;
    s.setup(n, m);
    sp.setup(n, m);
    ASSERT_EQ(s.factorize(G, C), Status::NotSolved);
    ASSERT_EQ(sp.factorize(Gp, Cp), Status::NotSolved);
    ASSERT_EQ(s.solve(a, l, u, xl, xu), Status::Optimal) << dense;
    ASSERT_EQ(sp.solve(ap, l, u, xlp, xup), Status::Optimal) << dense;
    const Eigen::VectorXd x_back = P.transpose() * sp.x();
    EXPECT_LE((s.x() - x_back).lpNorm<Eigen::Infinity>(), 1e-9) << dense;
    EXPECT_NEAR(s.info().objective, sp.info().objective, 1e-9 * std::max(1.0, std::abs(s.info().objective))) << dense;
    const KKTResiduals r = kkt_residuals(G, a, C, l, u, xl, xu, s.x(), s.active_set());
    EXPECT_LE(r.stationarity, 1e-9) << dense;
    EXPECT_LE(r.primal, 1e-9) << dense;
  }
}

TEST(Solver, NonConvex) {
  Solver s;
  s.setup(3, 1);
  Eigen::MatrixXd G = Eigen::MatrixXd::Identity(3, 3);
  G(2, 2) = -1e-3;
  EXPECT_EQ(s.factorize(G, Eigen::MatrixXd::Ones(1, 3)), Status::NonConvex);
  EXPECT_EQ(s.info().status, Status::NonConvex);
  EXPECT_FALSE(s.factorized());
  EXPECT_THROW(s.solve(Eigen::VectorXd::Zero(3), Eigen::VectorXd::Zero(1), Eigen::VectorXd::Ones(1),
                       Eigen::VectorXd::Constant(3, -1), Eigen::VectorXd::Constant(3, 1)),
               std::invalid_argument);
  G(2, 2) = 0;  // PSD: not accepted without proximal mode ...
  EXPECT_EQ(s.update_G(G), Status::NonConvex);
  Settings proximal;
  proximal.proximal = true;
  s.update_settings(proximal);  // ... accepted with it
  EXPECT_EQ(s.update_G(G), Status::NotSolved);
}

// The iteration cap really limits the work, and returns a finite iterate.
TEST(Solver, IterationCap) {
  std::mt19937 rng(11);
  const KnownQP k = controller_like(rng);
  const Problem& p = k.p;
  Solver s;
  s.setup(p.n(), p.m());
  ASSERT_EQ(s.factorize(p.G, p.C), Status::NotSolved);
  ASSERT_EQ(s.solve(p.a, p.l, p.u, p.xl, p.xu), Status::Optimal);
  const int full = s.info().iterations;
  ASSERT_GT(full, 10);
  for (int cap : {1, 5, full / 2, full - 1}) {
    Settings st;
    st.max_iterations = cap;
    s.update_settings(st);
    EXPECT_EQ(s.solve(p.a, p.l, p.u, p.xl, p.xu), Status::MaxIterations) << cap;
    EXPECT_LE(s.info().iterations, cap);
    EXPECT_TRUE(s.x().allFinite());
    EXPECT_EQ(s.info().status, Status::MaxIterations);
  }
  Settings st;
  st.max_iterations = full;
  s.update_settings(st);
  EXPECT_EQ(s.solve(p.a, p.l, p.u, p.xl, p.xu), Status::Optimal);
}

// A looser feasibility tolerance accepts small violations and does less work.
TEST(Solver, FeasibilityToleranceChangesWork) {
  std::mt19937 rng(13);
  long it_tight = 0, it_loose = 0;
  for (int t = 0; t < 10; ++t) {
    const KnownQP k = controller_like(rng);
    const Problem& p = k.p;
    Solver s;
    s.setup(p.n(), p.m());
    ASSERT_EQ(s.factorize(p.G, p.C), Status::NotSolved);
    ASSERT_EQ(s.solve(p.a, p.l, p.u, p.xl, p.xu), Status::Optimal);
    it_tight += s.info().iterations;
    Settings loose;
    loose.feasibility_tol = 1e-1;
    s.update_settings(loose);
    ASSERT_EQ(s.solve(p.a, p.l, p.u, p.xl, p.xu), Status::Optimal);
    it_loose += s.info().iterations;
    // Every row violated by at most tol·‖row‖, every bound by at most tol.
    const Eigen::VectorXd Cx = p.C * s.x();
    for (int i = 0; i < p.m(); ++i) {
      const double nrm = p.C.row(i).norm();
      EXPECT_LE(std::max(p.l[i] - Cx[i], Cx[i] - p.u[i]), 0.1 * nrm * (1 + 1e-9) + 1e-12) << i;
    }
    EXPECT_LE(std::max((p.xl - s.x()).maxCoeff(), (s.x() - p.xu).maxCoeff()), 0.1 + 1e-12);
  }
  std::printf("  iterations over 10 problems: tol 1e-9: %ld, tol 1e-1: %ld\n", it_tight, it_loose);
  EXPECT_LT(it_loose, it_tight);
}

// Proximal mode on PSD problems (G singular) built from the KKT conditions: the objective value is
// unique even when x is not, so compare it and the KKT residuals.
TEST(Solver, ProximalModeOnPsd) {
  std::mt19937 rng(17);
  for (int t = 0; t < 10; ++t) {
    RandomSpec sp;
    sp.n = 20;
    sp.m = 15;
    sp.p_bounded = 0.8;
    KnownQP k = make_known_qp(sp, rng);
    Problem& p = k.p;
    // Make G rank-deficient (rank 12) while keeping x* optimal: a = −Gx* + Cᵀy + z is unchanged
    // in its multiplier part, so recompute a with the new G.
    Eigen::MatrixXd B = Eigen::MatrixXd::Random(p.n(), 12);
    const Eigen::VectorXd gx_old = p.G * k.x_star;
    p.G = B * B.transpose();
    p.a += gx_old - p.G * k.x_star;
    const double f_star = 0.5 * k.x_star.dot(p.G * k.x_star) + p.a.dot(k.x_star);
    Settings st;
    st.proximal = true;
    Solver s;
    s.setup(p.n(), p.m(), st);
    ASSERT_EQ(s.factorize(p.G, p.C), Status::NotSolved);
    ASSERT_EQ(s.solve(p.a, p.l, p.u, p.xl, p.xu), Status::Optimal) << t;
    EXPECT_NEAR(s.info().objective, f_star, 1e-7 * std::max(1.0, std::abs(f_star))) << t;
    const double tol = 1e-6 * std::max(1.0, p.a.lpNorm<Eigen::Infinity>());
    EXPECT_LE(s.info().kkt.stationarity, tol) << t;
    EXPECT_LE(s.info().kkt.primal, 1e-8) << t;
    EXPECT_LE(s.info().kkt.dual_sign, 1e-8) << t;
  }
}

// No heap allocation in factorize (after setup), update_G/update_C, or any kind of solve, with J
// in double or in float.
TEST(Solver, NoAllocation) {
  std::mt19937 rng(19);
  for (const bool single : {false, true})
  for (const bool proximal : {false, true}) {
    const KnownQP k = controller_like(rng), k2 = controller_like(rng);
    const Problem& p = k.p;
    Settings st;
    st.proximal = proximal;
    if (single) st.factor_precision = FactorPrecision::Single;
    Solver s;
    s.setup(p.n(), p.m(), st);
    std::vector<ActiveConstraint> warm;
    warm.reserve(p.n());
    long eigen_or_new = 0, mallocs = 0;
    {
      const long m0 = frugal::testing::g_mallocs.load();
      frugal::testing::NoMallocScope scope;
      ASSERT_EQ(s.factorize(p.G, p.C), Status::NotSolved);
      s.solve(p.a, p.l, p.u, p.xl, p.xu);
      s.solve(p.a, p.l, p.u, p.xl, p.xu, &s.active_set());
      warm.assign(s.active_set().begin(), s.active_set().end());  // within capacity
      ASSERT_EQ(s.update_G(k2.p.G), Status::NotSolved);
      s.solve(p.a, p.l, p.u, p.xl, p.xu, &warm);
      s.update_C(k2.p.C);
      s.solve(k2.p.a, k2.p.l, k2.p.u, k2.p.xl, k2.p.xu, &warm);
      s.solve(k2.p.a, k2.p.l, k2.p.u, k2.p.xl, k2.p.xu);
      s.solve(k.p.a, k.p.l, k.p.u, k.p.xl, k.p.xu);    // the second cold solve: keeps its equality block
      s.solve(k2.p.a, k2.p.l, k2.p.u, k2.p.xl, k2.p.xu);  // the third: reuses it
      EXPECT_EQ(s.row_multipliers().size(), p.m());          // dense multipliers, filled on request
      EXPECT_EQ(s.bound_multipliers().size(), p.n());
      eigen_or_new = scope.allocations();
      mallocs = frugal::testing::g_mallocs.load() - m0;
    }
    EXPECT_EQ(eigen_or_new, 0) << "proximal=" << proximal << " single=" << single;
    EXPECT_EQ(mallocs, 0) << "proximal=" << proximal << " single=" << single;
    EXPECT_TRUE(s.x().allFinite());
  }
  // The interposer does see allocations (the check above can fail).
  const long m0 = frugal::testing::g_mallocs.load();
  Eigen::VectorXd v(1000);
  v.setZero();
  EXPECT_GT(frugal::testing::g_mallocs.load() - m0, 0);
}

}  // namespace
}  // namespace frugal::qp

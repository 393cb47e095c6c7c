// Random QPs with a known optimum (built from the KKT conditions, see random_qp.hpp), including
// degenerate ones, and infeasible ones. Every solve is checked against x*, f*, and the KKT residuals
// (from Info, from the free function kkt_residuals, and recomputed here with plain Eigen).
// GCC 12 reports false -Wmaybe-uninitialized positives inside Eigen's AVX-512 packet code.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <gtest/gtest.h>

#include <random>

#include "qp/solver.hpp"
#include "random_qp.hpp"

namespace frugal::qp {
namespace {

using testing::KnownQP;
using testing::make_known_qp;
using testing::RandomSpec;

// Plain-Eigen KKT check, written independently of both the solver and kkt_residuals().
KKTResiduals eigen_kkt(const Problem& p, const Eigen::VectorXd& x, const std::vector<ActiveConstraint>& act) {
  Eigen::VectorXd y = Eigen::VectorXd::Zero(p.m()), z = Eigen::VectorXd::Zero(p.n());
  KKTResiduals r;
  const Eigen::VectorXd Cx = p.C * x;
  for (const auto& c : act) {
    const double s = c.side == ActiveConstraint::Side::Upper ? -c.multiplier : c.multiplier;
    const bool row = c.kind == ActiveConstraint::Kind::Row;
    (row ? y[c.index] : z[c.index]) += s;
    const double v = row ? Cx[c.index] : x[c.index];
    const double lo = row ? p.l[c.index] : p.xl[c.index], hi = row ? p.u[c.index] : p.xu[c.index];
    r.complementarity = std::max(r.complementarity, std::abs(c.multiplier * (c.side == ActiveConstraint::Side::Upper ? hi - v : v - lo)));
    if (c.side != ActiveConstraint::Side::Equal) r.dual_sign = std::max(r.dual_sign, -c.multiplier);
  }
  r.stationarity = (p.G * x + p.a - p.C.transpose() * y - z).lpNorm<Eigen::Infinity>();
  r.primal = 0;
  if (p.m() > 0) r.primal = std::max({0.0, (p.l - Cx).maxCoeff(), (Cx - p.u).maxCoeff()});
  r.primal = std::max({r.primal, (p.xl - x).maxCoeff(), (x - p.xu).maxCoeff()});
  return r;
}

void expect_kkt_small(const KKTResiduals& r, double tol, const std::string& what) {
  EXPECT_LE(r.stationarity, tol) << what;
  EXPECT_LE(r.primal, tol) << what;
  EXPECT_LE(r.complementarity, tol) << what;
  EXPECT_LE(r.dual_sign, tol) << what;
}

// Solves k cold (and warm from its own optimal set) and checks everything.
void check_known(const KnownQP& k, const std::string& what, Solver& s, bool weak_ok) {
  const Problem& p = k.p;
  s.setup(p.n(), p.m());
  ASSERT_EQ(s.factorize(p.G, p.C), Status::NotSolved) << what;
  const Status st = s.solve(p.a, p.l, p.u, p.xl, p.xu);
  ASSERT_EQ(st, Status::Optimal) << what << " iterations " << s.info().iterations;
  const double scale = std::max(1.0, k.x_star.lpNorm<Eigen::Infinity>());
  EXPECT_LE((s.x() - k.x_star).lpNorm<Eigen::Infinity>(), 1e-7 * scale) << what;
  EXPECT_NEAR(s.info().objective, k.f_star, 1e-8 * std::max(1.0, std::abs(k.f_star))) << what;
  const double ktol = 1e-8 * std::max(1.0, p.a.lpNorm<Eigen::Infinity>());
  expect_kkt_small(s.info().kkt, ktol, what + " (info)");
  const KKTResiduals free_fn = kkt_residuals(p.G, p.a, p.C, p.l, p.u, p.xl, p.xu, s.x(), s.active_set());
  const KKTResiduals mine = eigen_kkt(p, s.x(), s.active_set());
  expect_kkt_small(free_fn, ktol, what + " (kkt_residuals)");
  expect_kkt_small(mine, ktol, what + " (eigen)");
  EXPECT_NEAR(free_fn.stationarity, mine.stationarity, 1e-9 * std::max(1.0, p.a.lpNorm<Eigen::Infinity>()));
  EXPECT_EQ(s.info().active_set_size, static_cast<int>(s.active_set().size()));

  // Warm start from the optimal active set: nothing to change, except that a weakly active
  // constraint (zero multiplier) may come out at -1e-16, be dropped and be added back.
  const std::vector<ActiveConstraint> warm = s.active_set();
  ASSERT_EQ(s.solve(p.a, p.l, p.u, p.xl, p.xu, &warm), Status::Optimal) << what;
  EXPECT_LE(s.info().iterations, weak_ok ? 4 : 0) << what << ": warm start from the optimum";
  EXPECT_LE((s.x() - k.x_star).lpNorm<Eigen::Infinity>(), 1e-7 * scale) << what;
}

struct Case {
  const char* name;
  RandomSpec spec;
  int count;
};

class RandomKKT : public ::testing::TestWithParam<Case> {};

TEST_P(RandomKKT, KnownOptimum) {
  const Case& c = GetParam();
  std::mt19937 rng(12345);
  Solver s;
  for (int t = 0; t < c.count; ++t) {
    RandomSpec spec = c.spec;
    // Vary the sizes a little around the nominal ones.
    spec.n = std::max(1, spec.n + int(rng() % 5) - 2);
    spec.m = std::max(0, spec.m + int(rng() % 5) - 2);
    const KnownQP k = make_known_qp(spec, rng);
    check_known(k, std::string(c.name) + " #" + std::to_string(t), s, c.spec.p_weak > 0);
    if (::testing::Test::HasFatalFailure()) return;
  }
}

RandomSpec spec(int n, int m) {
  RandomSpec s;
  s.n = n;
  s.m = m;
  return s;
}

std::vector<Case> cases() {
  std::vector<Case> v;
  v.push_back({"small", spec(5, 6), 60});
  v.push_back({"medium", spec(30, 40), 30});
  {
    RandomSpec s = spec(40, 30);
    s.p_eq = 0.0;
    s.p_active = 0.0;
    s.p_bounded = 1.0;
    s.p_bound_active = 0.6;
    v.push_back({"bounds_only", s, 20});
  }
  {
    RandomSpec s = spec(20, 25);
    s.dependent_eqs = 4;
    s.p_eq = 0.3;
    v.push_back({"dependent_equalities", s, 30});
  }
  {
    RandomSpec s = spec(20, 20);
    s.zero_rows = 5;
    v.push_back({"zero_rows", s, 20});
  }
  {
    RandomSpec s = spec(25, 20);
    s.p_fixed = 0.25;
    v.push_back({"fixed_variables", s, 20});
  }
  {
    RandomSpec s = spec(20, 40);
    s.p_eq = 0.1;
    s.p_active = 0.8;
    s.p_bounded = 0.8;
    s.p_bound_active = 0.6;
    v.push_back({"many_active", s, 20});  // often more active constraints than variables
  }
  {
    RandomSpec s = spec(20, 30);
    s.p_active = 0.6;
    s.p_weak = 0.5;
    s.p_bound_active = 0.5;
    v.push_back({"weakly_active", s, 20});  // active with zero multipliers: degenerate
  }
  {
    RandomSpec s = spec(30, 30);
    s.cond = 1e6;
    v.push_back({"ill_conditioned", s, 20});
  }
  {
    RandomSpec s = spec(72, 120);
    s.p_eq = 0.15;
    s.p_active = 0.2;
    s.p_bounded = 0.6;
    v.push_back({"controller_sized", s, 8});
  }
  return v;
}

INSTANTIATE_TEST_SUITE_P(Families, RandomKKT, ::testing::ValuesIn(cases()),
                         [](const ::testing::TestParamInfo<Case>& i) { return std::string(i.param.name); });

// Infeasible problems: each must be reported as such, with a finite x.
TEST(RandomKKT, InfeasibleDetected) {
  std::mt19937 rng(777);
  Solver s;
  const double inf = std::numeric_limits<double>::infinity();
  for (int t = 0; t < 40; ++t) {
    RandomSpec sp = spec(8 + int(rng() % 10), 6 + int(rng() % 10));
    KnownQP k = make_known_qp(sp, rng);
    Problem& p = k.p;
    const int n = p.n();
    const int kind = t % 4;
    const int m0 = p.m();
    Eigen::MatrixXd C2 = Eigen::MatrixXd::Zero(m0 + 2, n);
    C2.topRows(m0) = p.C;
    Eigen::VectorXd l2(m0 + 2), u2(m0 + 2);
    l2.head(m0) = p.l;
    u2.head(m0) = p.u;
    Eigen::RowVectorXd c = Eigen::RowVectorXd::Random(n);
    if (kind == 0) {  // cᵀx ≥ 1 and cᵀx ≤ 0
      C2.row(m0) = c;
      l2[m0] = 1, u2[m0] = inf;
      C2.row(m0 + 1) = c;
      l2[m0 + 1] = -inf, u2[m0 + 1] = 0;
    } else if (kind == 1) {  // inconsistent dependent equalities
      C2.row(m0) = c;
      l2[m0] = u2[m0] = 1;
      C2.row(m0 + 1) = 2 * c;
      l2[m0 + 1] = u2[m0 + 1] = 3;
    } else if (kind == 2) {  // row against bounds: x in the box [-1,1]^n, cᵀx ≥ ‖c‖₁ + 1
      p.xl.setConstant(-1);
      p.xu.setConstant(1);
      C2.row(m0) = c;
      l2[m0] = c.lpNorm<1>() + 1;
      u2[m0] = inf;
      C2.row(m0 + 1).setZero();
      l2[m0 + 1] = -1, u2[m0 + 1] = 1;
    } else {  // an all-zero row whose bounds exclude 0
      C2.row(m0).setZero();
      l2[m0] = 0.5, u2[m0] = 1;
      C2.row(m0 + 1) = c;
      l2[m0 + 1] = -1, u2[m0 + 1] = 1;
    }
    s.setup(n, m0 + 2);
    ASSERT_EQ(s.factorize(p.G, C2), Status::NotSolved);
    EXPECT_EQ(s.solve(p.a, l2, u2, p.xl, p.xu), Status::Infeasible) << "case " << t << " kind " << kind;
    EXPECT_TRUE(s.x().allFinite());
  }
}

}  // namespace
}  // namespace frugal::qp

// Sizes that are not multiples of 8: the solver's register-blocked paths (panel.hpp: the blocked
// add from an empty set, x = J y, the products with J0) serve every n up to kMaxPanelRows by a
// tail of fewer than 8 rows. Checked against the reference path, the same problem solved by
// Eigen's general products: the problem with a block of extra coupled, unconstrained variables
// appended, which takes the solver past kMaxPanelRows without changing the solution on the
// original variables (the extra block decouples in exact arithmetic).
#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "../../bench/qp_family.hpp"
#include "../../fuzz/qp_input_check.hpp"
#include "qp/panel.hpp"
#include "qp/solver.hpp"
#include "random_qp.hpp"

namespace frugal::qp {
namespace {

using testing::KnownQP;
using testing::make_known_qp;
using testing::RandomSpec;

constexpr double kInf = std::numeric_limits<double>::infinity();

// p with `extra` variables appended: a dense, well-conditioned SPD block of G (coupled among
// themselves, so that they are neither separable nor a diagonal tail), a linear term, no rows, free.
Problem with_extra_block(const Problem& p, int extra, std::mt19937& rng) {
  std::normal_distribution<double> N(0, 1);
  const int n = p.n(), N_ = n + extra;
  Problem q;
  Eigen::MatrixXd B(extra, extra);
  for (int i = 0; i < B.size(); ++i) B.data()[i] = N(rng);
  q.G = Eigen::MatrixXd::Zero(N_, N_);
  q.G.topLeftCorner(n, n) = p.G;
  q.G.bottomRightCorner(extra, extra) = B * B.transpose() / extra + Eigen::MatrixXd::Identity(extra, extra);
  q.C = Eigen::MatrixXd::Zero(p.m(), N_);
  q.C.leftCols(n) = p.C;
  q.a.resize(N_);
  q.a.head(n) = p.a;
  for (int j = n; j < N_; ++j) q.a[j] = N(rng);
  q.xl = Eigen::VectorXd::Constant(N_, -kInf);
  q.xu = Eigen::VectorXd::Constant(N_, kInf);
  q.xl.head(n) = p.xl;
  q.xu.head(n) = p.xu;
  q.l = p.l;
  q.u = p.u;
  return q;
}

struct Solved {
  Status status;
  Eigen::VectorXd x;
  std::vector<ActiveConstraint> active;
};
Solved solve(const Problem& p) {
  Solver s;
  s.setup(p.n(), p.m());
  EXPECT_EQ(s.factorize(p.G, p.C), Status::NotSolved);
  Solved r{s.solve(p.a, p.l, p.u, p.xl, p.xu), s.x(), s.active_set()};
  const KKTResiduals k = frugal::fuzz::independent_relative_kkt(p, s.x(), s.active_set(), s.settings().feasibility_tol);
  EXPECT_LE(std::max({k.stationarity, k.primal, k.complementarity, k.dual_sign}), 1e-9);
  // A warm start from the answer's own set gives the same answer.
  const std::vector<ActiveConstraint> warm = s.active_set();
  EXPECT_EQ(s.solve(p.a, p.l, p.u, p.xl, p.xu, &warm), r.status);
  EXPECT_LE((s.x() - r.x).lpNorm<Eigen::Infinity>(), 1e-10 * std::max(1.0, r.x.lpNorm<Eigen::Infinity>()));
  return r;
}

// The active constraints of a (kind, index, side), sorted: comparable between the two paths.
std::vector<std::tuple<int, int, int>> keys(const std::vector<ActiveConstraint>& active, int n) {
  std::vector<std::tuple<int, int, int>> k;
  for (const ActiveConstraint& c : active)
    if (c.kind == ActiveConstraint::Kind::Row || c.index < n) k.emplace_back(int(c.kind), c.index, int(c.side));
  std::sort(k.begin(), k.end());
  return k;
}

void expect_same_as_reference(const Problem& p, std::mt19937& rng, const char* what) {
  const int n = p.n();
  const Solved fast = solve(p);
  ASSERT_EQ(fast.status, Status::Optimal) << what;
  const Problem big = with_extra_block(p, kMaxPanelRows + 4 - n, rng);
  const Solved ref = solve(big);
  ASSERT_EQ(ref.status, Status::Optimal) << what;
  const double scale = std::max(1.0, ref.x.head(n).lpNorm<Eigen::Infinity>());
  EXPECT_LE((fast.x - ref.x.head(n)).lpNorm<Eigen::Infinity>(), 1e-10 * scale) << what;
  EXPECT_EQ(keys(fast.active, n), keys(ref.active, n)) << what;
}

// Random strictly convex QPs with equalities, active rows and bounds, at every tail length and
// at sizes on either side of the controller's 72: the fast path (n ≤ 96) against the reference
// path and the known optimum.
TEST(Sizes, EveryTailMatchesTheReferencePath) {
  std::mt19937 rng(71);
  for (int n : {9, 33, 65, 71, 72, 73, 74, 75, 76, 77, 78, 79, 81, 90, 95, 96}) {
    for (int trial = 0; trial < 3; ++trial) {
      RandomSpec s;
      s.n = n;
      s.m = n + 20;
      s.p_eq = 0.2;
      s.p_bounded = 0.5;
      s.cond = 1e3;
      const KnownQP k = make_known_qp(s, rng);
      SCOPED_TRACE("n = " + std::to_string(n) + ", trial " + std::to_string(trial));
      expect_same_as_reference(k.p, rng, "random");
      Solver sol;
      sol.setup(n, k.p.m());
      ASSERT_EQ(sol.factorize(k.p.G, k.p.C), Status::NotSolved);
      ASSERT_EQ(sol.solve(k.p.a, k.p.l, k.p.u, k.p.xl, k.p.xu), Status::Optimal);
      EXPECT_LE((sol.x() - k.x_star).lpNorm<Eigen::Infinity>(), 1e-8 * std::max(1.0, k.x_star.lpNorm<Eigen::Infinity>()));
    }
  }
}

// The controller-like family for robots of 44, 47 and 50 joints (n = 74, 77, 80): the dense block
// (q̈, 50 to 56 variables) and a diagonal tail (the forces), so that the padded block of J0 fits
// in n rows while n itself is no multiple of 8. Every problem of a short sequence is optimal and
// agrees with the reference path; warm starts along the sequence agree with cold solves.
TEST(Sizes, ControllerLikeFamilyAt74And77Variables) {
  std::mt19937 rng(73);
  for (int joints : {44, 47, 50}) {
    const bench::QpFamily family(20240613, {}, joints);
    ASSERT_EQ(family.n(), 30 + joints);
    SCOPED_TRACE("n = " + std::to_string(family.n()));
    Solver warm_solver;
    warm_solver.setup(family.n(), family.m());
    std::vector<ActiveConstraint> warm;
    for (int k = 0; k < 60; ++k) {
      const Problem p = family.problem(k);
      if (k % 20 == 0) expect_same_as_reference(p, rng, "family");
      ASSERT_EQ(warm_solver.factorize(p.G, p.C), Status::NotSolved);
      ASSERT_EQ(warm_solver.solve(p.a, p.l, p.u, p.xl, p.xu, k > 0 ? &warm : nullptr), Status::Optimal) << k;
      warm = warm_solver.active_set();
      Solver cold;
      cold.setup(family.n(), family.m());
      ASSERT_EQ(cold.factorize(p.G, p.C), Status::NotSolved);
      ASSERT_EQ(cold.solve(p.a, p.l, p.u, p.xl, p.xu), Status::Optimal) << k;
      EXPECT_LE((warm_solver.x() - cold.x()).lpNorm<Eigen::Infinity>(), 1e-8 * std::max(1.0, cold.x().lpNorm<Eigen::Infinity>()))
          << k;
    }
  }
}

}  // namespace
}  // namespace frugal::qp

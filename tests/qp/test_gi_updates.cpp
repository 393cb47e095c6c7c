// The GI linear algebra on its own: after adds (one by one or as a block), full dual steps and
// drops, J Jᵀ = G⁻¹, JᵀN_A = [R; 0] and R⁻¹R = I must hold; the kept equality block restores the
// same state.
#include "qp/equality_block.hpp"
#include "qp/gi_updates.hpp"

#include <gtest/gtest.h>

#include <Eigen/LU>

#include <random>

namespace frugal::qp {
namespace {

struct Fixture {
  int n;
  Eigen::MatrixXd G, N;  // N: candidate normals, one per column
  GFactor factor;
  GIUpdates gi;
  Fixture(int n_, int k, unsigned seed, bool single = false) : n(n_) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(-1, 1);
    Eigen::MatrixXd B(n, n);
    for (int i = 0; i < n * n; ++i) B.data()[i] = u(rng);
    G = B * B.transpose() + n * Eigen::MatrixXd::Identity(n, n);
    N.resize(n, k);
    for (int i = 0; i < n * k; ++i) N.data()[i] = u(rng);
    factor.setup(n);
    factor.allocate();
    factor.split(G);
    EXPECT_TRUE(factor.factorize(G, 0.0));
    gi.setup(n);
    gi.allocate(single);
    gi.reset();
    gi.materialize(factor);
  }
  // The invariants for the normals of columns cols (in the active set's order).
  void expect_invariants(const std::vector<int>& cols, double tol = 1e-11) {
    const int q = static_cast<int>(cols.size());
    const Eigen::MatrixXd J = gi.single() ? Eigen::MatrixXd(gi.J_single().topRows(n).cast<double>()) : Eigen::MatrixXd(gi.J().topRows(n));
    EXPECT_LE((J * J.transpose() - G.inverse()).lpNorm<Eigen::Infinity>(), tol);
    Eigen::MatrixXd NA(n, q);
    for (int k = 0; k < q; ++k) NA.col(k) = N.col(cols[k]);
    const Eigen::MatrixXd JtN = J.transpose() * NA;
    const Eigen::MatrixXd R = gi.R().topLeftCorner(q, q).triangularView<Eigen::Upper>();
    EXPECT_LE((JtN.topRows(q) - R).lpNorm<Eigen::Infinity>(), tol);
    EXPECT_LE(JtN.bottomRows(n - q).lpNorm<Eigen::Infinity>(), tol);
    EXPECT_LE((gi.R_inverse().topLeftCorner(q, q) * R - Eigen::MatrixXd::Identity(q, q)).lpNorm<Eigen::Infinity>(), tol);
  }
};

TEST(GIUpdates, AddDropAndStepKeepTheInvariants) {
  for (int n : {6, 9, 74}) {
    Fixture f(n, 5, 7u + n);
    std::vector<int> cols;
    for (int c = 0; c < 4; ++c) {
      f.gi.project_row(f.N.col(c).data(), 1);
      ASSERT_TRUE(f.gi.add(c, 1e-12));
      cols.push_back(c);
      f.expect_invariants(cols);
    }
    // A dependent normal (a combination of the active ones) is refused and changes nothing.
    const Eigen::VectorXd dep = f.N.col(0) - 2.0 * f.N.col(2);
    f.gi.project_row(dep.data(), 1);
    EXPECT_FALSE(f.gi.add(4, 1e-12));
    f.expect_invariants(cols);
    f.gi.drop(1, 4, false);
    cols.erase(cols.begin() + 1);
    f.expect_invariants(cols);
    // A full dual step with the reflection folded in, against step() then add().
    f.gi.project_row(f.N.col(4).data(), 1);
    const int q = 3;
    const double d2n = f.gi.d2_norm(q);
    Eigen::VectorXd x1 = Eigen::VectorXd::Ones(n), x2 = x1;
    GIUpdates copy = f.gi;
    copy.step(q, 0.25, x2);
    double alpha, beta;
    f.gi.reflector(q, d2n, alpha, beta);
    f.gi.step_and_reflect(q, 0.25, alpha, beta, x1.data());
    f.gi.append_column(q, alpha, false);
    EXPECT_LE((x1 - x2).lpNorm<Eigen::Infinity>(), 1e-13);
    cols.push_back(4);
    f.expect_invariants(cols);
  }
}

// J in float (Settings::factor_precision): the same operations keep the invariants to float
// accuracy (G's entries are O(n), J's O(1/√n)), and the kept equality block restores the float J
// exactly.
TEST(GIUpdates, SinglePrecisionKeepsTheInvariantsToFloatAccuracy) {
  for (int n : {9, 74}) {
    Fixture f(n, 8, 3u + n, true);
    ASSERT_TRUE(f.gi.single());
    const double tol = 2e-6;
    for (int c = 0; c < 4; ++c) f.gi.block_normals().col(c).head(n) = f.N.col(c);
    int taken[74];
    ASSERT_EQ(f.gi.add_block(f.factor, 4, 1e-12, taken), 4);
    std::vector<int> cols{0, 1, 2, 3};
    f.expect_invariants(cols, tol);
    f.gi.project_row(f.N.col(4).data(), 1);
    ASSERT_TRUE(f.gi.add(4, 1e-12));
    cols.push_back(4);
    f.expect_invariants(cols, tol);
    f.gi.drop(1, 5, false);
    cols.erase(cols.begin() + 1);
    f.expect_invariants(cols, tol);
    f.gi.project_row(f.N.col(5).data(), 1);
    const int q = 4;
    const double d2n = f.gi.d2_norm(q);
    Eigen::VectorXd x1 = Eigen::VectorXd::Ones(n), x2 = x1;
    GIUpdates copy = f.gi;
    copy.step(q, 0.25, x2);
    double alpha, beta;
    f.gi.reflector(q, d2n, alpha, beta);
    f.gi.step_and_reflect(q, 0.25, alpha, beta, x1.data());
    f.gi.append_column(q, alpha, false);
    EXPECT_LE((x1 - x2).lpNorm<Eigen::Infinity>(), 1e-13);  // the same float J read the same way
    cols.push_back(5);
    f.expect_invariants(cols, tol);
  }
}

TEST(GIUpdates, BlockAddSkipsDependentColumnsAndIsKept) {
  const int n = 20;
  Fixture f(n, 6, 11);
  f.N.col(3) = f.N.col(0) + f.N.col(1);  // dependent: skipped
  for (int c = 0; c < 6; ++c) f.gi.block_normals().col(c).head(n) = f.N.col(c);
  int taken[20];
  const int p = f.gi.add_block(f.factor, 6, 1e-12, taken);
  ASSERT_EQ(p, 5);
  std::vector<int> cols(taken, taken + p);
  EXPECT_EQ(cols, (std::vector<int>{0, 1, 2, 4, 5}));
  f.expect_invariants(cols);
  // Kept, overwritten by other work, restored.
  ActiveSet active;
  active.setup(n, 6);
  for (int i = 0; i < p; ++i) active.append(cols[i], 1, true, 0.0);
  EqualityBlock kept;
  kept.setup(n, 6);
  kept.allocate(24);
  Eigen::VectorXd metric = Eigen::VectorXd::LinSpaced(n + 6, 1, 2), metric_out(n + 6);
  const int ids[6] = {0, 1, 2, 3, 4, 5};
  EXPECT_FALSE(kept.worth_keeping());  // the first block under a factorization is not kept
  EXPECT_TRUE(kept.worth_keeping());
  kept.keep(ids, 6, p, 1e-12, f.gi, active, metric);
  EXPECT_TRUE(kept.matches(ids, 6, 1e-12));
  EXPECT_FALSE(kept.matches(ids, 5, 1e-12));
  EXPECT_FALSE(kept.matches(ids, 6, 1e-10));
  f.gi.drop(0, p, false);
  active.clear();
  EXPECT_EQ(kept.restore(f.gi, active, metric_out), p);
  EXPECT_EQ(metric_out, metric);
  EXPECT_EQ(active.size(), p);
  for (int i = 0; i < p; ++i) EXPECT_EQ(active.id(i), cols[i]);
  f.expect_invariants(cols);
  kept.invalidate();
  EXPECT_FALSE(kept.matches(ids, 6, 1e-12));
}

TEST(GIUpdates, SolveOnActiveSetMeetsTheEqualityQP) {
  const int n = 10;
  Fixture f(n, 3, 13);
  for (int c = 0; c < 3; ++c) {
    f.gi.project_row(f.N.col(c).data(), 1);
    ASSERT_TRUE(f.gi.add(c, 1e-12));
  }
  const Eigen::VectorXd a = Eigen::VectorXd::Random(n), b = Eigen::VectorXd::Random(3);
  Eigen::VectorXd x(n), mult(n);
  for (bool refine : {false, true}) {
    f.gi.solve_on_active_set(3, b.data(), a, refine, x, mult);
    EXPECT_LE((f.N.transpose() * x - b).lpNorm<Eigen::Infinity>(), 1e-12);               // on the set
    EXPECT_LE((f.G * x + a - f.N * mult.head(3)).lpNorm<Eigen::Infinity>(), 1e-11);     // stationary
  }
}

}  // namespace
}  // namespace frugal::qp

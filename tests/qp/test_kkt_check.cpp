// The final check on a known optimum: it confirms the right (x, multipliers) and refuses a
// perturbed x, a wrong multiplier and a multiplier of the wrong sign; the Farkas check accepts a
// true certificate only.
#include "qp/kkt_check.hpp"

#include <gtest/gtest.h>

#include <limits>

namespace frugal::qp {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// min ½‖x‖² − x₀ − x₁  s.t.  x₀ + x₁ ≤ 1,  x₂ ≥ 1:  x = (½, ½, 1), λ_row = ½ (upper side), z₂ = 1.
struct Known {
  int n = 3, m = 1;
  Eigen::MatrixXd G = Eigen::MatrixXd::Identity(3, 3), C{1, 3};
  Eigen::VectorXd a{3}, x{3}, Cx{1};
  GFactor factor;
  TiledRows rows;
  ProblemBounds bounds;
  ActiveSet active;
  Known() {
    C << 1, 1, 0;
    a << -1, -1, 0;
    x << 0.5, 0.5, 1;
    factor.setup(n);
    factor.allocate();
    factor.split(G);
    EXPECT_TRUE(factor.factorize(G, 0.0));
    rows.setup(n, m, 8);
    rows.assign(C, 0.0);
    bounds.setup(n, m);
    bounds.l << -kInf;
    bounds.u << 1;
    bounds.xl << -kInf, -kInf, 1;
    bounds.xu << kInf, kInf, kInf;
    active.setup(n, m);
    active.append(0, -1, false, 0.5);
    active.append(m + 2, 1, false, 1.0);
  }
  bool check(Info& info) {
    Cx = C * x;
    KktCheck k;
    k.setup(n, m);
    return k.check({factor, rows, bounds, active, a, x, Cx}, Settings{}, info);
  }
};

TEST(KktCheck, ConfirmsTheKnownOptimum) {
  Known p;
  Info info;
  EXPECT_TRUE(p.check(info));
  EXPECT_LE(info.kkt.stationarity, 1e-15);
  EXPECT_LE(info.kkt_relative.stationarity, 1e-15);
  EXPECT_EQ(info.kkt.primal, 0.0);
  EXPECT_DOUBLE_EQ(info.objective, 0.5 * 1.5 - 1.0);
}

TEST(KktCheck, RefusesWrongPoints) {
  {
    Known p;
    p.x[0] += 1e-4;  // not stationary, and the row violated
    Info info;
    EXPECT_FALSE(p.check(info));
    EXPECT_GT(info.kkt_relative.stationarity, 1e-6);
  }
  {
    Known p;
    p.active.multipliers()[0] = 0.6;  // a wrong multiplier
    Info info;
    EXPECT_FALSE(p.check(info));
    EXPECT_NEAR(info.kkt.stationarity, 0.1, 1e-15);
  }
  {
    Known p;
    p.active.multipliers()[1] = -1.0;  // the bound's multiplier of the wrong sign
    p.a[2] = -2.0;                     // (stationary again with it)
    Info info;
    EXPECT_FALSE(p.check(info));
    EXPECT_GT(info.kkt_relative.dual_sign, 1e-6);
  }
  {
    Known p;
    p.x[2] = 0.9;  // below its active bound
    p.a[2] = 0.1;                      // (stationary with z₂ = 1)
    Info info;
    EXPECT_FALSE(p.check(info));
    EXPECT_NEAR(info.kkt.primal, 0.1, 1e-15);
  }
}

TEST(KktCheck, FarkasCertificate) {
  // x₀ ≥ 1 (row 0, active) and x₀ ≤ 0 (row 1, its upper side to add): y = (1, 1) on the two
  // normals e₀ and −e₀ sums to 0 with yᵀb = 1 − 0 > 0.
  const int n = 2, m = 2;
  Eigen::MatrixXd C(2, 2);
  C << 1, 0, 1, 0;
  TiledRows rows;
  rows.setup(n, m, 8);
  rows.assign(C, 0.0);
  ProblemBounds b;
  b.setup(n, m);
  b.l << 1, -kInf;
  b.u << kInf, 0;
  b.xl.setConstant(-kInf);
  b.xu.setConstant(kInf);
  ActiveSet active;
  active.setup(n, m);
  active.append(0, 1, false, 0.0);
  Eigen::VectorXd rates(2), sum(2);
  rates << -1, 0;  // r = R⁻¹d₁ of the added normal −e₀ against e₀
  EXPECT_TRUE(farkas_certificate_holds(1, -1, false, rates, active, rows, b, sum));
  rates << -0.5, 0;  // the normals do not cancel
  EXPECT_FALSE(farkas_certificate_holds(1, -1, false, rates, active, rows, b, sum));
  rates << -1, 0;
  b.u << kInf, 1;  // feasible (x₀ = 1): yᵀb = 0
  EXPECT_FALSE(farkas_certificate_holds(1, -1, false, rates, active, rows, b, sum));
}

}  // namespace
}  // namespace frugal::qp

// The active set's bookkeeping: positions, erase (later entries move down), export in the public
// sign convention, and the bounds' right-hand sides.
#include "qp/active_set.hpp"

#include <gtest/gtest.h>

#include <limits>

namespace frugal::qp {
namespace {

TEST(ActiveSet, PlaceEraseAndExport) {
  const int n = 4, m = 3;
  ActiveSet s;
  s.setup(n, m);
  s.append(1, 1, true, -2.0);      // row 1, equality, multiplier −2 (sign +1)
  s.append(m + 2, -1, false, 3.0); // upper bound of x_2
  s.append(0, 1, false, 0.5);      // row 0 from below
  EXPECT_EQ(s.size(), 3);
  EXPECT_EQ(s.position(m + 2), 1);
  EXPECT_TRUE(s.is_bound(1));
  EXPECT_FALSE(s.contains(2));
  s.erase(1);
  EXPECT_EQ(s.size(), 2);
  EXPECT_EQ(s.position(m + 2), -1);
  EXPECT_EQ(s.position(0), 1);
  EXPECT_EQ(s.id(1), 0);
  EXPECT_EQ(s.multiplier(1), 0.5);
  std::vector<ActiveConstraint> out;
  s.append(m, -1, true, 4.0);  // x_0 fixed, stored with sign −1: exported as −4
  s.export_to(out);
  ASSERT_EQ(out.size(), 3u);
  EXPECT_EQ(out[0].kind, ActiveConstraint::Kind::Row);
  EXPECT_EQ(out[0].side, ActiveConstraint::Side::Equal);
  EXPECT_EQ(out[0].multiplier, -2.0);
  EXPECT_EQ(out[1].side, ActiveConstraint::Side::Lower);
  EXPECT_EQ(out[2].kind, ActiveConstraint::Kind::Bound);
  EXPECT_EQ(out[2].index, 0);
  EXPECT_EQ(out[2].multiplier, -4.0);
  s.multipliers()[1] = -1e-17;
  s.clamp_inequality_multipliers();
  EXPECT_EQ(s.multiplier(1), 0.0);
  EXPECT_EQ(s.multiplier(0), -2.0);  // an equality's sign is kept
  s.clear();
  EXPECT_EQ(s.size(), 0);
  for (int id = 0; id < n + m; ++id) EXPECT_EQ(s.position(id), -1);
}

TEST(ActiveSet, RightHandSides) {
  ProblemBounds b;
  b.setup(2, 1);
  b.l << -1;
  b.u << 2;
  b.xl << 0, -std::numeric_limits<double>::infinity();
  b.xu << 0, 5;
  EXPECT_EQ(b.rhs(0, 1, false), -1);  // c x ≥ l
  EXPECT_EQ(b.rhs(0, -1, false), -2); // −c x ≥ −u
  EXPECT_EQ(b.rhs(1, 1, true), 0);    // x_0 = 0
  EXPECT_EQ(b.rhs(2, -1, false), -5);
  EXPECT_EQ(b.lower(2), -std::numeric_limits<double>::infinity());
}

}  // namespace
}  // namespace frugal::qp

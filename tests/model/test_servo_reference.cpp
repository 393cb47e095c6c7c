// The servo reference a control period hands to the servos: the polynomial sampled at the servo
// rate, the held value, what happens past the period's end, validation, and no allocation.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "common/no_malloc.hpp"
#include "model/servo_reference.hpp"

namespace frugal::model {
namespace {

ServoReference example() {
  ServoReference r(3);
  r.q0 << 0.1, -0.2, 0.3;
  r.v0 << 1.0, 0.0, -2.0;
  r.qdd << 50.0, -20.0, 4.0;
  r.tau_ff << 1, 2, 3;
  r.period_s = 0.02;
  return r;
}

TEST(ServoReference, ServoRateSampling) {
  const ServoReference r = example();
  Eigen::VectorXd q(3), v(3);
  for (double s : {0.0, 0.001, 0.0073, 0.02}) {
    r.sample(s, q, v);
    for (int j = 0; j < 3; ++j) {
      EXPECT_NEAR(q[j], r.q0[j] + r.v0[j] * s + 0.5 * r.qdd[j] * s * s, 1e-15) << s;
      EXPECT_NEAR(v[j], r.v0[j] + r.qdd[j] * s, 1e-15) << s;
    }
  }
  // q̇^u is the derivative of q^u (central difference inside the period).
  Eigen::VectorXd qp(3), qm(3), vd(3);
  r.sample(0.0105, qp, vd);
  r.sample(0.0095, qm, vd);
  r.sample(0.01, q, v);
  EXPECT_LT(((qp - qm) / 0.001 - v).cwiseAbs().maxCoeff(), 1e-9);
  // Past the end the reference stays at s = T instead of extrapolating q̈ (and before 0 at s = 0).
  Eigen::VectorXd q_end(3), v_end(3);
  r.sample(r.period_s, q_end, v_end);
  r.sample(3 * r.period_s, q, v);
  EXPECT_EQ(q, q_end);
  EXPECT_EQ(v, v_end);
  r.sample(-1, q, v);
  EXPECT_EQ(q, r.q0);
  EXPECT_EQ(v, r.v0);
}

TEST(ServoReference, HeldSampling) {
  ServoReference r = example();
  r.sampling = ServoReference::Sampling::Held;
  r.hold_s = 0.5 * r.period_s;
  Eigen::VectorXd q(3), v(3), q_hold(3), v_hold(3);
  ServoReference rate = r;
  rate.sampling = ServoReference::Sampling::ServoRate;
  rate.sample(r.hold_s, q_hold, v_hold);
  for (double s : {0.0, 0.004, 0.02, 1.0}) {
    r.sample(s, q, v);
    EXPECT_EQ(q, q_hold) << s;
    EXPECT_EQ(v, v_hold) << s;
  }
  // hold(): the state itself, at rest in q̈.
  const ServoReference h = ServoReference::hold(r.q0, r.v0, r.tau_ff);
  h.sample(0.5, q, v);
  EXPECT_EQ(q, r.q0);
  EXPECT_EQ(v, r.v0);
  EXPECT_EQ(h.tau_ff, r.tau_ff);
  EXPECT_NO_THROW(check(h, 3));
}

TEST(ServoReference, CheckNamesTheBadMember) {
  auto expect_bad = [](const ServoReference& r, int nj, const std::string& what) {
    try {
      check(r, nj);
      ADD_FAILURE() << "no error, expected one about " << what;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  EXPECT_NO_THROW(check(example(), 3));
  expect_bad(example(), 4, "q0 has 3 entries, expected 4");
  ServoReference r = example();
  r.qdd[1] = std::numeric_limits<double>::quiet_NaN();
  expect_bad(r, 3, "qdd");
  r = example();
  r.tau_ff.resize(2);
  expect_bad(r, 3, "tau_ff");
  r = example();
  r.period_s = -0.01;
  expect_bad(r, 3, "period_s");
  r = example();
  r.sampling = ServoReference::Sampling::Held;
  r.hold_s = 0.03;
  expect_bad(r, 3, "hold_s");
}

TEST(ServoReference, SampleDoesNotAllocate) {
  const ServoReference r = example();
  Eigen::VectorXd q(3), v(3);
  double sink = 0;
  frugal::testing::NoMallocScope scope;
  for (int i = 0; i < 40; ++i) {
    r.sample(i * 0.0005, q, v);
    sink += q[0] + v[2];
  }
  EXPECT_EQ(scope.allocations(), 0);
  EXPECT_TRUE(std::isfinite(sink));
}

}  // namespace
}  // namespace frugal::model

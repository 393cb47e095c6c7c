// The levers of inexactness (docs/levers.md) in the closed loop: each at a moderate setting keeps
// the robot up on the square and within every Table I threshold, with no QP failure (a capped solve
// is not one); the state trigger refreshes fewer times than every period and at least every r-th.
#include <gtest/gtest.h>

#include <cstdio>

#include "experiment/run.hpp"

namespace frugal::experiment {
namespace {

RunSummary run_square(const char* name, const control::ControllerConfig& controller) {
  RunConfig c;
  c.controller = controller;
  const RunSummary s = run_simulation(c);
  std::printf("[%s] fell %d  e_x %.3e m  e_r %.3e rad  e_com %.3e m  e_post %.3e m  failures %d  capped %d  refreshes %ld\n",
              name, s.fell, s.hand_position_m.max, s.hand_orientation_rad.max, s.com_m.max, s.posture_m.max,
              s.qp_failures, s.qp_capped, s.refreshes);
  EXPECT_FALSE(s.fell) << name;
  EXPECT_EQ(s.qp_failures, 0) << name;
  EXPECT_TRUE(s.meets_accuracy) << name;
  return s;
}

control::ControllerConfig moderate() {
  control::ControllerConfig c = RunConfig{}.controller;
  c.update_ratio = 5;
  c.warm_start = true;
  return c;
}

TEST(LeversLoop, StaleModelTermsMeetTableI) {
  control::ControllerConfig c = moderate();
  c.model_terms = control::ModelTerms::AtRefresh;
  c.bias_update_ratio = 5;
  run_square("M at refresh, h every 5th period", c);
}

TEST(LeversLoop, IterationCapMeetsTableI) {
  control::ControllerConfig c = moderate();
  c.iteration_cap = 2;
  const RunSummary s = run_square("iteration cap 2", c);
  EXPECT_LE(s.qp_capped, s.control_periods);
}

TEST(LeversLoop, StateTriggerMeetsTableIWithFewerRefreshes) {
  control::ControllerConfig c = moderate();
  c.refresh_trigger = control::RefreshTrigger::State;
  c.refresh_threshold = 0.01;
  c.update_ratio = 40;
  const RunSummary s = run_square("state trigger 0.01", c);
  EXPECT_LT(s.refreshes, s.control_periods / 2);
  EXPECT_GE(s.refreshes, s.control_periods / 40);
}

TEST(LeversLoop, LooseFeasibilityToleranceMeetsTableI) {
  control::ControllerConfig c = moderate();
  c.qp.feasibility_tol = 1e-6;
  run_square("feasibility_tol 1e-6", c);
}

// The QP solver's J in float: the same closed loop as with double to well within the thresholds
// (every solve is refined in double and checked, so the QP solutions agree to the refinement's
// accuracy; 8 s of simulation amplify the difference little).
TEST(LeversLoop, SinglePrecisionFactorsMatchDouble) {
  const control::ControllerConfig d = moderate();
  control::ControllerConfig c = d;
  c.qp.factor_precision = qp::FactorPrecision::Single;
  const RunSummary sd = run_square("factor_precision double", d);
  const RunSummary ss = run_square("factor_precision single", c);
  EXPECT_EQ(ss.qp_capped, 0);
  EXPECT_NEAR(ss.hand_position_m.max, sd.hand_position_m.max, 1e-3 * sd.hand_position_m.max);
  EXPECT_NEAR(ss.hand_orientation_rad.max, sd.hand_orientation_rad.max, 1e-3 * sd.hand_orientation_rad.max);
  EXPECT_NEAR(ss.com_m.max, sd.com_m.max, 1e-3 * sd.com_m.max);
  EXPECT_NEAR(ss.posture_m.max, sd.posture_m.max, 1e-3 * sd.posture_m.max);
}

}  // namespace
}  // namespace frugal::experiment

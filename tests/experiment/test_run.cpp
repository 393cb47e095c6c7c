// The closed loop end to end: the reference case meets Table I, so does r = 22, a push does not
// topple it (and twice that push does), a recorded QP satisfies its KKT conditions, the files agree
// with the returned summary, configurations round-trip and bad ones are rejected clearly.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "experiment/io.hpp"
#include "experiment/run.hpp"
#include "qp/qp_file.hpp"
#include "qp/solver.hpp"

namespace frugal::experiment {
namespace {

namespace fs = std::filesystem;

std::string fresh_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("frugal_test_run_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  return d.string();
}

void print(const char* name, const RunSummary& s) {
  std::printf(
      "[%s] fell %d (t %.3f)  e_x %.3e/%.3e m  e_r %.3e/%.3e rad  e_com %.3e/%.3e m  e_post %.3e/%.3e m  "
      "QP %.2f ms/s  controller %.2f ms/s  iters %.1f  failures %d  wall %.2f s\n",
      name, s.fell, s.fall_time_s, s.hand_position_m.mean, s.hand_position_m.max, s.hand_orientation_rad.mean,
      s.hand_orientation_rad.max, s.com_m.mean, s.com_m.max, s.posture_m.mean, s.posture_m.max, s.qp_solve_ms_per_s,
      s.controller_ms_per_s, s.qp_iterations_mean, s.qp_failures, s.wall_time_s);
}

// Columns of trajectory.csv by header name.
std::map<std::string, std::vector<std::string>> read_csv(const std::string& path) {
  std::istringstream in(read_file(path));
  std::string line;
  std::getline(in, line);
  std::vector<std::string> names;
  for (std::stringstream ss(line); std::getline(ss, line, ',');) names.push_back(line);
  std::map<std::string, std::vector<std::string>> cols;
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    for (const std::string& n : names) {
      std::string cell;
      std::getline(ss, cell, ',');
      cols[n].push_back(cell);
    }
  }
  return cols;
}

double column_max(const std::vector<std::string>& c) {
  double m = -INFINITY;
  for (const auto& s : c) m = std::max(m, std::stod(s));
  return m;
}
double column_mean(const std::vector<std::string>& c) {
  double sum = 0;
  for (const auto& s : c) sum += std::stod(s);
  return sum / static_cast<double>(c.size());
}

void expect_meets_table1(const RunSummary& s) {
  EXPECT_FALSE(s.fell);
  EXPECT_EQ(s.qp_failures, 0);
  EXPECT_LT(s.hand_position_m.max, kHandPositionThreshold_m);
  EXPECT_LT(s.hand_orientation_rad.max, kHandOrientationThreshold_rad);
  EXPECT_LT(s.com_m.max, kComThreshold_m);
  EXPECT_LT(s.posture_m.max, kPostureThreshold_m);
  EXPECT_TRUE(s.meets_accuracy);
}

TEST(ClosedLoop, ReferenceMeetsTableIAndFilesAgree) {
  const std::string dir = fresh_dir("reference");
  RunConfig c;  // the reference case: 200 Hz, k = 18000, r = 1, no noise, 8 s
  std::vector<TrajectorySample> series;
  const RunSummary s = run_simulation(c, dir, &series);
  print("reference", s);
  EXPECT_EQ(s.control_periods, 1600);
  EXPECT_DOUBLE_EQ(s.duration_s, 8.0);
  expect_meets_table1(s);
  EXPECT_GT(s.qp_solve_ms_per_s, 0);
  EXPECT_GE(s.controller_ms_per_s, s.qp_solve_ms_per_s);
  EXPECT_GT(s.qp_iterations_mean, 0);

  // The hand really moved along the square: the reference spans the side, and the measured
  // hand followed it (so a hand that stays still cannot pass).
  ASSERT_EQ(series.size(), 1600u);
  double ref_span = 0;
  for (const auto& row : series) ref_span = std::max(ref_span, (row.hand_reference_m - series[0].hand_reference_m).norm());
  EXPECT_NEAR(ref_span, std::sqrt(2.0) * c.square.side_m, 1e-3);

  // summary.json is the returned summary; the CSV's columns give its statistics.
  const RunSummary back = summary_from_json(nlohmann::json::parse(read_file(dir + "/summary.json")));
  EXPECT_EQ(to_json(back), to_json(s));
  const auto cols = read_csv(dir + "/trajectory.csv");
  ASSERT_EQ(cols.at("t_s").size(), 1600u);
  const std::pair<const char*, Stat> checks[] = {{"e_hand_position_m", s.hand_position_m},
                                                  {"e_hand_orientation_rad", s.hand_orientation_rad},
                                                  {"e_com_m", s.com_m},
                                                  {"e_posture_m", s.posture_m}};
  for (const auto& [name, st] : checks) {
    EXPECT_EQ(column_max(cols.at(name)), st.max) << name;  // shortest round-trip decimals: exact
    EXPECT_NEAR(column_mean(cols.at(name)), st.mean, 1e-12 * std::abs(st.mean) + 1e-300) << name;
  }
  double qp_us = 0;
  for (const auto& x : cols.at("qp_solve_us")) qp_us += std::stod(x);
  EXPECT_NEAR(qp_us / 1000 / 8.0, s.qp_solve_ms_per_s, 1e-9 * s.qp_solve_ms_per_s);
  // The configuration echoed in the summary reads back as the one that ran.
  const nlohmann::json j = nlohmann::json::parse(read_file(dir + "/summary.json"));
  EXPECT_EQ(to_json(run_config_from_json(j.at("config"))), to_json(c));
  fs::remove_all(dir);
}

// The paper's Fig. 4: G and C refreshed every 22nd period keep the motion within Table I.
TEST(ClosedLoop, UpdateRatio22StaysUp) {
  RunConfig c;
  c.controller.update_ratio = 22;
  std::vector<TrajectorySample> series;
  const RunSummary s = run_simulation(c, "", &series);
  print("r = 22", s);
  EXPECT_EQ(s.control_periods, 1600);
  EXPECT_EQ(s.update_ratio, 22);
  expect_meets_table1(s);
  // G and C were refreshed on every 22nd period only.
  int refreshed = 0;
  for (const auto& row : series) refreshed += row.refactorized ? 1 : 0;
  EXPECT_EQ(refreshed, (static_cast<int>(series.size()) + 21) / 22);
}

// At 50 Hz the period is 20 ms: references held over it (even at mid-period) disturb the soft wrist
// servos enough to break the 1 mrad orientation threshold; sampled at the servo rate they do not.
TEST(ClosedLoop, ServoRateReferencesKeepTheHandOrientationAt50Hz) {
  RunConfig c;
  c.duration_s = 2.0;  // half a lap: the first two sides, where the held case peaks
  c.controller.control_frequency_hz = 50;
  c.controller.hand.gain = 1150;
  c.controller.update_ratio = 5;
  c.controller.warm_start = true;
  const RunSummary servo = run_simulation(c);
  c.controller.servo.reference_sampling = model::ServoReference::Sampling::Held;
  const RunSummary held = run_simulation(c);
  print("50 Hz, servo rate", servo);
  print("50 Hz, held", held);
  EXPECT_FALSE(servo.fell);
  EXPECT_EQ(servo.qp_failures, 0);
  EXPECT_LT(servo.hand_orientation_rad.max, kHandOrientationThreshold_rad);
  EXPECT_LT(servo.hand_position_m.max, kHandPositionThreshold_m);
  EXPECT_GT(held.hand_orientation_rad.max, kHandOrientationThreshold_rad);
  EXPECT_GT(held.hand_orientation_rad.max, 5 * servo.hand_orientation_rad.max);
}

// A sideways push on the torso, 0.2 s from t = 1 s, during the square. kPush_N (an impulse of 20 N·s)
// must be survived; twice that topples the robot, so the first test is not passed by a push too weak
// to matter.
constexpr double kPush_N = 100;
RunConfig pushed(double force_N) {
  RunConfig c;
  c.duration_s = 3.0;
  c.push = sim::Push{Eigen::Vector3d(0, force_N, 0), 1.0, 0.2, ""};
  return c;
}

TEST(ClosedLoop, PushOnTheTorsoDoesNotTopple) {
  std::vector<TrajectorySample> series;
  const RunSummary s = run_simulation(pushed(kPush_N), "", &series);
  print("push", s);
  EXPECT_FALSE(s.fell);
  EXPECT_EQ(s.control_periods, 600);
  EXPECT_EQ(s.qp_failures, 0);
  // The push is felt: the CoM leaves Table I's band while the hand stays within its thresholds.
  EXPECT_GT(s.com_m.max, kComThreshold_m);
  EXPECT_LT(s.hand_position_m.max, kHandPositionThreshold_m);
  EXPECT_LT(s.hand_orientation_rad.max, kHandOrientationThreshold_rad);
  // And it recovers: over the last 0.5 s the CoM and the posture are back within Table I.
  ASSERT_EQ(series.size(), 600u);
  for (std::size_t i = 500; i < series.size(); ++i) {
    EXPECT_LT(series[i].e_com_m, kComThreshold_m) << "t = " << series[i].t_s;
    EXPECT_LT(series[i].e_posture_m, kPostureThreshold_m) << "t = " << series[i].t_s;
  }
}

TEST(ClosedLoop, TwiceThatPushTopplesAndStopsTheRunEarly) {
  // Also a cross-check of the fall detection and of the early stop.
  const RunSummary s = run_simulation(pushed(2 * kPush_N));
  print("push x 2", s);
  EXPECT_TRUE(s.fell);
  EXPECT_GT(s.fall_time_s, 1.0);
  EXPECT_LT(s.control_periods, 600);
  EXPECT_NEAR(s.duration_s, s.control_periods / 200.0, 1e-12);
  EXPECT_FALSE(s.meets_accuracy);
}

TEST(ClosedLoop, RecordedQpSatisfiesItsKktConditions) {
  const std::string dir = fresh_dir("record");
  RunConfig c;
  c.duration_s = 0.1;
  c.record_qp_dir = dir + "/qp";
  const RunSummary s = run_simulation(c, dir);
  ASSERT_EQ(s.control_periods, 20);
  for (int k = 0; k < 20; ++k) {
    char name[32];
    std::snprintf(name, sizeof name, "/%06d.qp", k);
    EXPECT_TRUE(fs::exists(c.record_qp_dir + name)) << name;
  }
  for (const char* file : {"/000000.qp", "/000013.qp"}) {
    const qp::Problem p = qp::read_qp_file(c.record_qp_dir + file);
    ASSERT_GT(p.n(), 24);
    qp::Solver solver;
    solver.setup(p.n(), p.m());
    ASSERT_EQ(solver.factorize(p.G, p.C), qp::Status::NotSolved);
    ASSERT_EQ(solver.solve(p.a, p.l, p.u, p.xl, p.xu), qp::Status::Optimal) << file;
    const Eigen::VectorXd& x = solver.x();
    const qp::KKTResiduals r = qp::kkt_residuals(p.G, p.a, p.C, p.l, p.u, p.xl, p.xu, x, solver.active_set());
    const double scale = 1 + p.G.cwiseAbs().maxCoeff() * x.cwiseAbs().maxCoeff() + p.a.cwiseAbs().maxCoeff();
    EXPECT_LT(r.stationarity, 1e-8 * scale) << file;
    EXPECT_LT(r.primal, 1e-6) << file;
    EXPECT_LT(r.complementarity, 1e-6 * scale) << file;
    EXPECT_LT(r.dual_sign, 1e-8 * scale) << file;
    // Independently of the solver's residuals: the constraints hold at x.
    const Eigen::VectorXd Cx = p.C * x;
    for (int i = 0; i < p.m(); ++i) {
      const double tol = 1e-6 * (1 + p.C.row(i).cwiseAbs().maxCoeff() * x.cwiseAbs().maxCoeff());
      EXPECT_GE(Cx[i], p.l[i] - tol) << file << " row " << i;
      EXPECT_LE(Cx[i], p.u[i] + tol) << file << " row " << i;
    }
    for (int j = 0; j < p.n(); ++j) {
      EXPECT_GE(x[j], p.xl[j] - 1e-9) << file << " variable " << j;
      EXPECT_LE(x[j], p.xu[j] + 1e-9) << file << " variable " << j;
    }
    // The recorded Hessian is the symmetric RᵀWR the solver's convexity assumes.
    EXPECT_LT((p.G - p.G.transpose()).cwiseAbs().maxCoeff(), 1e-9 * p.G.cwiseAbs().maxCoeff());
  }
  fs::remove_all(dir);
}

TEST(ClosedLoop, SameSeedSameResultWithNoise) {
  RunConfig c;
  c.duration_s = 0.5;
  c.controller.noise = 1e-2;
  c.controller.seed = 7;
  const RunSummary a = run_simulation(c), b = run_simulation(c);
  EXPECT_EQ(a.hand_position_m.max, b.hand_position_m.max);
  EXPECT_EQ(a.posture_m.mean, b.posture_m.mean);
  c.controller.seed = 8;
  const RunSummary d = run_simulation(c);
  EXPECT_NE(a.hand_position_m.max, d.hand_position_m.max);
}

TEST(RunConfigJson, RoundTripAndPartialFiles) {
  RunConfig c;
  c.robot = "/some/robot.json";
  c.controller.control_frequency_hz = 50;
  c.controller.hand.gain = 1150;
  c.controller.update_ratio = 5;
  c.controller.noise = 1e-3;
  c.controller.seed = 123456789012345ULL;
  c.controller.qp.max_iterations = 77;
  c.controller.servo.reference_sampling = model::ServoReference::Sampling::Held;
  c.square.sharp = true;
  c.square.side_m = 0.1;
  c.duration_s = 2.5;
  c.push = sim::Push{Eigen::Vector3d(1, 2, 3), 0.25, 0.5, "torso"};
  c.record_qp_dir = "/tmp/x";
  c.controller.frame_tasks.push_back(control::FrameTaskConfig{"right_hand", 400, 20, 50});
  c.controller.posture.group_weights["head"] = 3;
  const nlohmann::json j = to_json(c);
  EXPECT_EQ(to_json(run_config_from_json(j)), j);
  const RunConfig back = run_config_from_json(j);
  EXPECT_EQ(back.controller.seed, 123456789012345ULL);
  EXPECT_EQ(j.at("controller").at("servo").at("reference_sampling"), "held");
  EXPECT_EQ(back.controller.servo.reference_sampling, model::ServoReference::Sampling::Held);
  ASSERT_TRUE(back.push.has_value());
  EXPECT_TRUE(back.push->force_world_N.isApprox(Eigen::Vector3d(1, 2, 3)));
  ASSERT_EQ(back.controller.frame_tasks.size(), 1u);
  EXPECT_EQ(back.controller.frame_tasks[0].frame, "right_hand");
  EXPECT_EQ(back.controller.frame_tasks[0].orientation_weight, 50);
  EXPECT_EQ(back.controller.posture.group_weights, (std::map<std::string, double>{{"left_arm", 1}, {"head", 3}}));
  EXPECT_EQ(j.at("controller").at("com").at("weight_xy"), 1000);  // one object per task

  // Absent keys keep their defaults.
  const RunConfig partial = run_config_from_json(nlohmann::json::parse(R"({"controller": {"hand": {"gain": 4000}}})"));
  EXPECT_EQ(partial.controller.hand.gain, 4000);
  EXPECT_EQ(partial.controller.control_frequency_hz, 200);
  EXPECT_EQ(partial.duration_s, 8.0);
  EXPECT_EQ(partial.controller.servo.reference_sampling, model::ServoReference::Sampling::ServoRate);
  EXPECT_FALSE(partial.push.has_value());
}

void expect_error(const char* text, const std::string& must_contain) {
  try {
    run_config_from_json(nlohmann::json::parse(text));
    ADD_FAILURE() << "no error for " << text;
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(must_contain), std::string::npos) << e.what();
  }
}

TEST(RunConfigJson, ErrorsNameTheKey) {
  expect_error(R"({"durations_s": 3})", "durations_s: ");
  expect_error(R"({"controller": {"hand_gian": 3}})", "controller.hand_gian: ");
  expect_error(R"({"controller": {"qp": {"max_iter": 3}}})", "controller.qp.max_iter: ");
  expect_error(R"({"controller": {"hand": {"gain": "high"}}})", "controller.hand.gain: ");
  expect_error(R"({"controller": {"update_ratio": 2.5}})", "controller.update_ratio: ");
  expect_error(R"({"controller": {"seed": -1}})", "controller.seed: ");
  expect_error(R"({"controller": {"servo": {"reference_sampling": "zoh"}}})", "controller.servo.reference_sampling: ");
  expect_error(R"({"controller": {"posture": {"group_weights": {"left_arm": "x"}}}})",
               "controller.posture.group_weights.left_arm: ");
  expect_error(R"({"controller": {"frame_tasks": {"frame": "right_hand"}}})", "controller.frame_tasks: ");
  expect_error(R"({"controller": {"frame_tasks": [{"frame": "right_hand", "gian": 1}]}})", "controller.frame_tasks[0].gian: ");
  expect_error(R"({"push": {"force_world_N": [1, 2]}})", "push.force_world_N: ");
  expect_error(R"({"push": {"force": 1}})", "push.force: ");
  expect_error(R"({"square": 3})", "square: ");
  expect_error(R"([1, 2])", "object");
}

void expect_invalid(const RunConfig& c, const std::string& must_contain) {
  try {
    validate(c);
    ADD_FAILURE() << "no error, expected one about " << must_contain;
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(must_contain), std::string::npos) << e.what();
  }
  EXPECT_THROW(run_simulation(c), std::invalid_argument);
}

TEST(RunConfig, ValidationRejectsBadValues) {
  EXPECT_NO_THROW(validate(RunConfig{}));
  RunConfig c;
  c.controller.control_frequency_hz = 0;
  expect_invalid(c, "frequency");
  c = {};
  c.controller.control_frequency_hz = 2000;
  expect_invalid(c, "frequency");
  c = {};
  c.controller.hand.gain = -1;
  expect_invalid(c, "gain");
  c = {};
  c.controller.update_ratio = 0;
  expect_invalid(c, "controller.update_ratio");
  c = {};
  c.controller.noise = -1e-3;
  expect_invalid(c, "noise");
  c = {};
  c.duration_s = 0;
  expect_invalid(c, "duration");
  c = {};
  c.square.side_m = -0.1;
  expect_invalid(c, "side");
  c = {};
  c.push = sim::Push{Eigen::Vector3d(1, 0, 0), 0, -1, ""};
  expect_invalid(c, "push.duration_s");
}

TEST(RunConfig, ValidationListsEveryProblem) {
  RunConfig c;
  c.controller.hand.gain = -1;
  c.controller.com.weight_z = -2;
  c.duration_s = -1;
  c.square.lap_s = 0;
  try {
    validate(c);
    ADD_FAILURE() << "no error";
  } catch (const std::invalid_argument& e) {
    for (const char* field : {"controller.hand.gain", "controller.com.weight_z", "duration_s", "square.lap_s"})
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << field << " in: " << e.what();
  }
  // The controller owns its ranges, which include k = 0.
  c = {};
  c.controller.hand.gain = 0;
  EXPECT_NO_THROW(validate(c));
}

TEST(RunConfig, PhysicsStepsMakeControlPeriodsExact) {
  EXPECT_EQ(physics_steps_per_period(200, 1e-3), 5);
  EXPECT_EQ(physics_steps_per_period(150, 1e-3), 7);
  EXPECT_EQ(physics_steps_per_period(25, 1e-3), 40);
  EXPECT_EQ(physics_steps_per_period(1000, 1e-3), 1);
  EXPECT_EQ(physics_steps_per_period(999, 1e-3), 1);
}

TEST(RunSummaryJson, LayoutAndRoundTrip) {
  RunSummary s;
  s.fell = true;
  s.fall_time_s = 2.345;
  s.duration_s = 2.35;
  s.control_frequency_hz = 200;
  s.hand_gain = 18000;
  s.update_ratio = 22;
  s.noise = 1e-3;
  s.seed = 42;
  s.hand_position_m = {1.25e-4, 9.5e-4};
  s.hand_orientation_rad = {2e-4, 3e-4};
  s.com_m = {1e-3, 2e-3};
  s.posture_m = {std::nan(""), std::nan("")};
  s.qp_solve_ms_per_s = 12.5;
  s.controller_ms_per_s = 30.25;
  s.qp_iterations_mean = 11.75;
  s.qp_failures = 3;
  s.control_periods = 470;
  const nlohmann::json j = to_json(s);
  // The README's layout.
  for (const char* key : {"fell", "duration_s", "control_frequency_hz", "hand_gain", "update_ratio", "noise", "errors",
                          "meets_accuracy", "effort", "qp_failures"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_EQ(j["errors"]["hand_position_m"]["max"].get<double>(), 9.5e-4);
  EXPECT_EQ(j["effort"]["qp_solve_ms_per_s"].get<double>(), 12.5);
  const RunSummary b = summary_from_json(nlohmann::json::parse(j.dump()));
  EXPECT_EQ(b.fell, true);
  EXPECT_EQ(b.fall_time_s, 2.345);
  EXPECT_EQ(b.seed, 42u);
  EXPECT_EQ(b.update_ratio, 22);
  EXPECT_EQ(b.hand_position_m.mean, 1.25e-4);
  EXPECT_TRUE(std::isnan(b.posture_m.max));  // NaN is written as null and read back as NaN
  EXPECT_EQ(b.qp_iterations_mean, 11.75);
  EXPECT_EQ(b.control_periods, 470);
  // One active-set summary: "active_set" (the walk's statistics and the push study's counts, folded),
  // no "constraints"; a summary from before the fold keeps its counts under "constraints".
  EXPECT_FALSE(j.contains("constraints"));
  for (const char* key : {"periods_with_inequality", "inequality_share", "inequalities_max", "changes_max"})
    EXPECT_TRUE(j.at("active_set").contains(key)) << key;
  {
    RunSummary c = s;
    c.active_set.periods_with_inequality = 7;
    c.active_set.inequalities_max = 5;
    c.active_set.changes_max = 31;
    const RunSummary back = summary_from_json(nlohmann::json::parse(to_json(c).dump()));
    EXPECT_EQ(back.active_set.periods_with_inequality, 7);
    EXPECT_EQ(back.active_set.inequalities_max, 5);
    EXPECT_EQ(back.active_set.changes_max, 31);
    nlohmann::json old = to_json(c);
    old["active_set"].erase("periods_with_inequality");
    old["active_set"].erase("changes_max");
    old["constraints"] = {{"qp_active_inequality_periods", 9}, {"active_inequalities_max", 6}, {"qp_iterations_max", 40}};
    const RunSummary o = summary_from_json(old);
    EXPECT_EQ(o.active_set.periods_with_inequality, 9);
    EXPECT_EQ(o.active_set.inequalities_max, 6);
    EXPECT_EQ(o.active_set.changes_max, 40);
    old.erase("constraints");
    EXPECT_EQ(summary_from_json(old).active_set.periods_with_inequality, -1);  // not recorded
  }
  nlohmann::json missing = j;
  missing["errors"].erase("com_m");
  try {
    summary_from_json(missing);
    ADD_FAILURE();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("errors.com_m"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace frugal::experiment

// The walk in the closed loop: a short plan (two steps) walked at the reference setting must land
// every step, stop on both feet and meet the walking thresholds, with its files agreeing with the
// summary; at r = 4 the contact switches change vectors only (G and C refreshed on every 4th
// period exactly) and the walk still meets them; a refresh forced at each switch adds those
// refreshes; the walk's configuration round-trips and bad values are rejected by their field.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <map>
#include <sstream>

#include "experiment/io.hpp"
#include "experiment/run.hpp"

namespace frugal::experiment {
namespace {

namespace fs = std::filesystem;

// Two steps with short double supports: the smallest walk that has a step with each foot, the
// start and the stop (3 s of simulated time; the suite runs under ASan too).
RunConfig short_walk() {
  RunConfig c = default_run_config(Scenario::walk);
  c.walk.plan.steps = 2;
  c.walk.plan.initial_double_support_s = 0.6;
  c.walk.plan.final_double_support_s = 0.6;
  c.walk.settle_s = 0.4;
  return c;
}

const Measure& measure(const RunSummary& s, const std::string& key) {
  for (const Measure& m : s.measures)
    if (m.key == key) return m;
  throw std::runtime_error("no measure " + key);
}

void print(const char* name, const RunSummary& s) {
  std::printf("[%s] fell %d, steps %d/%d, stopped %d, failures %d, inequality share %.3f\n", name, s.fell,
              s.walk ? s.walk->steps_completed : -1, s.walk ? s.walk->steps_planned : -1,
              s.walk ? s.walk->stopped_on_both_feet : 0, s.qp_failures, s.active_set.inequality_share);
  for (const Measure& m : s.measures)
    std::printf("  %-22s mean %.3e  %s %.3e  (threshold %g)\n", m.key.c_str(), m.stat.mean, m.lower_bound ? "min" : "max",
                m.lower_bound ? m.stat.min : m.stat.max, m.threshold);
}

void expect_walks(const RunSummary& s) {
  EXPECT_FALSE(s.fell);
  EXPECT_EQ(s.qp_failures, 0);
  ASSERT_TRUE(s.walk.has_value());
  EXPECT_EQ(s.walk->steps_planned, 2);
  EXPECT_EQ(s.walk->steps_completed, 2);
  EXPECT_TRUE(s.walk->stopped_on_both_feet);
  EXPECT_EQ(s.walk->scuff_periods, 0);
  ASSERT_EQ(s.measures.size(), 6u);
  for (const Measure& m : s.measures) EXPECT_TRUE(m.met()) << m.key;
  EXPECT_LT(measure(s, "com_m").stat.max, kWalkComThreshold_m);
  EXPECT_LT(measure(s, "swing_position_m").stat.max, kWalkSwingPositionThreshold_m);
  EXPECT_LT(measure(s, "swing_orientation_rad").stat.max, kWalkSwingOrientationThreshold_rad);
  EXPECT_LT(measure(s, "landing_m").stat.max, kWalkLandingThreshold_m);
  EXPECT_LT(measure(s, "slip_m").stat.max, kWalkSlipThreshold_m);
  EXPECT_GT(measure(s, "zmp_margin_m").stat.min, kWalkZmpMarginThreshold_m);
  EXPECT_TRUE(s.meets_accuracy);
}

std::map<std::string, std::vector<double>> read_csv(const std::string& path) {
  std::istringstream in(read_file(path));
  std::string line;
  std::getline(in, line);
  std::vector<std::string> names;
  for (std::stringstream ss(line); std::getline(ss, line, ',');) names.push_back(line);
  std::map<std::string, std::vector<double>> cols;
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    for (const std::string& n : names) {
      std::string cell;
      std::getline(ss, cell, ',');
      cols[n].push_back(n == "qp_status" ? 0.0 : std::stod(cell));  // "nan" reads as NaN
    }
  }
  return cols;
}

TEST(WalkClosedLoop, TwoStepsAtTheReferenceSettingMeetTheWalkingThresholds) {
  const std::string dir = (fs::temp_directory_path() / ("frugal_test_walk_" + std::to_string(::getpid()))).string();
  fs::remove_all(dir);
  const RunConfig c = short_walk();
  RunTrace trace;
  const RunSummary s = run_simulation(c, dir, &trace);
  print("walk, r = 1", s);
  const int periods = static_cast<int>(std::lround(run_duration_s(c) * 200));
  EXPECT_EQ(periods, 600);
  EXPECT_EQ(s.control_periods, periods);
  expect_walks(s);
  // The walk has QPs where an inequality binds (the square has none): the share is a fraction.
  EXPECT_GT(s.active_set.inequality_share, 0);
  EXPECT_LT(s.active_set.inequality_share, 1);

  // The robot went forward: each foot moved by its steps, and each foot was lifted (its contact
  // inactive, its sole well above the floor at the swing's apex).
  ASSERT_EQ(trace.walk.size(), static_cast<std::size_t>(periods));
  const WalkSample& first = trace.walk.front();
  const WalkSample& last = trace.walk.back();
  EXPECT_GT(last.com_m.x() - first.com_m.x(), 0.15);
  double apex[2] = {0, 0};
  int lifted[2] = {0, 0};
  for (const WalkSample& w : trace.walk) {
    if (!w.left_active) ++lifted[0], apex[0] = std::max(apex[0], w.left_foot_m.z() - first.left_foot_m.z());
    if (!w.right_active) ++lifted[1], apex[1] = std::max(apex[1], w.right_foot_m.z() - first.right_foot_m.z());
  }
  for (int k = 0; k < 2; ++k) {
    EXPECT_GT(lifted[k], 100) << k;  // 0.6 s of single support at 200 Hz
    EXPECT_NEAR(apex[k], c.walk.swing_height_m, 0.01) << k;
  }

  // summary.json is the returned summary; the CSV's columns give its statistics.
  const nlohmann::json j = nlohmann::json::parse(read_file(dir + "/summary.json"));
  EXPECT_EQ(j.at("scenario"), "walk");
  EXPECT_EQ(j.at("walk").at("steps_completed"), 2);
  EXPECT_EQ(j.at("errors").at("zmp_margin_m").at("min").get<double>(), measure(s, "zmp_margin_m").stat.min);
  EXPECT_EQ(j.at("thresholds").at("slip_m").get<double>(), kWalkSlipThreshold_m);
  EXPECT_EQ(to_json(summary_from_json(j)).dump(), to_json(s).dump());  // dump: NaN fields compare as null
  EXPECT_EQ(to_json(run_config_from_json(j.at("config"))), to_json(c));
  const auto cols = read_csv(dir + "/trajectory.csv");
  ASSERT_EQ(cols.at("t_s").size(), static_cast<std::size_t>(periods));
  double com_max = 0, zmp_min = INFINITY;
  for (double x : cols.at("e_com_m")) com_max = std::max(com_max, x);
  for (double x : cols.at("zmp_margin_m"))
    if (!std::isnan(x)) zmp_min = std::min(zmp_min, x);
  EXPECT_EQ(com_max, measure(s, "com_m").stat.max);
  EXPECT_EQ(zmp_min, measure(s, "zmp_margin_m").stat.min);
  fs::remove_all(dir);
}

int refreshes(const RunTrace& t) {
  int n = 0;
  for (const WalkSample& w : t.walk) n += w.refactorized ? 1 : 0;
  return n;
}

// Contact switches as vectors only: frozen G and C survive them (the refresh schedule is the
// update ratio's alone) and the walk still meets its thresholds; forcing a refresh at each switch
// adds one per switch that falls between scheduled refreshes.
TEST(WalkClosedLoop, ContactSwitchesChangeVectorsOnlyAtUpdateRatio4) {
  RunConfig c = short_walk();
  c.controller.update_ratio = 4;
  RunTrace vectors;
  const RunSummary s = run_simulation(c, "", &vectors);
  print("walk, r = 4, vectors only", s);
  expect_walks(s);
  EXPECT_EQ(refreshes(vectors), (s.control_periods + 3) / 4);

  c.walk.refresh_at_switch = true;
  RunTrace forced;
  const RunSummary f = run_simulation(c, "", &forced);
  print("walk, r = 4, refresh at switch", f);
  EXPECT_FALSE(f.fell);
  int switches = 0, off_schedule = 0;
  for (std::size_t k = 1; k < forced.walk.size(); ++k) {
    const WalkSample &a = forced.walk[k - 1], &b = forced.walk[k];
    if (a.left_active != b.left_active || a.right_active != b.right_active) {
      ++switches;
      EXPECT_TRUE(b.refactorized) << "switch at t = " << b.t_s;
      off_schedule += k % 4 != 0 ? 1 : 0;
    }
  }
  EXPECT_EQ(switches, 4);  // two lift-offs, two touch-downs
  EXPECT_EQ(refreshes(forced), (f.control_periods + 3) / 4 + off_schedule);
}

TEST(WalkConfig, RoundTripDefaultsAndErrors) {
  RunConfig c = default_run_config(Scenario::walk);
  EXPECT_EQ(c.duration_s, 0);
  EXPECT_NO_THROW(validate(c));
  EXPECT_NEAR(run_duration_s(c), 1.0 + 8 * 0.8 - 0.2 + 1.0 + 1.0, 1e-12);
  c.walk.plan.steps = 3;
  c.walk.plan.first_swing = control::walking::Foot::left;
  c.walk.swing_height_m = 0.07;
  c.walk.refresh_at_switch = true;
  c.walk.preview.horizon_s = 1.2;
  const nlohmann::json j = to_json(c);
  EXPECT_EQ(j.at("scenario"), "walk");
  EXPECT_EQ(j.at("walk").at("first_swing_foot"), "left");
  EXPECT_EQ(to_json(run_config_from_json(j)), j);

  // The scenario's defaults first, then the file's keys: a walk file needs only what differs.
  const RunConfig partial = run_config_from_json(nlohmann::json::parse(R"({"scenario": "walk", "walk": {"steps": 4}})"));
  EXPECT_EQ(partial.scenario, Scenario::walk);
  EXPECT_EQ(partial.walk.plan.steps, 4);
  EXPECT_EQ(partial.controller.frame_tasks.size(), walk_controller_config().frame_tasks.size());
  EXPECT_EQ(partial.controller.hand.position_weight, 0);

  for (const auto& [text, key] : std::vector<std::pair<const char*, const char*>>{
           {R"({"scenario": "run"})", "scenario: "},
           {R"({"scenario": "walk", "walk": {"first_swing_foot": "middle"}})", "walk.first_swing_foot: "},
           {R"({"scenario": "walk", "walk": {"step": 3}})", "walk.step: "},
           {R"({"scenario": "walk", "walk": {"preview": {"horizon": 1}}})", "walk.preview.horizon: "}}) {
    try {
      run_config_from_json(nlohmann::json::parse(text));
      ADD_FAILURE() << "no error for " << text;
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
    }
  }

  // Ranges, each problem by its field.
  RunConfig bad = default_run_config(Scenario::walk);
  bad.walk.plan.steps = 0;
  bad.walk.swing_height_m = 0.5;
  bad.walk.settle_s = -1;
  bad.walk.plan.double_support_s = 0.75;
  bad.walk.preview.jerk_weight = 0;
  bad.duration_s = -1;
  bad.controller.frame_tasks.pop_back();  // the torso's: fine
  bad.controller.frame_tasks.erase(bad.controller.frame_tasks.begin());  // the left foot's: not
  try {
    validate(bad);
    ADD_FAILURE() << "no error";
  } catch (const std::invalid_argument& e) {
    for (const char* field : {"walk.steps", "walk.swing_height_m", "walk.settle_s", "walk.double_support_s",
                              "walk.preview.jerk_weight", "duration_s", "left_foot"})
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << field << " in: " << e.what();
  }
}

}  // namespace
}  // namespace frugal::experiment

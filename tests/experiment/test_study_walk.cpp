// The studies on the walk (study_scenario.hpp): the walk's own measures and thresholds through the same
// machinery, on the fake loop (plumbing, files, report) and on the real closed loop (a quick ratio study).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "experiment/io.hpp"
#include "experiment/study.hpp"
#include "experiment/study_push.hpp"
#include "experiment/study_scenario.hpp"
#include "experiment/study_fake.hpp"

namespace fs = std::filesystem;
using nlohmann::json;
using namespace frugal::experiment;

namespace {

std::string fresh_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("frugal_test_study_walk_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  return d.string();
}

StudyOptions walk_options(const std::string& dir) {
  StudyOptions o;
  o.out_dir = dir;
  o.jobs = 2;
  o.quick = true;
  o.progress = false;
  return scenario_options(o, Scenario::walk);
}

}  // namespace

TEST(StudyScenario, TheWalkHasItsOwnMeasuresTrackedTaskAndGain) {
  const StudyScenario& w = study_scenario(Scenario::walk);
  EXPECT_EQ(w.measures.size(), 6u);
  EXPECT_STREQ(w.measures[w.tracked_position].name, "swing_position_m");
  EXPECT_STREQ(w.measures[w.tracked_orientation].name, "swing_orientation_rad");
  EXPECT_TRUE(w.measures.back().lower_bound);  // the ZMP margin
  EXPECT_EQ(w.measures.back().stem(), "zmp_margin");
  EXPECT_EQ(w.measures.back().unit(), "m");
  // The foot gain at 200 Hz; capped by the square's Table III gain where that is lower (25 Hz: 280).
  EXPECT_DOUBLE_EQ(w.gain_center(200), w.standard_gain);
  EXPECT_DOUBLE_EQ(w.gain_center(25), 280);
  EXPECT_DOUBLE_EQ(study_scenario(Scenario::square).gain_center(50), 1150);
  EXPECT_THROW(parse_scenario("run"), std::invalid_argument);

  frugal::control::ControllerConfig c = walk_controller_config();
  set_tracked_gain(Scenario::walk, c, 123);
  EXPECT_DOUBLE_EQ(tracked_gain(Scenario::walk, c), 123);
  EXPECT_DOUBLE_EQ(c.frame_tasks[static_cast<std::size_t>(foot_task_index(c, frugal::control::walking::Foot::right) - 1)].gain, 123);
  EXPECT_DOUBLE_EQ(c.hand.gain, frugal::control::ControllerConfig{}.hand.gain);  // the square's hand untouched

  // A margin is met from above, an error from below; NaN never.
  RunSummary s;
  s.scenario = Scenario::walk;
  s.measures = {{"zmp_margin_m", {0.03, 0.05, 0.02}, 0.01, true}, {"swing_position_m", {1e-3, 2e-3, 0}, 0.01, false}};
  EXPECT_DOUBLE_EQ(worst_of(s, w.measures.back()), 0.02);
  EXPECT_TRUE(meets(0.02, w.measures.back()));
  EXPECT_FALSE(meets(0.005, w.measures.back()));
  EXPECT_DOUBLE_EQ(ratio_point(s).position_max_m, 2e-3);
  EXPECT_TRUE(std::isnan(ratio_point(s).orientation_max_rad));  // absent from this summary
  EXPECT_FALSE(meets(std::nan(""), w.measures[1]));
}

TEST(StudyScenario, WalkOptionsRunTheWalkForItsPlanAndWriteUnderWalk) {
  const StudyOptions o = walk_options("/tmp/x");
  EXPECT_EQ(o.base.scenario, Scenario::walk);
  EXPECT_EQ(o.base.walk.plan.steps, kQuickWalkSteps);
  EXPECT_DOUBLE_EQ(o.duration_s, walk_duration_s(o.base.walk));
  const RunConfig c = detail::make_config(o, 100, 500, 3, true, 0, 0);
  EXPECT_EQ(c.scenario, Scenario::walk);
  EXPECT_DOUBLE_EQ(tracked_gain(Scenario::walk, c.controller), 500);
  EXPECT_EQ(detail::study_dir(o, "ratio"), "/tmp/x/walk/ratio");
  EXPECT_EQ(describe(c), "100 Hz, k = 500, r = 3, warm start");
}

// The real loop: the quick ratio study of the walk (r = 1, 2, 4 on a 2-step walk); its runs carry the
// walk's measures, the reference meets the walking thresholds, and the rule uses the swing foot.
TEST(StudyScenario, QuickRatioStudyOfTheWalkOnTheClosedLoop) {
  const std::string dir = fresh_dir("ratio");
  const StudyOptions o = walk_options(dir);
  const json s = to_json(run_ratio_study(o));
  EXPECT_EQ(s.at("scenario"), "walk");
  EXPECT_EQ(s.at("tracked_task"), "swing foot");
  EXPECT_EQ(s.at("ratios"), json::array({1, 2, 4}));
  const json& r1 = s.at("at_r1");
  EXPECT_TRUE(r1.at("meets_accuracy").get<bool>()) << r1.dump(1);
  EXPECT_EQ(r1.at("scenario"), "walk");
  for (const char* key : {"com_m", "swing_position_m", "swing_orientation_rad", "landing_m", "slip_m"})
    EXPECT_LT(r1.at("errors").at(key).at("max").get<double>(), 0.02) << key;
  EXPECT_GT(r1.at("errors").at("zmp_margin_m").at("min").get<double>(), kWalkZmpMarginThreshold_m);
  EXPECT_GE(s.at("r").get<int>(), 1);
  EXPECT_NEAR(s.at("limit_position_m").get<double>(),
              1.05 * r1.at("errors").at("swing_position_m").at("max").get<double>(), 1e-12);
  for (const char* f : {"walk/ratio/ratio.csv", "walk/ratio/ratio.png", "walk/ratio/summary.json"})
    EXPECT_TRUE(fs::is_regular_file(fs::path(dir) / f)) << f;
  const std::string csv = read_file(dir + "/walk/ratio/ratio.csv");
  EXPECT_NE(csv.find("zmp_margin_min_m"), std::string::npos);
  EXPECT_NE(csv.find("swing_position_max_m"), std::string::npos);
  fs::remove_all(dir);
}

TEST(PushWalk, MidStepStartAndSurvivalRule) {
  WalkConfig w;  // 8 steps of 0.8 s, 0.2 s double support, 1 s before: step 4 lifts off at 3.4 s
  EXPECT_DOUBLE_EQ(walk_push_start_s(w, 0.2), 3.4 + 0.3 - 0.1);
  RunSummary s;
  s.scenario = Scenario::walk;
  s.walk = WalkOutcome{8, 8, true, 0.0, 0};
  EXPECT_TRUE(walk_survived(s));
  EXPECT_TRUE(push_survived(s, 3.0));  // the walk's rule, whatever its final CoM
  s.walk->steps_completed = 7;
  EXPECT_FALSE(push_survived(s, 3.0));
  s.walk->steps_completed = 8;
  s.walk->stopped_on_both_feet = false;
  EXPECT_FALSE(walk_survived(s));
  s.walk->stopped_on_both_feet = true;
  s.fell = true;
  EXPECT_FALSE(walk_survived(s));
}

// The mid-step push search on the fake loop: a walk's reference only (its cheapest configuration is the
// tuner's), the bound from the stance sole at the push's start (the real unpushed walk up to then: the
// right foot swings first, so the left foot carries the robot), limits found within the resolution.
TEST(PushWalk, MidStepSearchOnTheFakeLoop) {
  const std::string dir = fresh_dir("push");
  frugal::testing::FakeLoop fake;
  StudyOptions o = frugal::testing::quick_options(dir, fake);
  o = scenario_options(o, Scenario::walk);
  o.push = PushStudyOptions::quick_defaults();
  o.push.scenario = "walk";
  o.push.start_s = walk_push_start_s(o.base.walk, o.push.duration_s);
  o.push.directions = {"+x", "+y"};
  const PushResult r = run_push_study(o);
  ASSERT_EQ(r.cases.size(), 1u);
  EXPECT_EQ(r.cheapest_source, "none");
  const PushCase& ref = r.cases[0];
  ASSERT_TRUE(ref.searched());
  EXPECT_EQ(ref.config.scenario, Scenario::walk);
  EXPECT_EQ(r.geometry.contact_points_m.size(), 4u);  // single support
  for (const auto& p : r.geometry.contact_points_m) EXPECT_GT(p.y(), 0) << "the left (stance) sole";
  EXPECT_GT(r.bounds[0].edge_distance_m, 0);
  // The fake's limits: 20 N s forward, 30 N s sideways (at 200 Hz).
  for (std::size_t d = 0; d < 2; ++d) {
    const double truth = d == 0 ? 20 : 30;
    EXPECT_LE(ref.limits[d].limit_impulse_Ns(), truth * 1.0001) << d;
    EXPECT_GE(ref.limits[d].limit_impulse_Ns(), truth * (1 - o.push.resolution) / (1 + o.push.resolution)) << d;
    for (const RunRecord& run : ref.limits[d].runs) {
      EXPECT_EQ(run.config.scenario, Scenario::walk);
      EXPECT_DOUBLE_EQ(run.config.push->start_s, o.push.start_s);
      EXPECT_DOUBLE_EQ(run.config.duration_s, 0);  // the whole walk
    }
  }
  for (const char* f : {"walk/push/summary.json", "walk/push/limits.png", "walk/push/trials.csv"})
    EXPECT_TRUE(fs::is_regular_file(fs::path(dir) / f)) << f;
  // The scenarios of the pushes and of the study must agree.
  o.push.scenario = "square";
  EXPECT_THROW(measure_push(o, {{"reference", detail::reference_config(o)}}), std::invalid_argument);
  fs::remove_all(dir);
}

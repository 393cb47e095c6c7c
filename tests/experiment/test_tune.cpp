// The tuner on fake loops with known surfaces (it must find the known cheapest within a grid step,
// report a non-monotone lever, an infeasible reference and a finalist that fails its re-measurement),
// the budget file's validation, and the files it writes.
#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>

#include "experiment/io.hpp"
#include "experiment/table.hpp"
#include "experiment/study_fake.hpp"
#include "experiment/tune.hpp"

namespace fs = std::filesystem;
using nlohmann::json;
using namespace frugal::experiment;

namespace {

std::string fresh_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("frugal_test_tune_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  return d.string();
}

// A known surface: the hand error grows as u = max(50 / f, 10 r / f) (met for u ≤ 1 at the grid's
// values), a feasibility tolerance above 1e-6 or an iteration cap below 100 fails (a failed QP); the
// effort falls with f, with r, with warm start and with the tolerance, not with the cap. The cheapest
// point meeting Table I is therefore f = 50 Hz, r = 5, warm start, tolerance 1e-6, cap unchanged.
RunSummary surface(const RunConfig& c) {
  const auto& k = c.controller;
  RunSummary s;
  s.duration_s = c.duration_s;
  s.control_frequency_hz = k.control_frequency_hz;
  s.update_ratio = k.update_ratio;
  const double f = k.control_frequency_hz, r = k.update_ratio;
  const double u = std::max(50 / f, 10 * r / f);
  s.hand_position_m = {0.5e-3 * u, 0.95e-3 * u};
  s.hand_orientation_rad = {1e-4, 2e-4};
  s.com_m = {1e-3, 2e-3};
  s.posture_m = {1e-3, 5e-3};
  s.qp_failures = (k.qp.feasibility_tol > 1.01e-6 || k.qp.max_iterations < 100) ? 3 : 0;
  s.qp_solve_ms_per_s = f * 0.02 * (k.warm_start ? 0.5 : 1.0) * (k.qp.feasibility_tol >= 1e-6 ? 0.5 : 1.0) + f / r * 0.3;
  s.controller_ms_per_s = s.qp_solve_ms_per_s + f * 0.05;
  s.meets_accuracy = s.qp_failures == 0 && s.hand_position_m.max < kHandPositionThreshold_m;
  return s;
}

StudyOptions fake_options(const std::string& dir, RunFunction run) {
  StudyOptions o;
  o.out_dir = dir;
  o.jobs = 2;
  o.duration_s = 1;
  o.progress = false;
  o.render_snapshot = false;
  o.run = std::move(run);
  return o;
}

double lever_value(const json& point, const char* name) { return point.at("levers").at(name).get<double>(); }

}  // namespace

TEST(Tune, FindsTheKnownCheapestOfAMonotoneSurface) {
  const std::string dir = fresh_dir("monotone");
  std::atomic<int> calls{0};
  StudyOptions o = fake_options(dir, [&](const RunConfig& c, const std::string&) {
    ++calls;
    return surface(c);
  });
  const TuneResult r = run_tune(tune_options(o, default_budget(Scenario::square)));
  ASSERT_TRUE(r.feasible());
  ASSERT_NE(r.cheapest(), nullptr);
  const auto& k = r.cheapest()->config.controller;
  EXPECT_DOUBLE_EQ(k.control_frequency_hz, 50);
  EXPECT_DOUBLE_EQ(k.hand.gain, 1130);  // k ∝ f²: 18000 / 16, to 3 significant digits
  EXPECT_EQ(k.update_ratio, 5);
  EXPECT_TRUE(k.warm_start);
  EXPECT_DOUBLE_EQ(k.qp.feasibility_tol, 1e-6);
  EXPECT_EQ(k.qp.max_iterations, 1000);  // a lower cap meets nothing cheaper here
  // The descent's path: one move per lever that paid.
  std::vector<std::string> moved;
  for (const auto& s : r.path) moved.push_back(s.lever);
  // (model_terms at_refresh costs nothing in accuracy, the same QPs: it is always taken)
  EXPECT_EQ(moved, (std::vector<std::string>{"control_frequency_hz", "update_ratio", "warm_start", "feasibility_tol",
                                             "model_terms"}));
  EXPECT_EQ(k.model_terms, frugal::control::ModelTerms::AtRefresh);
  // Not a grid: the full grid is 35 × 40 × 2 × 7 × 5 × 4 points.
  EXPECT_LT(r.points.size(), 400u);
  // Re-measured: the reference and each finalist 5 times, sequentially.
  EXPECT_EQ(r.headline.repetitions, 5);
  EXPECT_EQ(r.headline.reference.repetitions.size(), 5u);
  EXPECT_NEAR(r.headline.controller_effort_reduction(), (200 * 0.07 + 200 * 0.3) / (50 * 0.05 + 50 * 0.005 + 10 * 0.3), 1e-9);
  EXPECT_NEAR(r.headline.controller_ratio().min, r.headline.controller_ratio().max, 1e-9);  // a deterministic fake
  // The hand position binds, 5 % inside its threshold.
  const TimedConfig& c = *r.cheapest();
  EXPECT_EQ(r.budget.thresholds[static_cast<std::size_t>(c.judgement.binding)].measure, "hand_position_m");
  EXPECT_NEAR(c.judgement.worst_margin, 0.05, 1e-9);

  // The files: tuned.json reads back as the same configuration; summary and candidates agree.
  const RunConfig tuned = read_run_config(dir + "/tuned.json");
  EXPECT_EQ(to_json(tuned), to_json(r.cheapest()->config));
  const json s = json::parse(read_file(dir + "/summary.json"));
  EXPECT_EQ(s.at("budget").at("thresholds").size(), 4u);
  EXPECT_EQ(s.at("cheapest").at("binding"), "hand_position_m");
  EXPECT_TRUE(s.at("headline").at("controller_ratio").at("median").is_number());
  EXPECT_DOUBLE_EQ(lever_value(s.at("search_best"), "update_ratio"), 5);
  EXPECT_EQ(read_csv(dir + "/candidates.csv").size(), r.points.size());
  EXPECT_TRUE(fs::is_regular_file(dir + "/pareto.png"));
  EXPECT_TRUE(fs::is_regular_file(dir + "/headline/headline.csv"));
  // A second tune reads the screening runs from DIR/runs: only the re-measurement runs again.
  const int before = calls.load();
  run_tune(tune_options(o, default_budget(Scenario::square)));
  EXPECT_EQ(calls.load() - before, 5 * static_cast<int>(1 + r.finalists.size()));
  fs::remove_all(dir);
}

TEST(Tune, QuickIsShorterOnTheSamePath) {
  const std::string dir = fresh_dir("quick");
  StudyOptions o = fake_options(dir, [](const RunConfig& c, const std::string&) { return surface(c); });
  o.quick = true;
  o.timing_repetitions = 2;
  const TuneResult r = tune(tune_options(o, default_budget(Scenario::square)));
  ASSERT_NE(r.cheapest(), nullptr);
  // The coarse grid's frequencies are 200·2^(−i/2): 50 Hz is on it; r stops at 8 with --quick.
  EXPECT_DOUBLE_EQ(r.cheapest()->config.controller.control_frequency_hz, 50);
  EXPECT_EQ(r.cheapest()->config.controller.update_ratio, 5);
  EXPECT_LT(r.points.size(), 40u);
  fs::remove_all(dir);
}

TEST(Tune, ReportsANonMonotoneLever) {
  const std::string dir = fresh_dir("nonmonotone");
  // Met for r ≤ 10 and again for r ≥ 30: the search keeps the part met from the reference and says so.
  StudyOptions o = fake_options(dir, [](const RunConfig& c, const std::string&) {
    RunSummary s = surface(RunConfig{});
    const int r = c.controller.update_ratio;
    s.hand_position_m.max = (r <= 10 || r >= 30) ? 5e-4 : 2e-3;
    s.controller_ms_per_s = 10.0 + 100.0 / r;
    return s;
  });
  TuneOptions t = tune_options(o, default_budget(Scenario::square));
  std::vector<double> ratios;
  for (int i = 1; i <= 40; ++i) ratios.push_back(i);
  t.levers = {field_lever("update_ratio", "controller.update_ratio", ratios)};
  t.write_figure = false;
  const TuneResult r = tune(t);
  ASSERT_NE(r.cheapest(), nullptr);
  EXPECT_EQ(r.cheapest()->config.controller.update_ratio, 10);
  bool reported = false;
  for (const auto& n : r.notes) reported = reported || n.find("non-monotone: update_ratio") != std::string::npos;
  EXPECT_TRUE(reported) << ::testing::PrintToString(r.notes);
  fs::remove_all(dir);
}

TEST(Tune, AnInfeasibleReferenceIsReportedAndWritesNoConfig) {
  const std::string dir = fresh_dir("infeasible");
  StudyOptions o = fake_options(dir, [](const RunConfig& c, const std::string&) {
    RunSummary s = surface(c);
    s.fell = true;
    s.fall_time_s = 0.4;
    return s;
  });
  const TuneResult r = run_tune(tune_options(o, default_budget(Scenario::square)));
  EXPECT_FALSE(r.feasible());
  EXPECT_EQ(r.cheapest(), nullptr);
  EXPECT_EQ(r.points.size(), 1u);
  ASSERT_FALSE(r.notes.empty());
  EXPECT_NE(r.notes[0].find("infeasible"), std::string::npos);
  EXPECT_NE(r.notes[0].find("fell at 0.40 s"), std::string::npos);
  EXPECT_FALSE(fs::exists(dir + "/tuned.json"));
  EXPECT_TRUE(json::parse(read_file(dir + "/summary.json")).at("cheapest").is_null());
  fs::remove_all(dir);
}

TEST(Tune, AFinalistFailingItsReMeasurementIsRejected) {
  const std::string dir = fresh_dir("rejected");
  // The search's cheapest point (50 Hz) falls when it runs again: the next finalist is the result.
  std::mutex m;
  std::map<double, int> runs_at;
  StudyOptions o = fake_options(dir, [&](const RunConfig& c, const std::string&) {
    RunSummary s = surface(c);
    std::lock_guard<std::mutex> lock(m);
    if (++runs_at[c.controller.control_frequency_hz * 1000 + c.controller.update_ratio] > 1 &&
        c.controller.control_frequency_hz == 50 && c.controller.update_ratio == 5 && c.controller.qp.max_iterations == 1000) {
      s.fell = true;
      s.fall_time_s = 0.7;
    }
    return s;
  });
  const TuneResult r = tune(tune_options(o, default_budget(Scenario::square)));
  ASSERT_GE(r.headline.candidates.size(), 2u);
  EXPECT_FALSE(r.headline.candidates[0].meets_accuracy());
  EXPECT_NE(r.headline.candidates[0].judgement.failure.find("fell"), std::string::npos);
  ASSERT_NE(r.cheapest(), nullptr);
  EXPECT_NE(r.cheapest()->role, "candidate 1");
  bool reported = false;
  for (const auto& n : r.notes) reported = reported || n.find("rejected in the re-measurement: candidate 1") != std::string::npos;
  EXPECT_TRUE(reported);
  fs::remove_all(dir);
}

TEST(TuneBudget, DefaultsAreTheScenariosThresholds) {
  const Budget sq = default_budget(Scenario::square);
  ASSERT_EQ(sq.thresholds.size(), 4u);
  EXPECT_EQ(sq.thresholds[0].measure, "hand_position_m");
  EXPECT_DOUBLE_EQ(sq.thresholds[0].threshold, kHandPositionThreshold_m);
  const Budget walk = default_budget(Scenario::walk);
  ASSERT_EQ(walk.thresholds.size(), 6u);
  EXPECT_EQ(walk.thresholds.back().measure, "zmp_margin_m");
  EXPECT_TRUE(walk.thresholds.back().lower_bound);
}

TEST(TuneBudget, FileOverridesDropsAndValidates) {
  const std::string dir = fresh_dir("budget");
  fs::create_directories(dir);
  const auto write = [&](const std::string& name, const std::string& text) {
    std::ofstream(dir + "/" + name) << text;
    return dir + "/" + name;
  };
  const Budget b = read_budget(write("ok.json", R"({"hand_position_m": 2e-3, "posture_m": null})"), Scenario::square);
  ASSERT_EQ(b.thresholds.size(), 3u);
  EXPECT_DOUBLE_EQ(b.thresholds[0].threshold, 2e-3);
  EXPECT_EQ(b.source, dir + "/ok.json");
  const Budget nested =
      read_budget(write("nested.json", R"({"scenario": "walk", "thresholds": {"slip_m": 1e-2}})"), Scenario::walk);
  EXPECT_DOUBLE_EQ(nested.thresholds[4].threshold, 1e-2);

  const auto error_of = [&](const std::string& name, const std::string& text, Scenario s = Scenario::square) {
    try {
      read_budget(write(name, text), s);
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const std::string unknown = error_of("unknown.json", R"({"hand_m": 1e-3})");
  EXPECT_NE(unknown.find("unknown.json: unknown measure 'hand_m' for the square"), std::string::npos) << unknown;
  EXPECT_NE(unknown.find("valid: hand_position_m, hand_orientation_rad, com_m, posture_m"), std::string::npos) << unknown;
  EXPECT_NE(error_of("walkname.json", R"({"swing_position_m": 1e-2})").find("unknown measure 'swing_position_m'"),
            std::string::npos);
  EXPECT_NE(error_of("string.json", R"({"com_m": "1cm"})").find("com_m: expected a finite number"), std::string::npos);
  EXPECT_NE(error_of("negative.json", R"({"com_m": -1})").find("must be > 0"), std::string::npos);
  EXPECT_NE(error_of("two.json", R"({"com_m": -1, "x": 1})").find("2 problems"), std::string::npos);
  EXPECT_NE(error_of("scenario.json", R"({"scenario": "walk", "thresholds": {}})").find("does not match"), std::string::npos);
  EXPECT_NE(error_of("extra.json", R"({"thresholds": {}, "margin": 1})").find("unknown key 'margin'"), std::string::npos);
  EXPECT_NE(error_of("bad.json", "{").find("not valid JSON"), std::string::npos);
  EXPECT_NE(error_of("array.json", "[1]").find("expected a JSON object"), std::string::npos);
  EXPECT_NE(error_of("empty.json", R"({"hand_position_m": null, "hand_orientation_rad": null, "com_m": null, "posture_m": null})")
                .find("at least one threshold"),
            std::string::npos);
  // A lower bound (the walk's ZMP margin) may be any finite number.
  EXPECT_DOUBLE_EQ(read_budget(write("zmp.json", R"({"zmp_margin_m": -0.01})"), Scenario::walk).thresholds[5].threshold, -0.01);
  fs::remove_all(dir);
}

TEST(TuneBudget, JudgesMarginsAndTheBindingThreshold) {
  RunSummary s;
  s.measures = {{"com_m", {0, 5e-3, 0}, 1e-2, false}, {"zmp_margin_m", {0, 0, 1.5e-2}, 1e-2, true}};
  Budget b = default_budget(Scenario::walk);
  b.thresholds = {{"com_m", 1e-2, false}, {"zmp_margin_m", 1e-2, true}};
  Judgement j = judge(b, s);
  EXPECT_TRUE(j.meets);
  EXPECT_NEAR(j.margins[0], 0.5, 1e-12);
  EXPECT_NEAR(j.margins[1], 0.5, 1e-12);
  s.measures[1].stat.min = 1.2e-2;
  j = judge(b, s);
  EXPECT_EQ(j.binding, 1);
  EXPECT_NEAR(j.worst_margin, 0.2, 1e-12);
  s.qp_failures = 2;
  EXPECT_EQ(judge(b, s).failure, "2 failed QPs");
  s.qp_failures = 0;
  s.measures[0].stat.max = std::nan("");
  j = judge(b, s);
  EXPECT_FALSE(j.meets);
  EXPECT_TRUE(std::isinf(j.worst_margin));
}

TEST(Tune, ALeverIsOneEntryOnAnyField) {
  RunConfig c;
  field_lever("max_iterations", "controller.qp.max_iterations", {1000, 50}).apply(c, 50, c);
  EXPECT_EQ(c.controller.qp.max_iterations, 50);
  field_lever("warm_start", "controller.warm_start", {0, 1}).apply(c, 1, c);
  EXPECT_TRUE(c.controller.warm_start);
  EXPECT_THROW(field_lever("nope", "controller.no_such_field", {0, 1}).apply(c, 1, c), std::invalid_argument);
}

namespace {

const Lever& lever_named(const std::vector<Lever>& levers, const std::string& name) {
  for (const Lever& l : levers)
    if (l.name == name) return l;
  throw std::runtime_error("no lever " + name);
}

}  // namespace

TEST(Tune, TheDefaultLeversIncludeTheIterationCapAndTheRefreshTrigger) {
  const RunConfig ref = default_run_config(Scenario::square);
  const std::vector<Lever> levers = default_levers(ref, false, 40);
  const Lever& cap = lever_named(levers, "iteration_cap");
  EXPECT_EQ(cap.grid.front(), 0);  // off: the reference
  EXPECT_EQ(cap.grid.back(), 1);
  EXPECT_TRUE(cap.guarded);
  EXPECT_FALSE(cap.sure_gain);
  RunConfig c = ref;
  cap.apply(c, 4, ref);
  EXPECT_EQ(c.controller.iteration_cap, 4);
  const Lever& trigger = lever_named(levers, "refresh_threshold");
  EXPECT_EQ(trigger.grid.front(), 0);  // the fixed ratio
  EXPECT_TRUE(trigger.cost_neutral);
  c = ref;
  trigger.apply(c, 0.1, ref);
  EXPECT_EQ(c.controller.refresh_trigger, frugal::control::RefreshTrigger::State);
  EXPECT_DOUBLE_EQ(c.controller.refresh_threshold, 0.1);
  trigger.apply(c, 0, ref);
  EXPECT_EQ(c.controller.refresh_trigger, frugal::control::RefreshTrigger::Period);
  // A reference that already uses a lever is not searched along it.
  RunConfig capped = ref;
  capped.controller.iteration_cap = 3;
  for (const Lever& l : default_levers(capped, true, 8)) EXPECT_NE(l.name, "iteration_cap");
}

// The fake loop of study_fake.hpp: an iteration cap makes the solves cheaper and meets the unpushed
// budget at every k, but a pushed robot with k <= 2 falls. The guard push keeps the tuner at k = 4; the
// same lever without the guard takes k = 1; without a guard push the capped points are not accepted.
TEST(Tune, TheIterationCapIsAcceptedOnlyWhereTheGuardPushIsSurvived) {
  const std::string dir = fresh_dir("cap");
  frugal::testing::FakeLoop fake;
  StudyOptions o = frugal::testing::quick_options(dir, fake);
  o.timing_repetitions = 2;
  const RunConfig ref = detail::reference_config(o);
  std::vector<double> ratios;
  for (int r = 1; r <= 30; ++r) ratios.push_back(r);
  const auto levers = [&](bool guarded) {
    Lever cap = lever_named(default_levers(ref, false, 40), "iteration_cap");
    cap.guarded = guarded;
    return std::vector<Lever>{field_lever("update_ratio", "controller.update_ratio", ratios), cap};
  };
  TuneOptions t = tune_options(o, default_budget(Scenario::square));
  ASSERT_TRUE(t.guard_push.has_value());
  EXPECT_GT(t.guard_push->force_world_N.norm(), 0);
  t.levers = levers(true);
  const TuneResult guarded = tune(t);
  ASSERT_NE(guarded.cheapest(), nullptr);
  EXPECT_EQ(guarded.cheapest()->config.controller.iteration_cap, 4);
  // The points with k <= 2 met the budget unpushed and were rejected by the guard, with its run kept.
  int rejected = 0;
  for (const TunePoint& p : guarded.points)
    if (p.config.controller.iteration_cap > 0 && p.config.controller.iteration_cap <= 2) {
      EXPECT_FALSE(p.judgement.meets);
      EXPECT_NE(p.judgement.failure.find("under the guard push"), std::string::npos) << p.judgement.failure;
      ASSERT_TRUE(p.guard.has_value());
      EXPECT_TRUE(p.guard->fell);
      ++rejected;
    }
  EXPECT_GE(rejected, 1);
  // The lever table: its farthest value meeting the budget is 4, the nearest beyond it missed by the guard.
  const std::vector<LeverSummary> table = lever_summaries(guarded);
  ASSERT_EQ(table.size(), 2u);
  EXPECT_DOUBLE_EQ(guarded.levers[1].grid[static_cast<std::size_t>(table[1].farthest_met)], 4);
  ASSERT_GE(table[1].first_miss_point, 0);
  EXPECT_DOUBLE_EQ(guarded.points[static_cast<std::size_t>(table[1].first_miss_point)].config.controller.iteration_cap, 2);
  EXPECT_DOUBLE_EQ(table[1].cheapest_value, 4);

  t.levers = levers(false);
  EXPECT_EQ(tune(t).cheapest()->config.controller.iteration_cap, 1);  // lucky: the unpushed runs alone
  t.levers = levers(true);
  t.guard_push.reset();
  const TuneResult unguarded = tune(t);
  EXPECT_EQ(unguarded.cheapest()->config.controller.iteration_cap, 0);
  fs::remove_all(dir);
}

// On the fake loop a state trigger with T = 0.3 is as accurate as r = 15 and refreshes as r = 60 would
// (T = 0.2: r = 10 and 40): it pays only once r, the longest interval, grows beyond the fixed ratio's
// limit (22). The local search sets it, then descends r again to its grid's end.
TEST(Tune, TheStateTriggerIsAnAlternativeToTheFixedRatio) {
  const std::string dir = fresh_dir("trigger");
  frugal::testing::FakeLoop fake;
  StudyOptions o = frugal::testing::quick_options(dir, fake);
  o.quick = false;
  o.timing_repetitions = 5;
  const RunConfig ref = detail::reference_config(o);
  std::vector<double> ratios;
  for (int r = 1; r <= 60; ++r) ratios.push_back(r);
  TuneOptions t = tune_options(o, default_budget(Scenario::square));
  t.levers = {field_lever("update_ratio", "controller.update_ratio", ratios),
              lever_named(default_levers(ref, false, 40), "refresh_threshold")};
  t.neighbor_rounds = 1;
  const TuneResult r = tune(t);
  ASSERT_NE(r.cheapest(), nullptr);
  const auto& k = r.cheapest()->config.controller;
  EXPECT_EQ(k.refresh_trigger, frugal::control::RefreshTrigger::State);
  EXPECT_DOUBLE_EQ(k.refresh_threshold, 0.3);
  EXPECT_EQ(k.update_ratio, 60);
  // Cheaper than the fixed ratio's best, which the search also measured.
  double fixed_best = 1e300;
  for (const TunePoint& p : r.points)
    if (p.judgement.meets && p.config.controller.refresh_trigger == frugal::control::RefreshTrigger::Period)
      fixed_best = std::min(fixed_best, p.cost());
  EXPECT_LT(r.cheapest()->controller_median(), (1 - t.min_gain) * fixed_best);
  const std::vector<LeverSummary> table = lever_summaries(r);
  EXPECT_DOUBLE_EQ(table[1].cheapest_value, 0.3);
  EXPECT_GT(table[1].screened, 0);
  fs::remove_all(dir);
}

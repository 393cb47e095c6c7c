// The push study's parts: the force search driven by known outcomes (monotone survival converges to
// the threshold within the resolution; non-monotone outcomes, searches that never bracket, QP failures
// are reported), the capture-point bound against the linear inverted pendulum integrated numerically,
// the support polygon, the survival criterion, and the whole study on a fake run function (limits,
// ratios, files, resume). The real closed loop runs it in test_study_all.cpp (one direction).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <functional>
#include <limits>

#include "experiment/capture_point.hpp"
#include "experiment/io.hpp"
#include "experiment/push_search.hpp"
#include "experiment/study.hpp"
#include "experiment/study_common.hpp"
#include "experiment/study_fake.hpp"
#include "experiment/table.hpp"

namespace fs = std::filesystem;
using namespace frugal::experiment;
using nlohmann::json;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Drives a search to its end with outcomes from survives(force); returns the number of runs.
int drive(ForceSearch& s, const std::function<bool(double)>& survives, const std::function<int(double)>& failures = {}) {
  int runs = 0;
  while (!s.done()) {
    const std::vector<double> pending = s.pending();
    EXPECT_FALSE(pending.empty());
    for (const double f : pending) {
      s.record(f, survives(f), failures ? failures(f) : 0);
      ++runs;
    }
    if (runs > 200) ADD_FAILURE() << "the search does not end";
    if (runs > 200) break;
  }
  return runs;
}

}  // namespace

// ---- the force search -------------------------------------------------------------------------

TEST(ForceSearch, MonotoneSurvivalConvergesToTheThresholdWithinTheResolution) {
  for (const double threshold : {13.0, 37.0, 99.9, 100.0, 150.3, 333.0, 1234.0}) {
    SCOPED_TRACE(threshold);
    ForceSearchSettings settings;
    settings.initial_N = 100;
    settings.resolution = 0.02;
    ForceSearch s(settings);
    const int runs = drive(s, [&](double f) { return f <= threshold; });
    EXPECT_TRUE(s.bracketed());
    EXPECT_LE(s.lower_N(), threshold);
    EXPECT_GT(s.upper_N(), threshold);
    EXPECT_LE(s.upper_N() - s.lower_N(), 0.02 * s.lower_N() + 1e-12);
    EXPECT_GE(s.lower_N(), threshold / 1.02);
    EXPECT_DOUBLE_EQ(s.limit_N(), s.lower_N());
    EXPECT_FALSE(s.non_monotone());
    ASSERT_NE(s.at_limit(), nullptr);
    EXPECT_DOUBLE_EQ(s.at_limit()->force_N, s.lower_N());
    ASSERT_NE(s.above_limit(), nullptr);
    EXPECT_DOUBLE_EQ(s.above_limit()->force_N, s.upper_N());
    EXPECT_EQ(static_cast<std::size_t>(runs), s.trials().size());
    // Bracket (≤ 5 doublings), bisection from at most a factor-2 bracket to 2 % (≤ 6 halvings), 3 checks.
    EXPECT_LE(runs, 6 + 6 + 3);
  }
}

TEST(ForceSearch, ChecksRunBelowTheLimitAllAtOnce) {
  ForceSearchSettings settings;
  settings.check_fractions = {0.3, 0.6};  // none near a force the bisection tried
  ForceSearch s(settings);
  while (s.phase() != ForceSearch::Phase::Check && !s.done())
    for (const double f : s.pending()) s.record(f, f <= 140);
  ASSERT_EQ(s.phase(), ForceSearch::Phase::Check);
  const std::vector<double> checks = s.pending();
  ASSERT_EQ(checks.size(), 2u);
  EXPECT_NEAR(checks[0], 0.3 * s.lower_N(), 1e-9);
  EXPECT_NEAR(checks[1], 0.6 * s.lower_N(), 1e-9);
  EXPECT_THROW(s.record(12345, true), std::logic_error);  // not pending
  for (const double f : checks) s.record(f, true);
  EXPECT_TRUE(s.done());
  EXPECT_TRUE(s.pending().empty());
}

TEST(ForceSearch, AFallBelowTheBisectedLimitIsReportedAndLowersTheLimit) {
  // Survives up to 200 N except in a band around 0.75 × that (which only a check finds).
  ForceSearch s;
  drive(s, [](double f) { return f <= 200 && !(f > 140 && f < 160); });
  EXPECT_TRUE(s.non_monotone());
  EXPECT_GE(s.lower_N(), 196);
  EXPECT_LT(s.limit_N(), 140.0 + 1e-9);  // the largest force below which every tried one survived
  ASSERT_NE(s.above_limit(), nullptr);
  EXPECT_GT(s.above_limit()->force_N, 140);
  EXPECT_LT(s.above_limit()->force_N, 160);
}

TEST(ForceSearch, NoFallOrNoSurvivalWithinTheDoublingsIsNotABracket) {
  ForceSearchSettings settings;
  settings.initial_N = 10;
  settings.max_doublings = 3;
  ForceSearch strong(settings);
  drive(strong, [](double) { return true; });
  EXPECT_FALSE(strong.bracketed());
  EXPECT_EQ(strong.upper_N(), ForceSearch::kInf);
  EXPECT_DOUBLE_EQ(strong.lower_N(), 80);  // 10 · 2³, the largest tried
  EXPECT_DOUBLE_EQ(strong.limit_N(), 80);
  EXPECT_EQ(strong.above_limit(), nullptr);

  ForceSearch weak(settings);
  drive(weak, [](double) { return false; });
  EXPECT_FALSE(weak.bracketed());
  EXPECT_EQ(weak.limit_N(), 0);
  EXPECT_EQ(weak.at_limit(), nullptr);
  EXPECT_DOUBLE_EQ(weak.upper_N(), 1.25);  // 10 / 2³
}

TEST(ForceSearch, TheLimitWithoutQpFailuresStopsAtTheFirstFailure) {
  ForceSearch s;
  drive(s, [](double f) { return f <= 150; }, [](double f) { return f > 110 ? 2 : 0; });
  EXPECT_GE(s.limit_N(), 147);
  EXPECT_LE(s.limit_without_qp_failure_N(), 110);
  EXPECT_GT(s.limit_without_qp_failure_N(), 0);
  EXPECT_EQ(s.at_limit()->qp_failures, 2);
}

TEST(ForceSearch, BadSettingsAreClearErrors) {
  const auto bad = [](auto edit) {
    ForceSearchSettings s;
    edit(s);
    EXPECT_THROW(ForceSearch{s}, std::invalid_argument);
  };
  bad([](ForceSearchSettings& s) { s.initial_N = 0; });
  bad([](ForceSearchSettings& s) { s.initial_N = kNaN; });
  bad([](ForceSearchSettings& s) { s.resolution = 1; });
  bad([](ForceSearchSettings& s) { s.max_doublings = 0; });
  bad([](ForceSearchSettings& s) { s.check_fractions = {1.2}; });
}

// ---- the capture-point bound ------------------------------------------------------------------

namespace {

// The LIP x'' = ω0² (x − p) + a from rest, the centre of pressure p = d at the edge, a constant
// acceleration a during T (classic RK4, fine steps); returns the capture point x + x'/ω0 at T.
double capture_point_after_push(double w, double d, double a, double T) {
  const int n = 20000;
  const double h = T / n;
  double x = 0, v = 0;
  const auto acc = [&](double xx) { return w * w * (xx - d) + a; };
  for (int i = 0; i < n; ++i) {
    const double k1x = v, k1v = acc(x);
    const double k2x = v + 0.5 * h * k1v, k2v = acc(x + 0.5 * h * k1x);
    const double k3x = v + 0.5 * h * k2v, k3v = acc(x + 0.5 * h * k2x);
    const double k4x = v + h * k3v, k4v = acc(x + h * k3x);
    x += h / 6 * (k1x + 2 * k2x + 2 * k3x + k4x);
    v += h / 6 * (k1v + 2 * k2v + 2 * k3v + k4v);
  }
  return x + v / w;
}

}  // namespace

TEST(CapturePoint, TheForceLimitPutsTheCapturePointOnTheEdgeAtTheEndOfThePush) {
  const Pendulum p{40.0, 0.8, 9.81};
  const double w = p.omega0();
  EXPECT_NEAR(w, std::sqrt(9.81 / 0.8), 1e-12);
  for (const double d : {0.03, 0.1}) {
    for (const double T : {0.05, 0.2, 0.5}) {
      SCOPED_TRACE(::testing::Message() << "d = " << d << ", T = " << T);
      const double F = capture_force_limit_N(p, d, T);
      EXPECT_NEAR(capture_point_after_push(w, d, F / p.mass_kg, T), d, 1e-9);
      // 1 % more and the capture point is beyond the edge: the robot must step.
      EXPECT_GT(capture_point_after_push(w, d, 1.01 * F / p.mass_kg, T), d + 1e-4 * d);
      EXPECT_NEAR(capture_impulse_limit_Ns(p, d, T), F * T, 1e-9 * F * T);
      // A force twice as high above the ground acts twice as much (constant angular momentum).
      EXPECT_NEAR(capture_force_limit_N(p, d, T, 2.0), 0.5 * F, 1e-9 * F);
    }
    // T → 0: the impulsive bound m ω0 d, approached from above.
    const double impulsive = p.mass_kg * w * d;
    EXPECT_NEAR(capture_impulse_limit_Ns(p, d, 0), impulsive, 1e-12);
    EXPECT_NEAR(capture_impulse_limit_Ns(p, d, 1e-6), impulsive, 1e-5 * impulsive);
    EXPECT_GT(capture_impulse_limit_Ns(p, d, 0.2), impulsive);
    EXPECT_NEAR(capture_impulse_limit_Ns(p, d, 0, 1.5), impulsive / 1.5, 1e-12);
  }
  EXPECT_THROW(capture_force_limit_N(p, -0.1, 0.2), std::invalid_argument);
  EXPECT_THROW(capture_force_limit_N(Pendulum{0, 0.8, 9.81}, 0.1, 0.2), std::invalid_argument);
}

TEST(CapturePoint, ConvexHullAndDistanceToItsEdge) {
  // Two feet as rectangles (8 corners) with interior and collinear points: the hull is their box.
  std::vector<Eigen::Vector2d> pts = {{-0.05, 0.05}, {0.15, 0.05}, {-0.05, 0.15}, {0.15, 0.15},
                                      {-0.05, -0.15}, {0.15, -0.15}, {-0.05, -0.05}, {0.15, -0.05},
                                      {0.0, 0.0}, {0.05, 0.15}, {0.15, 0.0}};
  const std::vector<Eigen::Vector2d> hull = convex_hull(pts);
  ASSERT_EQ(hull.size(), 4u);
  double area = 0;
  for (std::size_t i = 0; i < hull.size(); ++i) {
    const Eigen::Vector2d &a = hull[i], &b = hull[(i + 1) % hull.size()];
    area += 0.5 * (a.x() * b.y() - a.y() * b.x());
  }
  EXPECT_NEAR(area, 0.2 * 0.3, 1e-12);  // counter-clockwise: positive
  const Eigen::Vector2d c(0.0, 0.0);
  EXPECT_NEAR(distance_to_boundary(hull, c, {1, 0}), 0.15, 1e-12);
  EXPECT_NEAR(distance_to_boundary(hull, c, {-1, 0}), 0.05, 1e-12);
  EXPECT_NEAR(distance_to_boundary(hull, c, {0, 1}), 0.15, 1e-12);
  EXPECT_NEAR(distance_to_boundary(hull, c, Eigen::Vector2d(1, 1).normalized()), 0.15 * std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(distance_to_boundary(hull, {0.15, 0.0}, {1, 0}), 0, 1e-12);          // on the edge
  EXPECT_TRUE(std::isnan(distance_to_boundary(hull, {0.3, 0.0}, {1, 0})));         // outside
  EXPECT_TRUE(std::isnan(distance_to_boundary(hull, c, {2, 0})));                  // not a unit vector
  EXPECT_EQ(convex_hull({{0, 0}, {1, 1}, {2, 2}}).size(), 2u);                     // degenerate
}

TEST(CapturePoint, TheShippedHumanoidStandsInsideItsSupportPolygon) {
  const StandingGeometry g = measure_standing_geometry();
  EXPECT_GT(g.mass_kg, 10);
  EXPECT_GE(g.support_polygon.size(), 4u);
  const Pendulum p = g.pendulum();
  EXPECT_GT(p.com_height_m, 0.3);
  EXPECT_GT(g.push_height_ratio(), 1);  // the torso is above the whole-body CoM
  for (const auto& d : push_directions()) {
    const double e = g.edge_distance_m(d.u);
    EXPECT_GT(e, 0.02) << d.name;
    EXPECT_LT(e, 0.5) << d.name;
  }
}

// ---- the survival criterion and the options ----------------------------------------------------

TEST(PushStudy, SurvivedMeansUpAndBackAtRest) {
  const double w = 3.5;
  RunSummary s;
  s.final_com_error_m = 0.004;
  s.final_com_speed_mps = 0;
  EXPECT_TRUE(push_survived(s, w));
  s.final_com_speed_mps = 0.1;  // capture point 0.004 + 0.029 m away: still toppling
  EXPECT_FALSE(push_survived(s, w));
  s.final_com_speed_mps = 0;
  s.fell = true;
  EXPECT_FALSE(push_survived(s, w));
  s.fell = false;
  s.final_com_error_m = kNaN;  // a state that was not finite
  EXPECT_FALSE(push_survived(s, w));
  s.control_periods = 100;
  s.active_set.periods_with_inequality = 25;
  EXPECT_DOUBLE_EQ(active_inequality_share(s), 0.25);
  s.active_set.periods_with_inequality = -1;
  EXPECT_TRUE(std::isnan(active_inequality_share(s)));
}

TEST(PushStudy, BadOptionsAreClearErrors) {
  const auto message = [](auto edit) {
    PushStudyOptions p;
    edit(p);
    try {
      validate(p);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message([](PushStudyOptions& p) { p.scenario = "run"; }).find("unknown scenario 'run' (expected one of: square, walk)"), std::string::npos);
  EXPECT_NE(message([](PushStudyOptions& p) { p.directions = {"+z"}; }).find("+x (forward)"), std::string::npos);
  EXPECT_NE(message([](PushStudyOptions& p) { p.directions = {"+x", "forward"}; }).find("twice"), std::string::npos);
  EXPECT_NE(message([](PushStudyOptions& p) { p.duration_s = 0; }).find("--push-duration"), std::string::npos);
  EXPECT_NE(message([](PushStudyOptions& p) { p.start_s = -1; }).find("--push-start"), std::string::npos);
  EXPECT_NE(message([](PushStudyOptions& p) { p.resolution = 0; }).find("--push-resolution"), std::string::npos);
  EXPECT_EQ(message([](PushStudyOptions&) {}), "no error");
}

// ---- the whole study on a fake run function ----------------------------------------------------

TEST(PushStudy, OnAFakeLoopFindsItsLimitsPerDirectionAndResumes) {
  const fs::path dir = fs::temp_directory_path() / ("frugal-test-push-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  frugal::testing::FakeLoop fake;
  StudyOptions o;
  o.out_dir = dir.string();
  o.jobs = 2;
  o.progress = false;
  o.run = [&fake](const RunConfig& c, const std::string& d) { return fake(c, d); };
  o.push.resolution = 0.01;
  RunConfig cheap = detail::reference_config(o);
  cheap.controller.control_frequency_hz = 50;
  cheap.controller.update_ratio = 3;
  cheap.controller.hand.gain = frugal::testing::FakeLoop::k_opt(50);  // the fake stands there
  const PushResult r = run_push_study(o, cheap);

  ASSERT_EQ(r.cases.size(), 2u);
  ASSERT_EQ(r.directions.size(), 4u);
  for (const PushCase& c : r.cases) {
    ASSERT_TRUE(c.searched()) << c.role;
    for (std::size_t d = 0; d < 4; ++d) {
      const PushLimit& l = c.limits[d];
      RunConfig probe = push_run_config(c.config, o.push, l.direction, 1);
      const double truth = frugal::testing::FakeLoop::push_limit_Ns(probe);
      SCOPED_TRACE(c.role + " " + l.direction.name);
      EXPECT_LE(l.limit_impulse_Ns(), truth);
      EXPECT_GE(l.limit_impulse_Ns(), truth / 1.01);
      EXPECT_FALSE(l.search.non_monotone());
      ASSERT_TRUE(l.at_limit && l.above_limit);
      EXPECT_FALSE(l.at_limit->run.fell);
      EXPECT_TRUE(l.above_limit->run.fell);
      // The fake fails a QP above 0.9 × its limit: reported, not folded into survival.
      EXPECT_EQ(l.at_limit->run.qp_failures, 1);
      EXPECT_LT(l.search.limit_without_qp_failure_N() * o.push.duration_s, 0.9 * truth + 1e-9);
      EXPECT_GT(active_inequality_share(l.at_limit->run), 0);
    }
    EXPECT_EQ(active_inequality_share(c.unpushed.run), 0);
  }
  // The fake's 50 Hz case keeps 80 % of the reference's impulse in every direction.
  for (const double m : r.margin_ratios()) EXPECT_NEAR(m, 0.8, 0.02);
  EXPECT_NEAR(r.smallest_margin_ratio(), 0.8, 0.02);
  EXPECT_TRUE(r.cheapest_keeps_most_of_the_margin());

  for (const char* f : {"trials.csv", "limits.csv", "summary.json", "limits.png", "com.png"})
    EXPECT_TRUE(fs::is_regular_file(dir / "push" / f)) << f;
  const json s = json::parse(read_file((dir / "push/summary.json").string()));
  EXPECT_EQ(s.at("study"), "push");
  EXPECT_EQ(s.at("push").at("scenario"), "square");
  EXPECT_EQ(s.at("cases").size(), 2u);
  EXPECT_NEAR(s.at("smallest_margin_ratio").get<double>(), r.smallest_margin_ratio(), 1e-12);
  const auto limits = read_csv((dir / "push/limits.csv").string());
  ASSERT_EQ(limits.size(), 8u);
  for (const auto& row : limits) EXPECT_EQ(row.at("above_fell"), "true") << row.at("direction");
  std::size_t trials = 0;
  for (const PushCase& c : r.cases)
    for (const PushLimit& l : c.limits) trials += l.runs.size();
  EXPECT_EQ(read_csv((dir / "push/trials.csv").string()).size(), trials);

  // Again: everything comes from the store.
  const int before = fake.calls.load();
  const PushResult again = run_push_study(o, cheap);
  EXPECT_EQ(fake.calls.load(), before);
  EXPECT_EQ(again.runs_executed, 0);
  EXPECT_EQ(again.margin_ratios(), r.margin_ratios());
  fs::remove_all(dir);
}

// A cheapest configuration that gives up most of the reference's margin is followed by the least change toward
// the reference that keeps it (solver settings, then r down to 1, then f up with gains ∝ f²): found by
// bisection along that path, searched in full, its effort re-measured against the reference.
TEST(PushStudy, ACheapestThatGivesUpTheMarginIsFollowedByTheLeastChangeThatKeepsIt) {
  const fs::path dir = fs::temp_directory_path() / ("frugal-test-push-robust-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  frugal::testing::FakeLoop fake;
  StudyOptions o;
  o.out_dir = dir.string();
  o.jobs = 2;
  o.progress = false;
  o.push.resolution = 0.01;
  o.run = frugal::testing::weak_below(fake, 40);  // below 40 Hz: 0.4 of the reference's impulse
  const RunConfig reference = detail::reference_config(o);
  const RunConfig cheap = frugal::testing::standing_at(reference, 25, 3);
  const PushResult r = run_push_study(o, cheap);

  EXPECT_FALSE(r.cheapest_keeps_most_of_the_margin());
  EXPECT_NEAR(r.smallest_margin_ratio(), 0.4, 0.02);
  ASSERT_TRUE(r.robust);
  const RobustChoice& c = *r.robust;
  // The path: r = 2, 1 at 25 Hz, then 25 Hz → 200 Hz at r = 1, gains ∝ f².
  ASSERT_GE(c.path.size(), 4u);
  EXPECT_EQ(c.path[0].controller.update_ratio, 2);
  EXPECT_EQ(c.path[0].controller.control_frequency_hz, 25);
  EXPECT_EQ(c.path[1].controller.update_ratio, 1);
  EXPECT_EQ(c.path.back().controller.control_frequency_hz, 200);
  for (std::size_t i = 2; i < c.path.size(); ++i) {
    const RunConfig& x = c.path[i];
    EXPECT_EQ(x.controller.update_ratio, 1);
    EXPECT_GT(x.controller.control_frequency_hz, c.path[i - 1].controller.control_frequency_hz);
    EXPECT_NEAR(x.controller.hand.gain, cheap.controller.hand.gain * std::pow(x.controller.control_frequency_hz / 25, 2),
                0.01 * x.controller.hand.gain);
  }
  // The last point first; a bisection over the rest: about log2 of the path's length more.
  ASSERT_GE(c.screened.size(), 3u);
  EXPECT_LE(c.screened.size(), 2 + static_cast<std::size_t>(std::ceil(std::log2(c.path.size() + 1))));
  EXPECT_EQ(c.screened.front().config.controller.control_frequency_hz, 200);
  EXPECT_TRUE(c.screened.front().all());
  ASSERT_GE(c.chosen, 0);
  const RunConfig& chosen = c.screened[static_cast<std::size_t>(c.chosen)].config;
  // The first point at or above 40 Hz.
  const auto first = std::find_if(c.path.begin(), c.path.end(),
                                  [](const RunConfig& x) { return x.controller.control_frequency_hz >= 40; });
  ASSERT_NE(first, c.path.end());
  EXPECT_EQ(to_json(chosen), to_json(*first));
  for (const RobustScreen& x : c.screened) {
    const double f = x.config.controller.control_frequency_hz;
    EXPECT_EQ(x.all(), f >= 40) << f;
    if (f >= 40) EXPECT_TRUE(x.meets_budget) << f;
  }
  const PushCase* robust = r.find("robust");
  ASSERT_TRUE(robust && robust->searched());
  for (const double m : r.margin_ratios("robust")) EXPECT_NEAR(m, 0.8, 0.02);
  EXPECT_NEAR(r.margin_ratios().front(), 0.4, 0.02);  // the cheapest's own ratios are unchanged
  ASSERT_TRUE(c.effort);
  ASSERT_EQ(c.effort->candidates.size(), 1u);
  EXPECT_EQ(to_json(c.effort->candidates.front().config), to_json(*first));
  EXPECT_EQ(static_cast<int>(c.effort->candidates.front().repetitions.size()), o.timing_repetitions);

  const json s = json::parse(read_file((dir / "push/summary.json").string()));
  EXPECT_EQ(s.at("cases").size(), 3u);
  const json& j = s.at("robust");
  EXPECT_TRUE(j.at("chosen").get<bool>());
  EXPECT_TRUE(j.at("keeps_most_of_the_margin").get<bool>());
  EXPECT_EQ(j.at("screened").size(), c.screened.size());
  EXPECT_FALSE(j.at("effort").is_null());
  const auto limits = read_csv((dir / "push/limits.csv").string());
  ASSERT_EQ(limits.size(), 12u);
  for (const auto& row : limits)
    if (row.at("role") == "robust") EXPECT_NEAR(std::stod(row.at("cheapest_over_reference")), 0.8, 0.02);

  // Weak with warm start, a field the whole path keeps: its last point fails, nothing is chosen.
  const fs::path dir2 = dir.string() + "-weak";
  o.out_dir = dir2.string();
  o.run = [&fake](const RunConfig& c, const std::string& d) {
    RunConfig felt = c;
    if (felt.push && felt.controller.warm_start) felt.push->force_world_N *= 3;
    return fake(felt, d);
  };
  RunConfig warm = cheap;
  warm.controller.warm_start = true;
  const PushResult none = run_push_study(o, warm);
  ASSERT_TRUE(none.robust);
  EXPECT_EQ(none.robust->screened.size(), 1u);
  EXPECT_EQ(none.robust->chosen, -1);
  EXPECT_EQ(none.find("robust"), nullptr);
  EXPECT_FALSE(none.robust->effort);

  // Weak with a loose feasibility tolerance: the path's first point, the reference's solver settings, is chosen.
  const fs::path dir3 = dir.string() + "-loose";
  o.out_dir = dir3.string();
  o.run = [&fake](const RunConfig& c, const std::string& d) {
    RunConfig felt = c;
    if (felt.push && felt.controller.qp.feasibility_tol > 1e-6) felt.push->force_world_N *= 3;
    return fake(felt, d);
  };
  RunConfig loose = frugal::testing::standing_at(reference, 100, 3);
  loose.controller.qp.feasibility_tol = 1e-3;
  const PushResult restored = run_push_study(o, loose);
  ASSERT_TRUE(restored.robust);
  ASSERT_GE(restored.robust->chosen, 0);
  RunConfig expected = loose;
  expected.controller.qp = reference.controller.qp;
  EXPECT_EQ(to_json(restored.robust->path.front()), to_json(expected));
  EXPECT_EQ(to_json(restored.robust->screened[static_cast<std::size_t>(restored.robust->chosen)].config), to_json(expected));
  // A cheapest that keeps the margin needs no robust choice.
  o.run = frugal::testing::weak_below(fake, 40);
  EXPECT_FALSE(run_push_study(o, frugal::testing::standing_at(reference, 100, 3)).robust);
  fs::remove_all(dir);
  fs::remove_all(dir2);
  fs::remove_all(dir3);
}

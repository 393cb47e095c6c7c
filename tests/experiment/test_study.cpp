// The study drivers: the 5 % rule and the other pure rules on known inputs, run keys, the run store
// and the thread pool (resume, atomicity, errors), and small versions of every study with a fake,
// deterministic run function (files, consistency of summaries with CSVs, resume counts).
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <set>

#include "experiment/io.hpp"
#include "experiment/parallel.hpp"
#include "experiment/table.hpp"
#include "experiment/study.hpp"
#include "experiment/study_fake.hpp"

namespace fs = std::filesystem;
using namespace frugal::experiment;
using nlohmann::json;

namespace {

std::string fresh_dir(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("frugal-test-study-" + std::to_string(::getpid()) + "-" + name);
  fs::remove_all(p);
  fs::create_directories(p);
  return p.string();
}

std::vector<RatioPoint> flat_then_growing(int r_last, int knee, double growth) {
  std::vector<RatioPoint> pts;
  for (int r = 1; r <= r_last; ++r) {
    const double g = r > knee ? 1 + growth * (r - knee) : 1 + 0.01 * (r % 3);  // ≤ 2 % wiggle before the knee
    pts.push_back({r, 4e-4 * g, 3e-4 * g, true});
  }
  return pts;
}

using frugal::testing::quick_options;  // (study_fake.hpp)

double num(const std::map<std::string, std::string>& row, const std::string& key) {
  const auto it = row.find(key);
  if (it == row.end()) throw std::runtime_error("no column " + key);
  return std::stod(it->second);
}

std::size_t count_files(const std::string& dir, const std::string& ext) {
  if (!fs::is_directory(dir)) return 0;
  std::size_t n = 0;
  for (const auto& e : fs::directory_iterator(dir)) n += e.path().extension() == ext;
  return n;
}

}  // namespace

// ---- the 5 % rule ------------------------------------------------------------------------------

TEST(RatioRule, ErrorsGrowingAfter22Give22) {
  const auto c = choose_update_ratio(flat_then_growing(40, 22, 0.2));
  EXPECT_EQ(c.r, 22);
  EXPECT_EQ(c.highest_r, 22);
  EXPECT_EQ(c.first_violation, 23);
  EXPECT_DOUBLE_EQ(c.limit_position_m, 1.05 * 4e-4 * 1.01);  // r = 1 has the 1 % wiggle (1 % 3 = 1)
}

TEST(RatioRule, OrderOfPointsDoesNotMatter) {
  auto pts = flat_then_growing(30, 12, 0.5);
  std::reverse(pts.begin(), pts.end());
  EXPECT_EQ(choose_update_ratio(pts).r, 12);
}

TEST(RatioRule, NonMonotoneStopsAtFirstViolationButReportsHighest) {
  auto pts = flat_then_growing(12, 100, 0);
  pts[4].position_max_m *= 1.2;  // r = 5 exceeds by 20 %, later ones are fine again
  const auto c = choose_update_ratio(pts);
  EXPECT_EQ(c.r, 4);
  EXPECT_EQ(c.first_violation, 5);
  EXPECT_EQ(c.highest_r, 12);
}

TEST(RatioRule, OrientationAloneCanViolate) {
  auto pts = flat_then_growing(10, 100, 0);
  pts[6].orientation_max_rad = 1.06 * pts[0].orientation_max_rad;  // r = 7
  EXPECT_EQ(choose_update_ratio(pts).r, 6);
}

TEST(RatioRule, ExactlyFivePercentQualifiesJustAboveDoesNot) {
  std::vector<RatioPoint> pts = {{1, 1e-3, 1e-3, true}, {2, 1.05e-3, 1e-3, true}, {3, 1.0500001e-3, 1e-3, true}};
  const auto c = choose_update_ratio(pts);
  EXPECT_EQ(c.r, 2);
  EXPECT_EQ(c.first_violation, 3);
}

TEST(RatioRule, AFallenRunNeverQualifies) {
  auto pts = flat_then_growing(6, 100, 0);
  pts[2].valid = false;  // r = 3 fell, with errors that look fine (measured until the fall)
  pts[2].position_max_m = pts[2].orientation_max_rad = 0;
  const auto c = choose_update_ratio(pts);
  EXPECT_EQ(c.r, 2);
  EXPECT_EQ(c.first_violation, 3);
  EXPECT_EQ(c.highest_r, 6);
}

TEST(RatioRule, NoValidBaselineGivesZero) {
  auto pts = flat_then_growing(5, 100, 0);
  pts[0].valid = false;
  EXPECT_EQ(choose_update_ratio(pts).r, 0);
  pts.erase(pts.begin());  // r = 1 missing
  EXPECT_EQ(choose_update_ratio(pts).r, 0);
  EXPECT_EQ(choose_update_ratio({}).r, 0);
}

TEST(RatioRule, DuplicateRatioThrows) {
  std::vector<RatioPoint> pts = {{1, 1e-3, 1e-3, true}, {2, 1e-3, 1e-3, true}, {2, 1e-3, 1e-3, true}};
  EXPECT_THROW(choose_update_ratio(pts), std::invalid_argument);
  EXPECT_THROW(choose_update_ratio({{1, 1, 1, true}}, -0.1), std::invalid_argument);
}

TEST(RatioRule, RatioPointFromSummary) {
  RunSummary s;
  s.update_ratio = 7;
  s.hand_position_m.max = 1e-4;
  s.hand_orientation_rad.max = 2e-4;
  EXPECT_TRUE(ratio_point(s).valid);
  EXPECT_EQ(ratio_point(s).r, 7);
  s.qp_failures = 1;
  EXPECT_FALSE(ratio_point(s).valid);
  s.qp_failures = 0;
  s.fell = true;
  EXPECT_FALSE(ratio_point(s).valid);
}

// ---- other rules -------------------------------------------------------------------------------

TEST(NoiseRule, LargestContiguousPassingLevel) {
  const std::vector<double> levels = {0, 1e-8, 1e-6, 1e-4, 1e-2, 1};
  EXPECT_DOUBLE_EQ(largest_passing_level(levels, {true, true, true, true, false, false}), 1e-4);
  EXPECT_DOUBLE_EQ(largest_passing_level(levels, {true, true, true, true, true, true}), 1);
  // A lucky pass above a failure does not count.
  EXPECT_DOUBLE_EQ(largest_passing_level(levels, {true, true, false, true, true, true}), 1e-8);
  EXPECT_DOUBLE_EQ(largest_passing_level(levels, {true, false, false, false, false, false}), 0);
  EXPECT_TRUE(std::isnan(largest_passing_level(levels, {false, true, true, true, true, true})));
  EXPECT_THROW(largest_passing_level(levels, {true}), std::invalid_argument);
  EXPECT_THROW(largest_passing_level({1, 0}, {true, true}), std::invalid_argument);
}

TEST(GainRule, TrackingCostIsTheWorseHandErrorRelativeToTableI) {
  RunSummary s;
  s.hand_position_m.max = 5e-4;
  s.hand_orientation_rad.max = 2e-4;
  EXPECT_DOUBLE_EQ(tracking_cost(s), 0.5);
  s.hand_orientation_rad.max = 3e-3;
  EXPECT_DOUBLE_EQ(tracking_cost(s), 3.0);
  s.fell = true;
  EXPECT_TRUE(std::isinf(tracking_cost(s)));
  s.fell = false;
  s.qp_failures = 2;
  EXPECT_TRUE(std::isinf(tracking_cost(s)));
}

TEST(GainRule, RoundToThreeSignificantDigits) {
  EXPECT_DOUBLE_EQ(round_sig3(18000 * std::sqrt(2.0)), 25500);
  EXPECT_DOUBLE_EQ(round_sig3(1150 / std::sqrt(2.0)), 813);
  EXPECT_DOUBLE_EQ(round_sig3(280), 280);
}

TEST(StudyOptions, BadArgumentsAreClearErrors) {
  StudyOptions o;
  o.out_dir = "x";
  EXPECT_NO_THROW(validate(o));
  auto expect_error = [](StudyOptions bad, const std::string& part) {
    try {
      validate(bad);
      FAIL() << "expected an error mentioning " << part;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
    }
  };
  StudyOptions b = o;
  b.jobs = 0;
  expect_error(b, "--jobs");
  b = o;
  b.seeds = 0;
  expect_error(b, "--seeds");
  b = o;
  b.duration_s = -1;
  expect_error(b, "--duration");
  b = o;
  b.out_dir.clear();
  expect_error(b, "--out");
  EXPECT_EQ(parse_study_kind("frequency"), StudyKind::Frequency);
  try {
    parse_study_kind("noize");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("noise, ratio, frequency, cheapest, headline, square, push, gait, all"), std::string::npos);
  }
}

// ---- keys, store, pool ---------------------------------------------------------------------------

TEST(RunKey, StableReadableAndSensitiveToEveryField) {
  RunConfig a;
  a.controller.update_ratio = 5;
  a.controller.noise = 1e-8;
  const std::string k = run_key(a);
  EXPECT_EQ(k, run_key(a));
  EXPECT_EQ(k.rfind("f200_k18000_r5_n1e-08_s0_cold_d8_", 0), 0u) << k;
  for (const char c : k) EXPECT_TRUE(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.') << k;
  std::set<std::string> keys{k};
  RunConfig b = a;
  b.controller.qp.max_iterations = 10;
  keys.insert(run_key(b));
  b = a;
  b.square.side_m = 0.2;
  keys.insert(run_key(b));
  b = a;
  b.controller.warm_start = true;
  keys.insert(run_key(b));
  b = a;
  b.controller.seed = 3;
  keys.insert(run_key(b));
  b = a;
  b.duration_s = 2;
  keys.insert(run_key(b));
  EXPECT_EQ(keys.size(), 6u);
}

TEST(RunStore, SavesAtomicallyAndFindsOnlyTheSameConfiguration) {
  const std::string dir = fresh_dir("store");
  const RunStore store(dir + "/runs");
  RunConfig c;
  RunSummary s;
  s.hand_position_m = {1e-4, 3e-4};
  s.qp_solve_ms_per_s = 12.5;
  s.update_ratio = 1;
  EXPECT_FALSE(store.find("key", c).has_value());
  store.save("key", c, s);
  const auto found = store.find("key", c);
  ASSERT_TRUE(found.has_value());
  EXPECT_DOUBLE_EQ(found->hand_position_m.max, 3e-4);
  EXPECT_DOUBLE_EQ(found->qp_solve_ms_per_s, 12.5);
  RunConfig other = c;
  other.controller.hand.gain = 1000;
  EXPECT_FALSE(store.find("key", other).has_value());  // same key, other configuration: run again
  // Only the final file, no temporary left behind.
  EXPECT_EQ(count_files(dir + "/runs", ".json"), 1u);
  for (const auto& e : fs::directory_iterator(dir + "/runs")) EXPECT_EQ(e.path().filename(), "key.json");
  // A foreign/corrupted file is ignored, not trusted.
  write_file_atomic(dir + "/runs/bad.json", "{not json");
  EXPECT_FALSE(store.find("bad", c).has_value());
  // Another study's store is read, never written.
  const RunStore reader(dir + "/other", {dir + "/runs"});
  EXPECT_TRUE(reader.find("key", c).has_value());
  EXPECT_FALSE(fs::exists(dir + "/other/key.json"));
}

TEST(RunBatch, RunsInParallelResumesAndKeepsOrder) {
  const std::string dir = fresh_dir("batch");
  frugal::testing::FakeLoop fake;
  const RunFunction run = [&fake](const RunConfig& c, const std::string& d) { return fake(c, d); };
  std::vector<RunJob> jobs;
  for (int r = 1; r <= 9; ++r) {
    RunConfig c;
    c.controller.update_ratio = r;
    jobs.push_back({c});
  }
  const RunStore store(dir + "/runs");
  BatchOptions opt;
  opt.jobs = 3;
  opt.progress = false;
  BatchStats stats;
  const auto a = run_batch(jobs, store, run, opt, &stats);
  EXPECT_EQ(fake.calls.load(), 9);
  EXPECT_EQ(stats.executed, 9);
  ASSERT_EQ(a.size(), 9u);
  for (int i = 0; i < 9; ++i) EXPECT_EQ(a[i].update_ratio, i + 1);
  EXPECT_EQ(count_files(dir + "/runs", ".json"), 9u);
  // Second invocation: nothing re-run, identical results.
  BatchStats again;
  opt.jobs = 1;
  const auto b = run_batch(jobs, store, run, opt, &again);
  EXPECT_EQ(fake.calls.load(), 9);
  EXPECT_EQ(again.reused, 9);
  EXPECT_EQ(again.executed, 0);
  for (int i = 0; i < 9; ++i) EXPECT_DOUBLE_EQ(a[i].hand_position_m.max, b[i].hand_position_m.max);
  // Uncached jobs (timing re-measurements) always run.
  jobs[0].cache = false;
  run_batch(jobs, store, run, opt);
  EXPECT_EQ(fake.calls.load(), 10);
  opt.jobs = 0;
  EXPECT_THROW(run_batch(jobs, store, run, opt), std::invalid_argument);
}

TEST(RunBatch, AnInterruptedBatchResumesWithTheRemainingRunsOnly) {
  const std::string dir = fresh_dir("interrupt");
  frugal::testing::FakeLoop fake;
  std::atomic<int> budget{4};
  const RunFunction flaky = [&](const RunConfig& c, const std::string& d) {
    if (budget.fetch_sub(1) <= 0) throw std::runtime_error("interrupted");
    return fake(c, d);
  };
  std::vector<RunJob> jobs;
  for (int r = 1; r <= 10; ++r) {
    RunConfig c;
    c.controller.update_ratio = r;
    jobs.push_back({c});
  }
  const RunStore store(dir + "/runs");
  BatchOptions opt;
  opt.jobs = 1;
  opt.progress = false;
  try {
    run_batch(jobs, store, flaky, opt);
    FAIL() << "expected the interruption to propagate";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("interrupted"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("f200_k18000_r5"), std::string::npos) << e.what();  // names the run
  }
  EXPECT_EQ(count_files(dir + "/runs", ".json"), 4u);
  BatchStats stats;
  const RunFunction good = [&fake](const RunConfig& c, const std::string& d) { return fake(c, d); };
  run_batch(jobs, store, good, opt, &stats);
  EXPECT_EQ(stats.reused, 4);
  EXPECT_EQ(stats.executed, 6);
}

// ---- the studies, small, with the fake loop ------------------------------------------------------

TEST(Study, NoiseWritesFilesAndItsSummaryMatchesTheCsv) {
  const std::string dir = fresh_dir("noise");
  frugal::testing::FakeLoop fake;
  const StudyOptions o = quick_options(dir, fake);
  const json s = to_json(run_noise_study(o));
  EXPECT_EQ(fake.calls.load(), 1 + 2 + 2);  // I_σ = 0 once; 1e-4 and 1 with 2 seeds
  for (const char* f : {"noise.csv", "noise_runs.csv", "noise.dat", "noise.gp", "noise.png", "summary.json"})
    EXPECT_TRUE(fs::is_regular_file(dir + "/noise/" + f)) << f;
  EXPECT_EQ(count_files(dir + "/noise/runs", ".json"), 5u);
  const auto rows = read_csv(dir + "/noise/noise.csv");
  ASSERT_EQ(rows.size(), 3u);
  ASSERT_EQ(s.at("per_level").size(), 3u);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const json& lj = s.at("per_level")[i];
    EXPECT_DOUBLE_EQ(num(rows[i], "noise"), lj.at("noise").get<double>());
    EXPECT_EQ(static_cast<int>(num(rows[i], "fallen")), lj.at("fallen").get<int>());
    if (lj.at("hand_position_m").at("max_median").is_number())
      EXPECT_NEAR(num(rows[i], "hand_position_m_max_median"), lj.at("hand_position_m").at("max_median").get<double>(),
                  1e-12);
  }
  // I_σ = 1 makes the fake robot fall in every seed: reported as fallen, not averaged in.
  EXPECT_EQ(rows[2].at("fallen"), "2");
  EXPECT_EQ(rows[2].at("hand_position_m_max_median"), "");
  EXPECT_EQ(s.at("fallen_runs").size(), 2u);
  // The largest level meeting everything is the last contiguous all_meet row.
  double expect_all = std::nan("");
  for (const auto& r : rows) {
    if (r.at("all_meet") != "true") break;
    expect_all = num(r, "noise");
  }
  EXPECT_DOUBLE_EQ(s.at("largest_noise_meeting").at("all").get<double>(), expect_all);
  EXPECT_DOUBLE_EQ(expect_all, 1e-4);
  // Resume: a second invocation reruns nothing and gives the same summary.
  const json again = to_json(run_noise_study(o));
  EXPECT_EQ(fake.calls.load(), 5);
  EXPECT_EQ(again.at("per_level"), s.at("per_level"));
}

TEST(Study, RatioChoosesByTheRuleAndMatchesTheCsv) {
  const std::string dir = fresh_dir("ratio");
  frugal::testing::FakeLoop fake;
  StudyOptions o = quick_options(dir, fake);
  o.quick = false;  // the full r = 1…max sweep, kept short
  o.max_update_ratio = 30;
  const json s = to_json(run_ratio_study(o));
  EXPECT_EQ(fake.calls.load(), 30);
  EXPECT_EQ(s.at("r").get<int>(), frugal::testing::FakeLoop::r_knee(200));  // the fake's knee: 22
  EXPECT_EQ(s.at("first_violation").get<int>(), 23);
  EXPECT_TRUE(fs::is_regular_file(dir + "/ratio/ratio.png"));
  const auto rows = read_csv(dir + "/ratio/ratio.csv");
  ASSERT_EQ(rows.size(), 30u);
  int contiguous = 0;
  for (const auto& r : rows) {
    if (r.at("within_5pct") != "true") break;
    contiguous = static_cast<int>(num(r, "r"));
  }
  EXPECT_EQ(contiguous, s.at("r").get<int>());
  EXPECT_NEAR(num(rows[0], "qp_solve_ms_per_s"), s.at("at_r1").at("qp_solve_ms_per_s").get<double>(), 1e-9);
  EXPECT_NEAR(num(rows[21], "hand_position_max_m"), s.at("at_r").at("errors").at("hand_position_m").at("max").get<double>(),
              1e-15);
  run_ratio_study(o);
  EXPECT_EQ(fake.calls.load(), 30);
}

TEST(Study, CheapestSearchIsTheTunerOnTableI) {
  const std::string dir = fresh_dir("cheapest_full");
  frugal::testing::FakeLoop fake;
  StudyOptions o = quick_options(dir, fake);
  o.quick = false;
  o.max_update_ratio = 40;
  const CheapestResult r = run_cheapest_search(o);
  // The fake meets Table I down to 42 Hz at r = 1 (its errors scale with 200/f, k ∝ f² is 1.2× below its
  // optimum), and there up to its knee r = round(42 / 9) = 5 with a fixed ratio; warm start halves its
  // solves. The state trigger at T = 0.3 is as accurate as r = 3 there and refreshes every 12.6 periods:
  // the local search takes it, with r (now the longest interval) at its grid's end.
  ASSERT_NE(r.cheapest(), nullptr);
  const auto& k = r.cheapest()->config.controller;
  EXPECT_DOUBLE_EQ(k.control_frequency_hz, 42);
  EXPECT_EQ(k.refresh_trigger, frugal::control::RefreshTrigger::State);
  EXPECT_DOUBLE_EQ(k.refresh_threshold, 0.3);
  EXPECT_EQ(k.update_ratio, 40);
  EXPECT_TRUE(k.warm_start);
  for (const char* f : {"tuned.json", "summary.json", "candidates.csv", "pareto.png"})
    EXPECT_TRUE(fs::is_regular_file(dir + "/cheapest/" + f)) << f;
  EXPECT_TRUE(fs::is_regular_file(dir + "/headline/headline.csv"));
  const json s = json::parse(read_file(dir + "/cheapest/summary.json"));
  EXPECT_EQ(s.at("study"), "cheapest");
  EXPECT_FALSE(s.at("quick").get<bool>());
  EXPECT_EQ(run_config_from_json(s.at("cheapest_config")).controller.update_ratio, k.update_ratio);
  // Levers the fake's effort does not depend on are not moved.
  EXPECT_EQ(k.qp.max_iterations, RunConfig{}.controller.qp.max_iterations);
  EXPECT_DOUBLE_EQ(k.qp.feasibility_tol, RunConfig{}.controller.qp.feasibility_tol);
  std::string source;
  const auto found = find_cheapest_config(o, source);
  ASSERT_TRUE(found.has_value());
  EXPECT_EQ(source, dir + "/cheapest/summary.json");
  EXPECT_EQ(to_json(*found), to_json(r.cheapest()->config));
}

TEST(Study, FrequencyTableAndSharedRunsWithOtherStudies) {
  const std::string dir = fresh_dir("frequency");
  frugal::testing::FakeLoop fake;
  const StudyOptions o = quick_options(dir, fake);
  run_ratio_study(o);  // r = 1, 2, 4 at 200 Hz, k = 18000
  const int after_ratio = fake.calls.load();
  const json s = to_json(run_frequency_study(o));
  for (const char* f : {"table3.csv", "gain_search.csv", "ratio_sweeps.csv", "frequency.png", "gain_search.png", "summary.json"})
    EXPECT_TRUE(fs::is_regular_file(dir + "/frequency/" + f)) << f;
  const auto table = read_csv(dir + "/frequency/table3.csv");
  ASSERT_EQ(table.size(), 2u);  // 200 and 50 Hz in quick mode
  ASSERT_EQ(s.at("frequencies").size(), 2u);
  for (std::size_t i = 0; i < 2; ++i) {
    const json& fj = s.at("frequencies")[i];
    EXPECT_DOUBLE_EQ(num(table[i], "f_hz"), fj.at("f_hz").get<double>());
    EXPECT_EQ(static_cast<int>(num(table[i], "r_table_gain")), fj.at("table_gain").at("r").get<int>());
    EXPECT_DOUBLE_EQ(num(table[i], "k_tuned"), fj.at("tuned_gain").at("hand_gain").get<double>());
    EXPECT_DOUBLE_EQ(num(table[i], "paper_k"), paper::kTable3[i == 0 ? 0 : 3].k);
  }
  // r = 1 and 2 at (200 Hz, 18000) were already run by the ratio study: not run again.
  const auto sweeps = read_csv(dir + "/frequency/ratio_sweeps.csv");
  const auto gains = read_csv(dir + "/frequency/gain_search.csv");
  EXPECT_LT(fake.calls.load() - after_ratio, static_cast<int>(sweeps.size() + gains.size()));
  const int before = fake.calls.load();
  run_frequency_study(o);
  EXPECT_EQ(fake.calls.load(), before);
}

TEST(Study, AllWritesReportSummaryAndResumesOnlyTheTimingRuns) {
  const std::string dir = fresh_dir("all");
  frugal::testing::FakeLoop fake;
  StudyOptions o = quick_options(dir, fake);
  o.timing_repetitions = 2;
  const json s = to_json(run_all_studies(o));
  for (const char* f : {"report.md", "summary.json", "noise/noise.png", "ratio/ratio.png", "frequency/frequency.png",
                        "square/square.png", "square/reference/trajectory.csv", "square/cheapest/trajectory.csv",
                        "headline/headline.csv", "cheapest/candidates.csv", "walk/noise/noise.png",
                        "walk/ratio/ratio.png", "walk/frequency/frequency.png", "walk/noise/summary.json"})
    EXPECT_TRUE(fs::is_regular_file(dir + "/" + std::string(f))) << f;
  // The walk's studies ran on the walk: their runs are the walk's configurations, under DIR/walk/.
  const json walk_noise = json::parse(read_file(dir + "/walk/noise/summary.json"));
  EXPECT_EQ(walk_noise.at("scenario"), "walk");
  EXPECT_TRUE(walk_noise.at("largest_noise_meeting").contains("zmp_margin_m"));
  const json file = json::parse(read_file(dir + "/summary.json"));
  EXPECT_EQ(file.at("effort_reduction"), s.at("effort_reduction"));
  for (const char* key : {"control_frequency_hz", "hand_gain", "update_ratio", "qp_solve_ms_per_s"})
    EXPECT_TRUE(file.at("cheapest").contains(key)) << key;
  EXPECT_TRUE(file.at("meets_accuracy").get<bool>());
  EXPECT_EQ(file.at("reference").at("update_ratio").get<int>(), 1);
  EXPECT_FALSE(file.at("reference").at("warm_start").get<bool>());
  // The headline numbers are the medians of the headline CSV's sequential repetitions.
  const auto rows = read_csv(dir + "/headline/headline.csv");
  std::vector<double> ref;
  for (const auto& r : rows)
    if (r.at("role") == "reference") ref.push_back(num(r, "qp_solve_ms_per_s"));
  ASSERT_EQ(ref.size(), 2u);
  EXPECT_NEAR(file.at("reference").at("qp_solve_ms_per_s").get<double>(), 0.5 * (ref[0] + ref[1]), 1e-9);
  EXPECT_NEAR(file.at("effort_reduction").get<double>(),
              file.at("reference").at("qp_solve_ms_per_s").get<double>() /
                  file.at("cheapest").at("qp_solve_ms_per_s").get<double>(),
              1e-12);
  // The fake's cheapest case on the quick grids: warm started at its lowest feasible frequency (50 Hz)
  // with the largest r meeting Table I there (its knee).
  EXPECT_TRUE(file.at("cheapest").at("warm_start").get<bool>());
  EXPECT_DOUBLE_EQ(file.at("cheapest").at("control_frequency_hz").get<double>(), 50);
  EXPECT_EQ(file.at("cheapest").at("update_ratio").get<int>(), frugal::testing::FakeLoop::r_knee(50));
  EXPECT_GT(file.at("controller_effort_reduction").get<double>(), 1);
  EXPECT_TRUE(file.at("controller_ratio").at("min").is_number());
  const std::string report = read_file(dir + "/report.md");
  for (const char* part : {"91.9 ms", "noise/noise.png", "ratio/ratio.png", "frequency/frequency.png", "square/square.png",
                           "| f_hz |", "Machine:", "## The walk (beyond the paper)", "walk/ratio/ratio.png",
                           "### Headline: effort at equal accuracy", "### The cheapest configuration meeting the walking thresholds",
                           "walk/cheapest/pareto.png", "| lever | field |", "| update_ratio | `controller.update_ratio` |",
                           "`zmp_margin_m` | min > 0.01 m"})
    EXPECT_NE(report.find(part), std::string::npos) << part;
  // The walk's cheapest configuration and headline: the tuner's, with the walking thresholds, under DIR/walk/.
  const json& walk = file.at("scenarios").at("walk");
  for (const char* f : {"walk/cheapest/summary.json", "walk/cheapest/tuned.json", "walk/headline/headline.csv",
                        "walk/headline/summary.json", "walk/push/summary.json"})
    EXPECT_TRUE(fs::is_regular_file(dir + "/" + std::string(f))) << f;
  ASSERT_FALSE(walk.at("headline").at("cheapest").is_null());
  EXPECT_TRUE(walk.at("meets_accuracy").get<bool>());
  EXPECT_TRUE(walk.at("headline").at("cheapest").at("margins").contains("zmp_margin_m"));
  EXPECT_LT(walk.at("headline").at("cheapest").at("control_frequency_hz").get<double>(), 200);
  EXPECT_GT(walk.at("headline").at("controller_effort_reduction").get<double>(), 1);
  const json walk_headline = json::parse(read_file(dir + "/walk/headline/summary.json"));
  EXPECT_EQ(walk_headline.at("cheapest").at("control_frequency_hz"), walk.at("headline").at("cheapest").at("control_frequency_hz"));
  // The walk's pushes ran for the reference and for that cheapest configuration.
  const json walk_push = json::parse(read_file(dir + "/walk/push/summary.json"));
  ASSERT_EQ(walk_push.at("cases").size(), 2u);
  EXPECT_EQ(walk_push.at("cases")[1].at("role"), "cheapest");
  EXPECT_TRUE(walk.at("push").at("smallest_margin_ratio").is_number());
  EXPECT_NE(report.find("The cheapest configuration keeps at least"), std::string::npos);
  // Second invocation: only the headlines' timing runs (never cached) are executed again, the square's and the walk's.
  const int before = fake.calls.load();
  run_all_studies(o);
  const auto timed = [&](const std::string& summary) {
    const json h = json::parse(read_file(summary));
    return o.timing_repetitions * (1 + static_cast<int>(h.at("candidates").size()));
  };
  EXPECT_EQ(fake.calls.load() - before, timed(dir + "/headline/summary.json") + timed(dir + "/walk/headline/summary.json"));
}

TEST(Study, SquareAloneFindsItsCheapestCase) {
  const std::string dir = fresh_dir("square");
  frugal::testing::FakeLoop fake;
  const StudyOptions o = quick_options(dir, fake);
  const json s = to_json(run_square_study(o));
  EXPECT_TRUE(fs::is_regular_file(dir + "/square/square.png"));
  EXPECT_TRUE(fs::is_regular_file(dir + "/cheapest/tuned.json"));  // ran the tuner it needed
  ASSERT_FALSE(s.at("cheapest").is_null());
  EXPECT_TRUE(s.at("cheapest").at("meets_accuracy").get<bool>());
  const auto pts = read_csv(dir + "/square/cheapest/trajectory.csv");
  EXPECT_FALSE(pts.empty());
}

// study --config: every run starts from the base configuration (weights, square) and the study sets
// only what it sweeps and the run's frame; a push or QP recording of the file is not carried over.
TEST(StudyOptions, EveryRunStartsFromTheBaseConfiguration) {
  StudyOptions o;
  o.out_dir = "unused";
  o.quick = true;
  o.duration_s = 3;
  o.robot = "some/robot.json";
  o.base.controller.com.weight_xy = 30000;
  o.base.controller.posture.group_weights["legs"] = 300;
  o.base.controller.control_frequency_hz = 50;  // the study's own choice wins
  o.base.square.side_m = 0.1;
  o.base.push = frugal::sim::Push{};
  o.base.record_qp_dir = "qps";
  o.base.robot = "other.json";
  const std::vector<RunConfig> configs = ratio_configs(o);
  ASSERT_GT(configs.size(), 1u);
  for (const RunConfig& c : configs) {
    EXPECT_EQ(c.controller.com.weight_xy, 30000);
    EXPECT_EQ(c.controller.posture.group_weights.at("legs"), 300);
    EXPECT_EQ(c.controller.control_frequency_hz, 200);
    EXPECT_EQ(c.square.side_m, 0.1);
    EXPECT_FALSE(c.push.has_value());
    EXPECT_TRUE(c.record_qp_dir.empty());
    EXPECT_EQ(c.robot, "some/robot.json");
    EXPECT_EQ(c.duration_s, 3);
  }
  StudyOptions plain = o;
  plain.base = RunConfig{};
  EXPECT_NE(run_key(configs[0]), run_key(ratio_configs(plain)[0]));  // the store tells them apart
}

// `frugal study all --quick` end to end, through the CLI and on the real closed loop (short runs, few
// points): every study's files, the structure of the summaries, the reference meeting Table I, the
// headline's figures agreeing with its repetitions, the pushes in one direction, and a study composed
// again from its store.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <string>

#include "experiment/io.hpp"
#include "experiment/paper.hpp"
#include "experiment/run.hpp"
#include "experiment/table.hpp"
#include "qp/replay.hpp"

namespace fs = std::filesystem;
using nlohmann::json;
using namespace frugal::experiment;

namespace {

// Runs the CLI (built with this test: CMake makes test_experiment depend on it); returns the exit
// code and fills out with its standard output.
int run_frugal(const std::string& args, std::string& out) {
  const std::string cmd = "'" + (fs::path(FRUGAL_BINARY_DIR) / "frugal").string() + "' " + args;
  std::FILE* f = ::popen(cmd.c_str(), "r");
  if (!f) return -1;
  char buf[4096];
  for (std::size_t got; (got = std::fread(buf, 1, sizeof buf, f)) > 0;) out.append(buf, got);
  const int status = ::pclose(f);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

bool is_png(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  char magic[8] = {};
  in.read(magic, 8);
  return in && std::string(magic + 1, 3) == "PNG" && fs::file_size(p) > 1000;
}

void expect_within_table1(const json& run, const std::string& what) {
  EXPECT_FALSE(run.at("fell").get<bool>()) << what;
  EXPECT_EQ(run.at("qp_failures").get<int>(), 0) << what;
  EXPECT_TRUE(run.at("meets_accuracy").get<bool>()) << what;
  const json& e = run.at("errors");
  EXPECT_LT(e.at("hand_position_m").at("max").get<double>(), kHandPositionThreshold_m) << what;
  EXPECT_LT(e.at("hand_orientation_rad").at("max").get<double>(), kHandOrientationThreshold_rad) << what;
  EXPECT_LT(e.at("com_m").at("max").get<double>(), kComThreshold_m) << what;
  EXPECT_LT(e.at("posture_m").at("max").get<double>(), kPostureThreshold_m) << what;
}

json read_json(const fs::path& p) { return json::parse(read_file(p.string())); }

// ctest runs every test in a process of its own: one run of the study, checked by parts.
struct StudyAllRun {
  fs::path dir;
  std::string out;
};

void check_files(const StudyAllRun& r) {
  SCOPED_TRACE("check_files");
  EXPECT_NE(r.out.find("report: " + r.dir.string() + "/report.md"), std::string::npos) << r.out;
  for (const char* f : {"summary.json", "report.md", "noise/noise.csv", "noise/noise_runs.csv", "ratio/ratio.csv",
                        "frequency/table3.csv", "frequency/gain_search.csv", "frequency/ratio_sweeps.csv",
                        "cheapest/candidates.csv", "headline/headline.csv", "square/reference/trajectory.csv"})
    EXPECT_TRUE(fs::is_regular_file(r.dir / f)) << f;
  for (const char* f : {"noise/noise.png", "ratio/ratio.png", "frequency/frequency.png", "frequency/gain_search.png",
                        "square/square.png", "square/snapshot.png"})
    EXPECT_TRUE(is_png(r.dir / f)) << f;
  for (const char* s : {"noise", "ratio", "frequency", "cheapest", "headline", "square"})
    EXPECT_EQ(read_json(r.dir / s / "summary.json").at("study"), s);
  const std::string report = read_file((r.dir / "report.md").string());
  for (const char* part : {"## Headline", "(paper Fig. 3)", "(paper Fig. 4)", "(paper Table III, Fig. 5)",
                           "## The cheapest configuration meeting Table I", "(paper Fig. 6)", "![snapshot]"})
    EXPECT_NE(report.find(part), std::string::npos) << part;
}

void check_summary_structure(const StudyAllRun& r) {
  SCOPED_TRACE("check_summary_structure");
  const json s = read_json(r.dir / "summary.json");
  for (const char* key : {"effort_reduction", "reference", "cheapest", "cheapest_config", "meets_accuracy",
                          "reference_meets_accuracy", "method", "paper", "machine", "options", "wall_time_s", "studies"})
    EXPECT_TRUE(s.contains(key)) << key;
  EXPECT_TRUE(s.at("options").at("quick").get<bool>());
  EXPECT_DOUBLE_EQ(s.at("options").at("duration_s").get<double>(), 2.0);
  EXPECT_DOUBLE_EQ(s.at("paper").at("reference_qp_ms_per_s").get<double>(), paper::kReferenceQp_ms_per_s);
  for (const char* key : {"hand_position_m", "hand_orientation_rad", "com_m", "posture_m", "all"})
    EXPECT_TRUE(s.at("studies").at("noise").contains(key)) << key;
  EXPECT_GE(s.at("studies").at("ratio").at("r").get<int>(), 1);  // r = 1 is within 5 % of itself
  EXPECT_GT(s.at("wall_time_s").get<double>(), 0);
}

void check_reference_meets_table1(const StudyAllRun& r) {
  SCOPED_TRACE("check_reference_meets_table1");
  const json s = read_json(r.dir / "summary.json");
  const json& ref = s.at("reference");
  EXPECT_DOUBLE_EQ(ref.at("control_frequency_hz").get<double>(), paper::kStandardFrequency_hz);
  EXPECT_DOUBLE_EQ(ref.at("hand_gain").get<double>(), paper::kStandardHandGain);
  EXPECT_EQ(ref.at("update_ratio").get<int>(), 1);
  EXPECT_FALSE(ref.at("warm_start").get<bool>());
  expect_within_table1(ref, "reference");
  EXPECT_TRUE(s.at("reference_meets_accuracy").get<bool>());
  // The same configuration in the noise study (I_σ = 0) and in the square study.
  EXPECT_TRUE(read_json(r.dir / "noise/summary.json").at("per_level")[0].at("all_meet").get<bool>());
  expect_within_table1(read_json(r.dir / "square/summary.json").at("reference"), "square reference");
}

void check_headline_medians(const StudyAllRun& r) {
  SCOPED_TRACE("check_headline_medians");
  const json s = read_json(r.dir / "summary.json");
  const json& ref = s.at("reference");
  const auto reps = ref.at("qp_solve_ms_per_s_repetitions").get<std::vector<double>>();
  ASSERT_EQ(reps.size(), 5u);  // the CLI's default --repetitions
  EXPECT_DOUBLE_EQ(ref.at("qp_solve_ms_per_s").get<double>(), frugal::qp::median(reps));
  int rows = 0;
  for (const auto& row : read_csv((r.dir / "headline/headline.csv").string())) rows += row.at("role") == "reference";
  EXPECT_EQ(rows, 5);
  if (s.at("cheapest").is_null()) {
    EXPECT_TRUE(s.at("effort_reduction").is_null());
    EXPECT_FALSE(s.at("meets_accuracy").get<bool>());
    return;
  }
  const json& ch = s.at("cheapest");
  expect_within_table1(ch, "cheapest");
  EXPECT_TRUE(s.at("meets_accuracy").get<bool>());
  EXPECT_NEAR(s.at("effort_reduction").get<double>(),
              ref.at("qp_solve_ms_per_s").get<double>() / ch.at("qp_solve_ms_per_s").get<double>(), 1e-12);
  const RunConfig c = run_config_from_json(s.at("cheapest_config"));
  EXPECT_DOUBLE_EQ(c.controller.control_frequency_hz, ch.at("control_frequency_hz").get<double>());
  EXPECT_DOUBLE_EQ(c.controller.hand.gain, ch.at("hand_gain").get<double>());
  EXPECT_EQ(c.controller.update_ratio, ch.at("update_ratio").get<int>());
  EXPECT_EQ(read_json(r.dir / "square/summary.json").at("cheapest").at("hand_gain"), ch.at("hand_gain"));
  // The spread of the headline: medians inside their ranges, the ratio's range around its median.
  const json& qr = s.at("qp_ratio");
  EXPECT_LE(qr.at("min").get<double>(), qr.at("median").get<double>());
  EXPECT_GE(qr.at("max").get<double>(), qr.at("median").get<double>());
  EXPECT_TRUE(ch.at("binding").is_string());
  EXPECT_GT(ch.at("margins").at(ch.at("binding").get<std::string>()).get<double>(), 0);
  // The tuner's tuned.json round-trips: simulate --config runs it and it meets Table I.
  const fs::path tuned = r.dir / "cheapest/tuned.json";
  ASSERT_TRUE(fs::is_regular_file(tuned));
  EXPECT_EQ(to_json(read_run_config(tuned.string())), s.at("cheapest_config"));
  std::string out;
  ASSERT_EQ(run_frugal("simulate --config '" + tuned.string() + "' --duration 2 --out '" + (r.dir / "tuned_run").string() +
                           "' 2>&1",
                       out),
            0)
      << out;
  expect_within_table1(read_json(r.dir / "tuned_run/summary.json"), "tuned.json");
}

// The push study on the real loop, in one direction (+y, the robot's left): the reference's limit is
// found, bracketed, within a coarse factor of the capture-point bound at the torso's height, its run at
// the limit stayed up and the one above did not; without a push no inequality is active.
void check_push(const StudyAllRun& r) {
  SCOPED_TRACE("check_push");
  EXPECT_TRUE(is_png(r.dir / "push/limits.png"));
  EXPECT_TRUE(is_png(r.dir / "push/com.png"));
  const json s = read_json(r.dir / "push/summary.json");
  EXPECT_EQ(s.at("study"), "push");
  ASSERT_EQ(s.at("directions").size(), 1u);
  const json& dir = s.at("directions")[0];
  EXPECT_EQ(dir.at("name"), "+y");
  const double bound = dir.at("bound_at_push_height_Ns").get<double>();
  EXPECT_GT(bound, 5);
  ASSERT_GE(s.at("cases").size(), 1u);
  const json& ref = s.at("cases")[0];
  EXPECT_EQ(ref.at("role"), "reference");
  ASSERT_TRUE(ref.at("searched").get<bool>());
  EXPECT_DOUBLE_EQ(ref.at("unpushed_constraints").at("active_inequality_share").get<double>(), 0);
  const json& l = ref.at("limits")[0];
  EXPECT_TRUE(l.at("bracketed").get<bool>());
  const double limit = l.at("limit_impulse_Ns").get<double>();
  EXPECT_GT(limit, 0.5 * bound);
  EXPECT_LT(limit, 1.5 * bound);
  EXPECT_FALSE(l.at("at_limit").at("fell").get<bool>());
  EXPECT_GT(l.at("at_limit").at("constraints").at("active_inequality_share").get<double>(), 0);
  EXPECT_FALSE(l.at("above_limit").is_null());
  if (s.at("cases").size() > 1) EXPECT_TRUE(s.at("directions")[0].at("cheapest_over_reference").is_number());
  const std::string report = read_file((r.dir / "report.md").string());
  for (const char* part : {"## Pushes on the standing robot", "push/limits.png", "Where the constraints bind"})
    EXPECT_NE(report.find(part), std::string::npos) << part;
}

void check_composed_again_from_the_store(const StudyAllRun& r) {
  SCOPED_TRACE("check_composed_again_from_the_store");
  const json before = read_json(r.dir / "noise/summary.json");
  std::map<fs::path, fs::file_time_type> stored;
  for (const auto& e : fs::directory_iterator(r.dir / "noise/runs")) stored[e.path()] = e.last_write_time();
  ASSERT_FALSE(stored.empty());
  std::string out;
  ASSERT_EQ(run_frugal("study noise --quick --jobs 2 --no-progress --out '" + r.dir.string() + "' 2>&1", out), 0) << out;
  EXPECT_EQ(read_json(r.dir / "noise/summary.json"), before);
  // Read back, not run again: the store's files were not rewritten, and no run was added.
  std::size_t n = 0;
  for (const auto& e : fs::directory_iterator(r.dir / "noise/runs")) {
    ++n;
    EXPECT_EQ(e.last_write_time(), stored[e.path()]) << e.path();
  }
  EXPECT_EQ(n, stored.size());
}
}  // namespace

TEST(StudyAll, QuickRunOnTheClosedLoop) {
  StudyAllRun r{fs::temp_directory_path() / ("frugal_test_study_all_" + std::to_string(::getpid())), ""};
  fs::remove_all(r.dir);
  ASSERT_EQ(run_frugal("study all --quick --scenario square --jobs 2 --no-progress --push-directions +y --out '" + r.dir.string() + "' 2>&1",
                       r.out),
            0)
      << r.out;
  check_files(r);
  check_summary_structure(r);
  check_reference_meets_table1(r);
  check_headline_medians(r);
  check_push(r);
  check_composed_again_from_the_store(r);
  fs::remove_all(r.dir);
}

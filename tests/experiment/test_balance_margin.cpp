// The reference's balance margin on a robot (issue 18): a line with little margin or missed is named
// with its margin, and the margin configuration laid over the reference is measured, not asserted.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include "experiment/balance_margin.hpp"
#include "experiment/io.hpp"
#include "experiment/study_fake.hpp"

namespace fs = std::filesystem;
using namespace frugal::experiment;
using nlohmann::json;

namespace {

// The fake loop, with a robot whose CoM error is 11.3 mm under the paper's CoM weights (1000) and
// 6.2 mm under a CoM weight of 3e4 (the second robot's figures, docs/controller.md).
struct HeavyRobot {
  frugal::testing::FakeLoop fake;
  RunSummary operator()(const RunConfig& c, const std::string& dir) {
    RunSummary s = fake(c, dir);
    const double com = c.controller.com.weight_xy < 1e4 ? 11.3e-3 : 6.2e-3;
    s.com_m = {0.5 * com, com};
    s.meets_accuracy = s.meets_accuracy && com < kComThreshold_m;
    return s;
  }
};

TimedConfig timed(const RunConfig& c, const RunSummary& s, const Budget& b) {
  TimedConfig t;
  t.role = "reference";
  t.config = c;
  t.repetitions = {s};
  t.judgement = judge(b, s);
  t.margins = t.judgement.margins;
  return t;
}

}  // namespace

TEST(BalanceMargin, AMissedLineIsNamedAndTheMarginConfigurationMeasured) {
  const fs::path dir = fs::temp_directory_path() / ("frugal_test_balance_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  HeavyRobot robot;
  frugal::testing::FakeLoop unused;
  StudyOptions o = frugal::testing::quick_options(dir.string(), unused);
  o.run = [&robot](const RunConfig& c, const std::string& d) { return robot(c, d); };
  fs::create_directories(dir);
  o.margin_config = (dir / "margin.json").string();
  write_file_atomic(o.margin_config, R"({"controller": {"com": {"weight_xy": 30000, "weight_z": 30000}}})");
  const Budget budget = default_budget(Scenario::square);
  const RunConfig ref = detail::reference_config(o);
  const BalanceMargin b = check_balance_margin(o, timed(ref, robot(ref, ""), budget), budget);
  ASSERT_EQ(b.short_lines.size(), 1u);
  EXPECT_EQ(budget.thresholds[b.short_lines[0]].measure, "com_m");
  EXPECT_NEAR(b.reference_margins[b.short_lines[0]], -0.13, 1e-9);
  ASSERT_TRUE(b.with_config.has_value());
  EXPECT_DOUBLE_EQ(b.with_config->config.controller.com.weight_xy, 30000);  // laid over the reference
  EXPECT_DOUBLE_EQ(b.with_config->config.controller.control_frequency_hz, ref.controller.control_frequency_hz);
  EXPECT_TRUE(b.judgement.meets);
  EXPECT_TRUE(b.config_meets_with_margin());  // 6.2 mm: 38 % of the CoM line
  const std::string md = balance_markdown(b);
  for (const char* part : {"**com_m**", "11.3 mm", "-13 %", "6.2 mm", "38 %", "no margin on `com_m`", "misses its threshold by 13 %",
                           "margin.json"})
    EXPECT_NE(md.find(part), std::string::npos) << part << "\n" << md;
  const json j = to_json(b);
  EXPECT_EQ(j.at("short_lines"), json::array({"com_m"}));
  EXPECT_TRUE(j.at("config_meets_with_margin").get<bool>());

  // A robot with margin everywhere: nothing to fix, no run.
  frugal::testing::FakeLoop light;
  const RunConfig c = detail::reference_config(o);
  const RunSummary s = light(c, "");
  const BalanceMargin ok = check_balance_margin(o, timed(c, s, budget), budget);
  EXPECT_TRUE(ok.short_lines.empty());
  EXPECT_FALSE(ok.with_config.has_value());
  EXPECT_NE(balance_markdown(ok).find("keeps at least 20 %"), std::string::npos);

  // A missing margin configuration is said, not skipped silently.
  o.margin_config = (dir / "none.json").string();
  const BalanceMargin missing = check_balance_margin(o, timed(ref, robot(ref, ""), budget), budget);
  EXPECT_FALSE(missing.with_config.has_value());
  EXPECT_NE(balance_markdown(missing).find("none.json: no such file"), std::string::npos);
  fs::remove_all(dir);
}

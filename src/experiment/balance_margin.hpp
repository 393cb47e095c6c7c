#pragma once
// The reference's balance margin on a robot (issue 18): when the standard controller misses a line of
// the scenario's thresholds or keeps little margin on it, which line and by how much, and a
// configuration that meets it — measured on this robot by one run of the reference with that
// configuration laid over it (StudyOptions::margin_config; default the shipped
// configs/balance_margin.json, the CoM and posture weights of docs/controller.md), never asserted.
// Writes DIR/balance/runs (the run's store) and, through the report, its section.
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "experiment/study_common.hpp"
#include "experiment/study_headline.hpp"
#include "experiment/tune_budget.hpp"

namespace frugal::experiment {

// A line with less relative margin than this keeps "little margin" (a threshold met by 20 % or less).
inline constexpr double kLittleMargin = 0.2;

struct BalanceMargin {
  Budget budget;
  RunConfig reference;
  std::vector<double> reference_margins;   // per threshold: least over the headline's repetitions
  std::vector<std::size_t> short_lines;    // thresholds with a margin below kLittleMargin (missed: < 0)
  std::string config_file;                 // the configuration tried; empty when none was needed or found
  std::string config_error;                // why none was tried although a line was short
  std::optional<RunRecord> with_config;    // the reference with that configuration laid over it
  Judgement judgement;                     // with_config against the budget

  // The configuration keeps at least kLittleMargin on every line (so it fixes what was short).
  bool config_meets_with_margin() const;
};
nlohmann::json to_json(const BalanceMargin& b);   // summary.json's "balance"

// The shipped margin configuration: configs/balance_margin.json beside the models directory.
std::string default_margin_config();
// The reference's margins from the headline; when a line is short, one run with the configuration.
BalanceMargin check_balance_margin(const StudyOptions& o, const TimedConfig& reference, const Budget& budget);
// The report's section.
std::string balance_markdown(const BalanceMargin& b);

}  // namespace frugal::experiment

#include "experiment/balance_margin.hpp"

#include <fmt/format.h>

#include <cmath>
#include <filesystem>

#include "experiment/io.hpp"
#include "model/models_dir.hpp"

namespace frugal::experiment {

namespace fs = std::filesystem;
using namespace detail;
using nlohmann::json;

namespace {

const AccuracyMeasure* measure_of(Scenario s, const std::string& name) {
  for (const AccuracyMeasure& m : study_scenario(s).measures)
    if (name == m.name) return &m;
  return nullptr;
}

// The deciding value of a threshold's measure in a run (max, or min for a margin); NaN when absent.
double worst(const RunSummary& run, const Budget& b, std::size_t i) {
  const AccuracyMeasure* m = measure_of(b.scenario, b.thresholds[i].measure);
  return m ? worst_of(run, *m) : std::nan("");
}

std::string value_text(double v, const std::string& measure) {
  if (!std::isfinite(v)) return "–";
  const bool metres = measure.size() > 2 && measure.compare(measure.size() - 2, 2, "_m") == 0;
  return metres ? fmt::format("{:.3g} mm", 1e3 * v) : fmt::format("{:.3g} mrad", 1e3 * v);
}

}  // namespace

bool BalanceMargin::config_meets_with_margin() const {
  return with_config && judgement.meets && judgement.worst_margin >= kLittleMargin;
}

std::string default_margin_config() {
  return (fs::path(model::models_dir()).parent_path() / "configs" / "balance_margin.json").string();
}

BalanceMargin check_balance_margin(const StudyOptions& o, const TimedConfig& reference, const Budget& budget) {
  BalanceMargin b;
  b.budget = budget;
  b.reference = reference.config;
  b.reference_margins = reference.margins;
  for (std::size_t i = 0; i < budget.thresholds.size() && i < reference.margins.size(); ++i)
    if (!(reference.margins[i] >= kLittleMargin)) b.short_lines.push_back(i);
  // A reference that fell or failed a QP has no margins worth a line: its failure says it.
  if (b.short_lines.empty() && reference.meets_accuracy()) return b;
  const std::string file = o.margin_config.empty() ? default_margin_config() : o.margin_config;
  if (!fs::is_regular_file(file)) {
    b.config_error = file + ": no such file (a margin configuration: --margin-config FILE)";
    return b;
  }
  try {
    json j = to_json(reference.config);
    j.merge_patch(json::parse(read_file(file)));
    RunConfig c = run_config_from_json(j);
    c.record_qp_dir.clear();
    const RunStore store((fs::path(study_dir(o, "balance")) / "runs").string());
    b.with_config = run_configs(o, store, {c}, "balance margin").front();
    b.judgement = judge(budget, b.with_config->run);
    b.config_file = file;
  } catch (const std::exception& e) {
    b.config_error = fmt::format("{}: {}", file, e.what());
  }
  return b;
}

json to_json(const BalanceMargin& b) {
  json margins = json::object(), short_lines = json::array(), with = json::object();
  for (std::size_t i = 0; i < b.budget.thresholds.size() && i < b.reference_margins.size(); ++i)
    margins[b.budget.thresholds[i].measure] = nan_to_null(b.reference_margins[i]);
  for (std::size_t i : b.short_lines) short_lines.push_back(b.budget.thresholds[i].measure);
  if (b.with_config)
    for (std::size_t i = 0; i < b.budget.thresholds.size() && i < b.judgement.margins.size(); ++i)
      with[b.budget.thresholds[i].measure] = nan_to_null(b.judgement.margins[i]);
  return {{"little_margin", kLittleMargin},
          {"reference_margins", margins},
          {"short_lines", short_lines},
          {"config", b.config_file.empty() ? json(nullptr) : json(b.config_file)},
          {"config_error", b.config_error.empty() ? json(nullptr) : json(b.config_error)},
          {"config_margins", b.with_config ? with : json(nullptr)},
          {"config_meets", b.with_config ? json(b.judgement.meets) : json(nullptr)},
          {"config_meets_with_margin", b.config_meets_with_margin()}};
}

std::string balance_markdown(const BalanceMargin& b) {
  const StudyScenario& sc = study_scenario(b.budget.scenario);
  std::string s = "## Balance margin of the reference on this robot\n\n";
  if (b.short_lines.empty() && b.config_error.empty() && !b.with_config)
    return s + fmt::format("The reference ({}) keeps at least {:.0f} % of every {} threshold on this robot (least margin "
                           "over the headline's repetitions).\n\n",
                           describe(b.reference), 100 * kLittleMargin, sc.thresholds_name);
  s += fmt::format("The reference ({}, the paper's weights) keeps less than {:.0f} % margin on a line of {} on this "
                   "robot, or misses it:\n\n",
                   describe(b.reference), 100 * kLittleMargin, sc.thresholds_name);
  s += "| line | threshold | reference: worst | margin | with the margin configuration: worst | margin |\n"
       "|---|---|---|---|---|---|\n";
  for (std::size_t i = 0; i < b.budget.thresholds.size() && i < b.reference_margins.size(); ++i) {
    const BudgetThreshold& t = b.budget.thresholds[i];
    const bool short_line = std::find(b.short_lines.begin(), b.short_lines.end(), i) != b.short_lines.end();
    // The reference's worst value back from its margin: max = (1 − margin) · threshold (min: (1 + margin) ·).
    const double m = b.reference_margins[i];
    const double ref_worst = t.lower_bound ? t.threshold + m * std::abs(t.threshold) : t.threshold * (1 - m);
    std::string with = "– | –";
    if (b.with_config)
      with = fmt::format("{} | {:.0f} %", value_text(worst(b.with_config->run, b.budget, i), t.measure),
                         100 * b.judgement.margins[i]);
    s += fmt::format("| {}{}{} | {} {} | {} | {} | {} |\n", short_line ? "**" : "", t.measure, short_line ? "**" : "",
                     t.lower_bound ? "min >" : "max <", value_text(t.threshold, t.measure), value_text(ref_worst, t.measure),
                     std::isfinite(m) ? fmt::format("{:.0f} %", 100 * m) : "–", with);
  }
  s += "\n";
  for (std::size_t i : b.short_lines) {
    const double m = b.reference_margins[i];
    const BudgetThreshold& t = b.budget.thresholds[i];
    s += std::isfinite(m) && m < 0
             ? fmt::format("- the paper's weights leave no margin on `{}`: it misses its threshold by {:.0f} %\n", t.measure,
                           -100 * m)
             : fmt::format("- `{}` keeps only {:.0f} % of its threshold\n", t.measure, std::isfinite(m) ? 100 * m : 0.0);
  }
  if (b.with_config) {
    s += fmt::format("\nThe weights that do: `{}` laid over the reference (`frugal simulate --robot {} --config {}`), one "
                     "run of {:g} s on this robot: {}; least margin {:.0f} % ({}).\n\n",
                     b.config_file, b.reference.robot.empty() ? "ROBOT" : b.reference.robot, b.config_file,
                     b.with_config->config.duration_s,
                     b.config_meets_with_margin()
                         ? fmt::format("every line with at least {:.0f} % margin", 100 * kLittleMargin)
                     : b.judgement.meets ? std::string("meets every line, some with little margin")
                                         : "does NOT meet: " + b.judgement.failure,
                     100 * b.judgement.worst_margin,
                     b.judgement.binding >= 0 ? b.budget.thresholds[static_cast<std::size_t>(b.judgement.binding)].measure
                                              : std::string("–"));
  } else {
    s += "\nNo margin configuration was measured: " + b.config_error + "\n\n";
  }
  return s;
}

}  // namespace frugal::experiment

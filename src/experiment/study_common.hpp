#pragma once
// What the studies share: a run with its configuration (RunRecord), Table I's measures as a list, and
// (in detail) each study's store and batch, the standard configurations, the per-run CSV columns and
// the file writers.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "experiment/parallel.hpp"
#include "experiment/plot.hpp"
#include "experiment/run.hpp"
#include "experiment/schema.hpp"
#include "experiment/study_options.hpp"
#include "experiment/study_scenario.hpp"
#include "experiment/table.hpp"

namespace frugal::experiment {

// One finished run and the configuration it ran.
struct RunRecord {
  RunConfig config;
  RunSummary run;
};
// The per-run layout of the study summaries: the swept parameters, the outcome, the scenario's errors
// {mean, max} ({mean, min} for a margin) and the effort.
nlohmann::json to_json(const RunRecord& r);

// "50 Hz, k = 1150, r = 5, warm start": a configuration's swept parameters, for labels and tables
// (k: the scenario's tracked gain, study_scenario.hpp).
std::string describe(const RunConfig& c, const char* warm = ", warm start");
// The standard controller's, "200 Hz, k = 18000, r = 1".
std::string describe_standard();

// A scenario's accuracy measures (study_scenario.hpp; the square's: Table I's four).
const std::vector<AccuracyMeasure>& accuracy_measures(Scenario s = Scenario::square);

namespace detail {

// DIR/<name> for the square, DIR/<scenario>/<name> for another scenario (o.base.scenario).
std::string study_dir(const StudyOptions& o, const std::string& name);
// DIR/<name>/runs, reading also the other studies' runs of the same DIR (shared configurations run once).
RunStore store_for(const StudyOptions& o, const std::string& name);
RunFunction runner(const StudyOptions& o);
// A run of the options' scenario (o.base.scenario) with its tracked task's gain k.
RunConfig make_config(const StudyOptions& o, double f_hz, double k, int r, bool warm, double noise, std::uint64_t seed);
// The standard controller on the solver's cold path: 200 Hz, the scenario's standard gain (the square:
// k = 18000), r = 1, no warm start, default settings.
RunConfig reference_config(const StudyOptions& o);

// How the study's batches run: its jobs, progress and shard.
BatchOptions batch_options(const StudyOptions& o, const std::string& label);
std::vector<RunSummary> batch(const StudyOptions& o, const RunStore& store, const std::vector<RunJob>& jobs,
                              const std::string& label);
// The configurations' runs, from the store or executed, in order.
std::vector<RunRecord> run_configs(const StudyOptions& o, const RunStore& store, const std::vector<RunConfig>& configs,
                                   const std::string& label);

// The per-run CSV columns (configuration, outcome, the scenario's errors, effort) and their cells.
const std::vector<std::string>& run_columns(Scenario s = Scenario::square);
void add_run_cells(Table& t, const RunRecord& r);
std::vector<std::string> with_run_columns(std::vector<std::string> first, Scenario s = Scenario::square);
// 1-based gnuplot column of a table column; throws when absent (a typo in a figure is a bug).
int col(const Table& t, const std::string& name);

// A study as the CLI runs it: the result from its runs (stored or executed), then its files.
template <class Measure, class Write>
auto measure_and_write(const StudyOptions& o, Measure&& measure, Write&& write) {
  auto r = measure(o);
  write(o, r);
  return r;
}

// One row of panels, 600 × 560 px each (Figs. 3–5).
Figure panel_row(const std::string& title, std::vector<Panel> panels);

void write_text(const std::string& path, const std::string& text);
void write_json(const std::string& path, const nlohmann::json& j);
// DIR/summary.json of a study: j with "schema": study_schema(study) (docs/outputs.md).
void write_summary(const std::string& dir, const std::string& study, nlohmann::json j);
nlohmann::json nan_to_null(double x);
void log_line(const StudyOptions& o, const std::string& text);

}  // namespace detail
}  // namespace frugal::experiment

#pragma once
// Helpers shared by the study translation units (not part of the public interface).
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "experiment/parallel.hpp"
#include "experiment/plot.hpp"
#include "experiment/report.hpp"
#include "experiment/study.hpp"

namespace frugal::experiment::detail {

const std::vector<std::string>& study_names();
// 1-based gnuplot column of a table column; throws when absent (a typo in a figure is a bug).
int col(const Table& t, const std::string& name);
std::string study_dir(const StudyOptions& o, const std::string& name);
// DIR/<name>/runs, reading also the other studies' runs of the same DIR (shared configurations run once).
RunStore store_for(const StudyOptions& o, const std::string& name);
RunFunction runner(const StudyOptions& o);
RunConfig make_config(const StudyOptions& o, double f_hz, double k, int r, bool warm, double noise, std::uint64_t seed);
// The standard controller on the solver's cold path: 200 Hz, k = 18000, r = 1, no warm start, default settings.
RunConfig reference_config(const StudyOptions& o);

std::vector<RunSummary> batch(const StudyOptions& o, const RunStore& store, const std::vector<RunJob>& jobs,
                              const std::string& label);
std::vector<RunSummary> batch(const StudyOptions& o, const RunStore& store, const std::vector<RunConfig>& configs,
                              const std::string& label);

// The per-run CSV columns (configuration, outcome, the four errors, effort) and their cells.
const std::vector<std::string>& run_columns();
void add_run_cells(Table& t, const RunConfig& c, const RunSummary& s);
std::vector<std::string> with_run_columns(std::vector<std::string> first);
nlohmann::json run_json(const RunConfig& c, const RunSummary& s);

void write_text(const std::string& path, const std::string& text);
void write_json(const std::string& path, const nlohmann::json& j);
std::string figure(const Figure& fig, const std::string& dir, const std::string& name);
double median(std::vector<double> v);
nlohmann::json nan_to_null(double x);
void log_line(const StudyOptions& o, const std::string& text);

// Adaptive r sweeps at fixed (f, k, warm start): r = 1, 2, … in chunks, all sweeps of a call advancing
// together (so the pool stays busy), each stopping a few points after its rule first fails.
enum class SweepRule { FivePercent, TableI };
struct SweepSpec {
  RunConfig base;    // update_ratio is overwritten
  int r_max = 40;
};
struct SweepResult {
  RunConfig base;
  std::vector<RunConfig> configs;     // r ascending
  std::vector<RunSummary> runs;
  RatioChoice choice;                 // by the 5 % rule
  int highest_meeting_r = 0;          // highest r with every r' ≤ r meeting Table I (0: none)
};
std::vector<SweepResult> sweep_ratios(const StudyOptions& o, const RunStore& store, const std::vector<SweepSpec>& specs,
                                      SweepRule rule, const std::string& label);

}  // namespace frugal::experiment::detail

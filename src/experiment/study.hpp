#pragma once
// frugal::experiment — the paper's sections III–IV as studies over many closed-loop runs:
//   noise      (Fig. 3)     errors against the noise level I_σ added to the QP solution
//   ratio      (Fig. 4)     hand errors and QP effort against the matrix update ratio r at 200 Hz
//   frequency  (Table III, Fig. 5)  per control frequency: the hand gain (Table III's and a searched
//                            one) and the highest r by the 5 % rule
//   square     (Fig. 6)     the hand's path in the y–z plane, reference against the cheapest case
//   all        everything, the search for the cheapest configuration meeting Table I, a sequential
//              re-measurement of its effort against the reference, DIR/report.md and DIR/summary.json
// Every study writes DIR/<study>/{*.csv, *.dat, *.gp, *.png, summary.json} and keeps each finished run
// in DIR/<study>/runs/<key>.json, so an interrupted study resumes without redoing finished runs.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "experiment/parallel.hpp"
#include "experiment/run.hpp"

namespace frugal::experiment {

enum class StudyKind { Noise, Ratio, Frequency, Square, All };
// Throws std::invalid_argument listing the valid names.
StudyKind parse_study_kind(const std::string& name);
std::string to_string(StudyKind kind);

struct StudyOptions {
  std::string out_dir;          // DIR; studies write DIR/<study>/
  int jobs = default_jobs();    // parallel runs (≥ 1)
  bool quick = false;           // few points per sweep (tests, smoke runs)
  int seeds = 5;                // noise study: seeds per noise level (≥ 1)
  double duration_s = 8.0;      // simulated seconds per run (two laps of the square)
  std::string robot;            // robot description; empty: the default humanoid
  bool progress = true;         // progress bar / lines on stderr
  int timing_repetitions = 5;   // headline: sequential, interleaved re-measurements of each configuration
  int max_update_ratio = 40;    // upper end of the r sweeps
  bool render_snapshot = true;  // square: also a robot snapshot with the square (sim::render_png, EGL)
  RunFunction run;              // empty: run_simulation (the CLI never sets it; tests inject fakes)
};
// Throws std::invalid_argument with a clear message (empty out_dir, jobs < 1, seeds < 1, ...).
void validate(const StudyOptions& options);

// ---- pure rules (unit-tested on known inputs) ---------------------------------------------------

// One point of an update-ratio sweep at fixed f and k.
struct RatioPoint {
  int r = 1;
  double hand_position_max_m = 0, hand_orientation_max_rad = 0;
  bool valid = true;            // false when the robot fell or a QP failed: such a run never qualifies
};
RatioPoint ratio_point(const RunSummary& s);

struct RatioChoice {
  // The answer: the highest r such that every swept r' ≤ r stays within the tolerance (the paper's
  // "up to r = 22 … no visible effects"); an isolated good r after a violation does not count, since
  // it is luck of the square's phase, not a safe operating point. 0 when r = 1 itself is invalid/missing.
  int r = 0;
  int highest_r = 0;            // the highest r within the tolerance anywhere in the sweep (reported)
  int first_violation = 0;      // the smallest swept r outside the tolerance; 0 when none
  double limit_position_m = 0, limit_orientation_rad = 0;  // (1 + tolerance) × the r = 1 maxima
};
// Points may come in any order; r = 1 must be among them (else r = 0). Duplicated r: throws.
RatioChoice choose_update_ratio(std::vector<RatioPoint> points, double tolerance = 0.05);

// Levels ascending; pass[i] says whether level i met the criterion in every seed. Returns the largest
// level such that it and every smaller level pass; NaN when the smallest level fails.
double largest_passing_level(const std::vector<double>& levels, const std::vector<bool>& pass);

// Gain-search objective: the larger of the hand position and orientation maxima, each relative to its
// Table I threshold; +inf when the robot fell or a QP failed.
double tracking_cost(const RunSummary& s);

// Table III of the paper (f [Hz] -> k [1/s²], r).
struct PaperRow { double f_hz, k, r, f_u_hz; };
const std::vector<PaperRow>& paper_table3();

// Rounds to 3 significant digits (clean, reproducible gains in keys and tables).
double round_sig3(double x);

// ---- the studies: each writes its directory and returns its summary.json content -----------------
nlohmann::json run_noise_study(const StudyOptions& options);
nlohmann::json run_ratio_study(const StudyOptions& options);
nlohmann::json run_frequency_study(const StudyOptions& options);
// The search for the cheapest configuration meeting all four Table I thresholds (DIR/cheapest/).
// Uses the frequency study's gains (running it first when DIR/frequency/summary.json is missing).
nlohmann::json run_cheapest_search(const StudyOptions& options);
// Sequential (one job), interleaved re-measurement of the reference and the best candidates of the
// cheapest search; never cached (DIR/headline/). Writes nothing outside DIR/headline.
nlohmann::json run_headline(const StudyOptions& options, const nlohmann::json& cheapest);
// Fig. 6 from the reference and the given cheapest configuration (a RunConfig as JSON); when null,
// takes DIR/summary.json's or runs the cheapest search.
nlohmann::json run_square_study(const StudyOptions& options, const nlohmann::json& cheapest_config = nullptr);
// Everything, then DIR/report.md and DIR/summary.json (returned).
nlohmann::json run_all_studies(const StudyOptions& options);

// Dispatches on the kind; returns the study's summary.
nlohmann::json run_study(StudyKind kind, const StudyOptions& options);

}  // namespace frugal::experiment

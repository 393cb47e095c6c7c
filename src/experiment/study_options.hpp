#pragma once
// What every study takes: where it writes, how many runs at once, how long each run is, how far the
// sweeps go. A study is a set of independent closed-loop runs, kept one file each in its store
// (DIR/<study>/runs/<key>.json) as soon as they finish, and a composition step that turns the runs into
// typed results, tables, figures and DIR/<study>/summary.json; so an interrupted study resumes and a
// finished one is composed again without running anything.
#include <string>

#include "experiment/parallel.hpp"

namespace frugal::experiment {

struct StudyOptions {
  std::string out_dir;          // DIR; studies write DIR/<study>/
  int jobs = default_jobs();    // parallel runs (≥ 1)
  bool quick = false;           // few points per sweep (tests, smoke runs)
  int seeds = 5;                // noise study: seeds per noise level (≥ 1)
  double duration_s = 8.0;      // simulated seconds per run (two laps of the square)
  std::string robot;            // robot description; empty: the default humanoid
  // What every run starts from (study --config): its controller weights and gains, square, physics.
  // Each study then sets the frequency, hand gain, update ratio, warm start, noise, seed, duration and
  // robot itself; the default is the paper's controller (Table II).
  RunConfig base;
  bool progress = true;         // progress bar / lines on stderr
  int timing_repetitions = 5;   // headline: sequential, interleaved re-measurements of each configuration
  int max_update_ratio = 40;    // upper end of the r sweeps
  bool render_snapshot = true;  // square: also a robot snapshot with the square (sim::render_png, EGL)
  RunFunction run;              // empty: run_simulation (the CLI never sets it; tests inject fakes)
};
// Throws std::invalid_argument with a clear message (empty out_dir, jobs < 1, seeds < 1, ...).
void validate(const StudyOptions& options);

}  // namespace frugal::experiment

#pragma once
// What every study takes: where it writes, how many runs at once, how long each run is, how far the
// sweeps go. A study is a set of independent closed-loop runs, kept one file each in its store
// (DIR/<study>/runs/<key>.json) as soon as they finish, and a composition step that turns the runs into
// typed results, tables, figures and DIR/<study>/summary.json; so an interrupted study resumes and a
// finished one is composed again without running anything.
#include <string>
#include <vector>

#include "experiment/parallel.hpp"

namespace frugal::experiment {

// The push study's (study_push.hpp): horizontal pushes on the torso, in the world frame.
struct PushStudyOptions {
  // The scenario the pushed robot runs: "square" (standing on both feet, the hand on its square) or
  // "walk" (mid-step: the push in a single support, the bound from the stance sole; study_push.hpp).
  // The study's options' scenario (StudyOptions::base.scenario) must be the same.
  std::string scenario = "square";
  double start_s = 1.0;         // when the push starts in the scenario [s] (the walk: see walk_push_start_s)
  double duration_s = 0.2;      // push duration T [s]: constant force F, impulse J = F·T
  double recovery_s = 3.0;      // after the push: a survived run did not fall and is back at rest at its end [s]
  double resolution = 0.02;     // the bisection stops when its bracket is narrower than this × its lower end
  std::vector<std::string> directions = {"+x", "-x", "+y", "-y"};   // forward, backward, left, right
  std::vector<double> check_fractions = {0.5, 0.75, 0.9};           // monotonicity checks at these × the limit
  // --quick: a 10 % bracket, one check, 2.5 s of recovery (a robot pushed near its limit is still
  // moving back 1.5 s after the push).
  static PushStudyOptions quick_defaults();
};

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
  PushStudyOptions push;        // push study
  // study all: after the square's studies, the walk's noise, ratio and frequency studies in DIR/walk/
  // (study_all.hpp); the CLI's `study all --scenario square` turns them off.
  bool all_walk = true;
  // study all: the configuration laid over the reference when it keeps little margin on a line of
  // Table I (balance_margin.hpp); empty: the shipped configs/balance_margin.json.
  std::string margin_config;
  RunFunction run;              // empty: run_simulation (the CLI never sets it; tests inject fakes)
  // --shard I/N: execute only this share's runs (shard.hpp, docs/studies_at_scale.md); with
  // shard_wait_poll_s > 0, wait for the other shares' runs a batch needs instead of stopping.
  Shard shard;
  double shard_wait_poll_s = 0;
};
// Throws std::invalid_argument with a clear message (empty out_dir, jobs < 1, seeds < 1, ...).
void validate(const StudyOptions& options);

}  // namespace frugal::experiment

#pragma once
// The noise study (paper Fig. 3): the scenario's errors (the square: Table I's four) against the
// amplitude I_σ of a uniform noise U(−I_σ, I_σ) added to every component of the QP solution, at the
// standard controller (200 Hz, the scenario's standard gain, r = 1), over several seeds per level. Writes DIR/noise/{noise.csv,
// noise_runs.csv, noise.dat, noise.gp, noise.png, summary.json}.
#include <cstdint>
#include <nlohmann/json.hpp>
#include <vector>

#include "experiment/study_common.hpp"

namespace frugal::experiment {

// One measure at one level, over the seeds.
struct NoiseStats {
  // Of the runs that stayed up: the mean of the run means, and the min, median and max of the run
  // maxima (of a margin: of the run minima). NaN when every run fell.
  double mean_of_means, max_min, max_median, max_max;
  bool meets = false;   // every run stood, without a QP failure, meeting the scenario's threshold
};

struct NoiseLevel {
  double noise = 0;                 // I_σ [-]
  int runs = 0, fallen = 0, qp_failures = 0;
  std::vector<NoiseStats> measures; // in the scenario's accuracy_measures() order
  bool all_meet = false;            // all the scenario's measures meet
};

struct NoiseResult {
  Scenario scenario = Scenario::square;
  RunConfig reference;              // the configuration at I_σ = 0
  std::vector<double> levels;       // ascending, 0 first
  int seeds = 0;
  double duration_s = 0;
  std::vector<RunRecord> runs;      // level by level (one run at I_σ = 0, which is deterministic)
  std::vector<NoiseLevel> per_level;
  // Per measure, the largest level such that it and every smaller level meet (NaN: not even 0).
  std::vector<double> largest;      // in the scenario's accuracy_measures() order
  double largest_all = 0;           // the same for all the measures together
};
nlohmann::json to_json(const NoiseResult& r);   // DIR/noise/summary.json

std::vector<double> noise_levels(const StudyOptions& o);
// The study's runs: every level × seed (I_σ = 0 once).
std::vector<RunConfig> noise_configs(const StudyOptions& o);
// The result from the finished runs of noise_configs (any order).
NoiseResult compose_noise(const StudyOptions& o, const std::vector<RunRecord>& runs);
// Runs what the store does not hold yet, then composes.
NoiseResult measure_noise(const StudyOptions& o);
void write_noise(const StudyOptions& o, const NoiseResult& r);
NoiseResult run_noise_study(const StudyOptions& o);   // measure_noise, then write_noise

}  // namespace frugal::experiment

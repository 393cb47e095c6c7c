#pragma once
// `frugal study all`: every study in turn — noise, ratio, frequency, the cheapest search, the
// sequential headline of its candidates, the square and the pushes of the headline's cheapest case — then
// DIR/summary.json and DIR/report.md.
#include <ctime>
#include <nlohmann/json.hpp>

#include "experiment/machine.hpp"
#include "experiment/study_cheapest.hpp"
#include "experiment/study_frequency.hpp"
#include "experiment/study_headline.hpp"
#include "experiment/study_noise.hpp"
#include "experiment/study_push.hpp"
#include "experiment/study_ratio.hpp"
#include "experiment/study_square.hpp"

namespace frugal::experiment {

struct AllResult {
  StudyOptions options;
  NoiseResult noise;
  RatioResult ratio;
  FrequencyResult frequency;
  CheapestResult cheapest;
  HeadlineResult headline;
  SquareResult square;
  PushResult push;
  double wall_time_s = 0;
  std::time_t finished = 0;
  MachineInfo machine;

  // The headline's cheapest case meets Table I, and so does the reference.
  bool meets_accuracy() const;
};
nlohmann::json to_json(const AllResult& r);   // DIR/summary.json

AllResult run_all_studies(const StudyOptions& o);   // also writes DIR/report.md

}  // namespace frugal::experiment

#pragma once
// The frequency study (paper Table III, Fig. 5): per control frequency of Table III, the tracked task's
// gain (study_scenario.hpp: the square's hand, the walk's swing feet) searched at r = 1 around the
// scenario's centre (the square: Table III's), and for that gain and the searched one the highest r by
// the 5 % rule; the standard point (200 Hz, r = 1) for comparison. Writes DIR/frequency/
// {table3.csv, gain_search.csv, ratio_sweeps.csv, frequency.csv, *.dat, *.gp, frequency.png,
// gain_search.png, summary.json}.
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "experiment/paper.hpp"
#include "experiment/study_common.hpp"
#include "experiment/study_gains.hpp"
#include "experiment/study_sweep.hpp"

namespace frugal::experiment {

struct FrequencyPoint {
  double f_hz = 0;
  GainSearch gains;                        // at r = 1, centered on the scenario's gain_center (Table III's)
  SweepResult table_gain;                  // r swept with that centre gain
  std::optional<SweepResult> tuned_gain;   // and with the searched one, when the search moved it
  std::optional<paper::Table3Row> paper;   // the square's Table III row

  const SweepResult& tuned() const { return tuned_gain ? *tuned_gain : table_gain; }
};

struct FrequencyResult {
  Scenario scenario = Scenario::square;
  bool quick = false;
  double duration_s = 0;
  std::string robot;
  int max_update_ratio = 0;
  std::vector<FrequencyPoint> points;      // Table III's frequencies, descending
  RunRecord standard;                      // 200 Hz, k = 18000, r = 1

  Table table3() const;                    // frugal's Table III beside the paper's
};
nlohmann::json to_json(const FrequencyResult& r);   // DIR/frequency/summary.json

FrequencyResult measure_frequency(const StudyOptions& o);
void write_frequency(const StudyOptions& o, const FrequencyResult& r);
FrequencyResult run_frequency_study(const StudyOptions& o);

}  // namespace frugal::experiment

#pragma once
// The search for the cheapest configuration meeting all four Table I thresholds, beyond the paper:
// the frequency study's feasible frequencies plus lower ones (gain searched at r = 1), r swept up to
// the largest value meeting Table I at the low frequencies, again with a softer gain, then warm start.
// Effort here comes from parallel runs; the headline re-measures the best candidates sequentially.
// Writes DIR/cheapest/{candidates.csv, summary.json}.
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "experiment/study_frequency.hpp"
#include "experiment/study_sweep.hpp"

namespace frugal::experiment {

struct FrequencyGain {
  double f_hz = 0, hand_gain = 0;
};

struct CheapestResult {
  bool quick = false;
  double duration_s = 0;
  std::vector<FrequencyGain> feasible;    // frequencies whose searched gain meets Table I at r = 1, ascending
  std::vector<GainSearch> extra;          // the gain searches at frequencies below Table III's
  std::vector<SweepResult> sweeps;        // r sweeps (Table I rule), softer-gain ones last
  std::vector<RunRecord> warm;            // warm-start runs at and just below each sweep's highest r
  std::vector<RunRecord> meeting;         // every run above meeting Table I, least QP effort first
  std::vector<RunRecord> candidates;      // the best few for the headline, at most two per frequency

  const RunRecord* best() const { return candidates.empty() ? nullptr : &candidates.front(); }
};
nlohmann::json to_json(const CheapestResult& r);   // DIR/cheapest/summary.json

// Builds on the frequency study's gains.
CheapestResult measure_cheapest(const StudyOptions& o, const FrequencyResult& frequency);
void write_cheapest(const StudyOptions& o, const CheapestResult& r);
CheapestResult run_cheapest_search(const StudyOptions& o, const FrequencyResult& frequency);
// Runs (or composes from its store) the frequency study first.
CheapestResult run_cheapest_search(const StudyOptions& o);

// The cheapest configuration for a study that needs one and was given none, and where it came from
// (source): DIR/summary.json's (`study all`, the headline's sequential pick), else DIR/cheapest/
// summary.json's best (a file written with another --quick is skipped), else the cheapest search's
// best (run or composed from its store). nullopt (source "none") when no configuration met Table I.
std::optional<RunConfig> find_cheapest_config(const StudyOptions& o, std::string& source);

}  // namespace frugal::experiment

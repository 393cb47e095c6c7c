#pragma once
// frugal::experiment — the paper's sections III–IV as studies over many closed-loop runs, one file each:
//   noise      (study_noise.hpp, Fig. 3)      errors against the noise level I_σ added to the QP solution
//   ratio      (study_ratio.hpp, Fig. 4)      hand errors and QP effort against the update ratio r at 200 Hz
//   frequency  (study_frequency.hpp, Table III, Fig. 5)  per control frequency: the hand gain (Table III's
//              and a searched one) and the highest r by the 5 % rule
//   cheapest   (study_cheapest.hpp)           the cheapest configuration meeting Table I, from parallel runs
//   headline   (study_headline.hpp)           its effort against the reference, re-measured sequentially
//   square     (study_square.hpp, Fig. 6)     the hand's path, reference against the cheapest case
//   push       (study_push.hpp)               the largest push on the torso survived, per direction,
//              reference and cheapest case, beside the capture-point bound of the support polygon
//   gait       (study_gait.hpp)               the walk's figures: CoM and ZMP from above, feet, a step
//   all        (study_all.hpp, report.hpp)    everything, DIR/summary.json and DIR/report.md
// Each returns its typed result (with to_json) and writes DIR/<study>/{*.csv, *.dat, *.gp, *.png,
// summary.json}; finished runs stay in DIR/<study>/runs/<key>.json, so an interrupted study resumes
// without redoing them. The paper's numbers are in paper.hpp, the decision rules in study_rules.hpp.
#include <nlohmann/json.hpp>
#include <string>

#include "experiment/study_all.hpp"
#include "experiment/study_options.hpp"
#include "experiment/study_push.hpp"
#include "experiment/study_rules.hpp"
#include "experiment/shard.hpp"

namespace frugal::experiment {

enum class StudyKind { Noise, Ratio, Frequency, Cheapest, Headline, Square, Push, Gait, All };
// Throws std::invalid_argument listing the valid names.
StudyKind parse_study_kind(const std::string& name);
std::string to_string(StudyKind kind);
// "noise, ratio, frequency, cheapest, headline, square, push, gait, all"
std::string study_kind_names(const char* separator = ", ");

// Dispatches on the kind; returns the study's summary (its summary.json content).
nlohmann::json run_study(StudyKind kind, const StudyOptions& options);

}  // namespace frugal::experiment

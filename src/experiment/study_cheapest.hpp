#pragma once
// The cheapest configuration meeting the scenario's accuracy thresholds (Table I for the square): the
// tuner (tune.hpp) over the levers of today with the scenario's own budget, its finalists re-measured
// sequentially with the reference (the headline). Writes DIR/cheapest/{tuned.json, summary.json,
// candidates.csv, pareto.png} and DIR/headline/.
#include <optional>
#include <string>

#include "experiment/tune.hpp"

namespace frugal::experiment {

using CheapestResult = TuneResult;

CheapestResult run_cheapest_search(const StudyOptions& o);

// The cheapest configuration for a study that needs one and was given none, and where it came from
// (source): DIR/summary.json's (`study all`, the headline's sequential pick), else DIR/cheapest/
// summary.json's (a file written with another --quick is skipped), else the tuner's (run or composed
// from its store). nullopt (source "none") when no configuration met the thresholds.
std::optional<RunConfig> find_cheapest_config(const StudyOptions& o, std::string& source);

}  // namespace frugal::experiment

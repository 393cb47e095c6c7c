#pragma once
// The square study (paper Fig. 6): the left hand's path in the y–z plane and its position error over
// time, for the reference and for the cheapest configuration, plus a rendered snapshot of the robot
// with the square. Writes DIR/square/{reference/, cheapest/ (each trajectory.csv, summary.json),
// reference.dat, cheapest.dat, square.gp, square.png, snapshot.png, summary.json}.
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "experiment/study_common.hpp"

namespace frugal::experiment {

struct SquareResult {
  std::string cheapest_source;        // where the cheapest configuration came from
  RunRecord reference;
  std::optional<RunRecord> cheapest;  // none when no configuration met Table I
  std::optional<std::string> snapshot;  // "square/snapshot.png" when rendered
  std::string snapshot_error;         // why it was not, when it was asked for
};
nlohmann::json to_json(const SquareResult& r);   // DIR/square/summary.json

// With the given cheapest configuration ("given"); without one, DIR/summary.json's (of `study all`),
// else the cheapest search's best by parallel-run effort.
SquareResult run_square_study(const StudyOptions& o, std::optional<RunConfig> cheapest = std::nullopt);

}  // namespace frugal::experiment

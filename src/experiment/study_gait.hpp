#pragma once
// The walk's figures (beyond the paper; the walk's counterpart of Fig. 6), from the walk's reference
// run (200 Hz, r = 1, the scenario's standard gain):
//   top.png    the CoM (measured and the preview reference) and the ZMP (measured from the contact
//              forces, and the plan's) seen from above, over the support polygons: the sole of each
//              footprint the robot stood on
//   feet.png   both feet's heights against time with the swing reference, and the measured normal forces
//   step.png   a rendered snapshot sequence of the first step, lift-off to touch-down (sim::render_png_sequence)
// The errors against r and f are the walk's ratio and frequency figures (DIR/walk/ratio, DIR/walk/frequency).
// Writes DIR/walk/gait/{reference/ (trajectory.csv, summary.json), footprints.dat, walk.dat, top.gp,
// top.png, feet.gp, feet.png, step.png, summary.json}.
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "experiment/study_common.hpp"

namespace frugal::experiment {

struct GaitResult {
  RunRecord reference;
  int footprints = 0;                    // distinct soles drawn
  std::vector<double> frame_times_s;     // of step.png's frames
  std::optional<std::string> snapshot;   // "walk/gait/step.png" when rendered
  std::string snapshot_error;            // why it was not, when it was asked for
};
nlohmann::json to_json(const GaitResult& r);   // DIR/walk/gait/summary.json

// o: a walk's options (scenario_options(…, Scenario::walk)); throws std::invalid_argument otherwise.
GaitResult run_gait_study(const StudyOptions& o);

}  // namespace frugal::experiment

#pragma once
// The schema names of the summary files, in their "schema" field (docs/outputs.md lists every field).
// The version goes up when a field is renamed, removed or changes its meaning or unit; a new field
// keeps it (readers ignore what they do not know). tests/experiment/test_outputs_doc.cpp keeps
// docs/outputs.md and the written fields the same.
#include <string>

namespace frugal::experiment {

// OUT/summary.json of `frugal simulate` (both scenarios; "scenario" says which).
inline constexpr const char* kSimulateSchema = "frugal-simulate/1";
inline constexpr int kStudySchemaVersion = 1;
// DIR/<study>/summary.json ("frugal-study-ratio/1"), DIR/summary.json of `all` ("frugal-study-all/1").
inline std::string study_schema(const std::string& study) {
  return "frugal-study-" + study + "/" + std::to_string(kStudySchemaVersion);
}

}  // namespace frugal::experiment

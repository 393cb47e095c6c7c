#pragma once
// DIR/report.md of `frugal study all`: the headline beside the paper's, then one section per study
// with its figure, its findings beside the paper's and the files that hold its data.
#include <string>

#include "experiment/study_all.hpp"

namespace frugal::experiment {

std::string report_markdown(const AllResult& r);

}  // namespace frugal::experiment

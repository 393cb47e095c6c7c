#pragma once
// Helpers of the tests that load broken descriptions: the problems Model::load reports, and lookups.
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "model/model.hpp"

namespace frugal::model::testing {

inline std::string read_text(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// The problems Model::load reports for the description (none if it loads).
inline std::vector<DescriptionProblem> load_problems(const std::string& path) {
  try {
    Model::load(path);
  } catch (const DescriptionError& e) {
    return e.problems();
  }
  return {};
}

// The problem of `field` whose message contains `needle`, or nullptr.
inline const DescriptionProblem* find(const std::vector<DescriptionProblem>& problems, const std::string& field,
                                      const std::string& needle) {
  for (const auto& p : problems)
    if (p.field == field && p.message.find(needle) != std::string::npos) return &p;
  return nullptr;
}

// The error message of the problems, for failure output.
inline std::string dump(const std::vector<DescriptionProblem>& problems) {
  return problems.empty() ? std::string("no problem") : DescriptionError(problems).what();
}

}  // namespace frugal::model::testing

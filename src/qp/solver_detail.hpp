#pragma once
// What the solver's own translation units share (not installed for users' use).
#include <string>

namespace frugal::qp::detail {

// Throws std::invalid_argument("frugal::qp::Solver: " + what).
[[noreturn]] void fail(const std::string& what);

}  // namespace frugal::qp::detail

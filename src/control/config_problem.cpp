#include "control/config_problem.hpp"

#include <charconv>
#include <cmath>

namespace frugal::control {

std::string format_number(double value) {
  if (std::isnan(value)) return "nan";
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  return std::string(buffer, result.ptr);
}

namespace {
std::string unit_suffix(const char* unit) { return unit && *unit ? std::string(" ") + unit : std::string(); }
}  // namespace

void ConfigChecker::non_negative(const std::string& key, double value, const char* unit) {
  if (!(std::isfinite(value) && value >= 0))
    fail(key, "must be finite and >= 0" + unit_suffix(unit) + ", got " + format_number(value));
}

void ConfigChecker::positive(const std::string& key, double value, const char* unit) {
  if (!(std::isfinite(value) && value > 0))
    fail(key, "must be finite and > 0" + unit_suffix(unit) + ", got " + format_number(value));
}

void ConfigChecker::in_range(const std::string& key, double value, double lo, double hi, const char* unit, End lo_end,
                             End hi_end) {
  const bool above = lo_end == End::Closed ? value >= lo : value > lo;
  const bool below = hi_end == End::Closed ? value <= hi : value < hi;
  if (!(above && below))
    fail(key, std::string("must be in ") + (lo_end == End::Closed ? "[" : "(") + format_number(lo) + ", " +
                  format_number(hi) + (hi_end == End::Closed ? "]" : ")") + unit_suffix(unit) + ", got " +
                  format_number(value));
}

void ConfigChecker::integer_in_range(const std::string& key, long long value, long long lo, long long hi) {
  if (value < lo || value > hi)
    fail(key, "must be an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " + std::to_string(value));
}

void ConfigChecker::at_least(const std::string& key, long value, long lo) {
  if (value < lo) fail(key, "must be >= " + std::to_string(lo) + ", got " + std::to_string(value));
}

std::string describe(const std::vector<ConfigProblem>& problems, const std::string& prefix) {
  std::string out;
  for (const ConfigProblem& p : problems) {
    if (!out.empty()) out += "; ";
    out += prefix + p.field + ": " + p.message;
  }
  return out;
}

}  // namespace frugal::control

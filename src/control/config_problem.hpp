#pragma once
// Configuration problems as data: every check of a configuration reports (field, message) pairs
// instead of throwing at the first one, so that whoever reads a configuration file can report all
// of them at once, prefixed with the file's name. The field is the JSON path of the value inside
// the controller's configuration ("hand.gain", "frame_tasks[1].frame", "posture.group_weights.left_arm").
#include <string>
#include <vector>

namespace frugal::control {

struct ConfigProblem {
  std::string field;    // JSON path, relative to the controller's configuration object
  std::string message;  // what is wrong: the valid range and the value found
};

// Collects problems under a path prefix; each type checks its own configuration with one.
class ConfigChecker {
 public:
  explicit ConfigChecker(std::vector<ConfigProblem>& out, std::string prefix = "") : out_(&out), prefix_(std::move(prefix)) {}
  ConfigChecker sub(const std::string& key) const { return ConfigChecker(*out_, path(key)); }
  std::string path(const std::string& key) const { return prefix_.empty() ? key : prefix_ + (!key.empty() && key.front() == '[' ? "" : ".") + key; }

  // value must be finite and ≥ 0 / > 0 / within [lo, hi] (an end may be open; NaN is never inside);
  // unit is printed with the range ("1/s²", "rad", ""). The message gives the range and the value.
  enum class End { Closed, Open };
  void non_negative(const std::string& key, double value, const char* unit);
  void positive(const std::string& key, double value, const char* unit);
  void in_range(const std::string& key, double value, double lo, double hi, const char* unit, End lo_end = End::Closed,
                End hi_end = End::Closed);
  void at_least(const std::string& key, long value, long lo);
  void integer_in_range(const std::string& key, long long value, long long lo, long long hi);
  void fail(const std::string& key, const std::string& message) { out_->push_back({path(key), message}); }

 private:
  std::vector<ConfigProblem>* out_;
  std::string prefix_;
};

// Upper ends of the gains [1/s²] and weights that a configuration may set: beyond them the QP's
// terms (weights times gains times Jacobian products) leave the range in which its solution means
// anything (docs/configuration.md).
inline constexpr double kMaxGain = 1e7;
inline constexpr double kMaxWeight = 1e8;
inline constexpr double kPi = 3.14159265358979323846;

// The shortest decimal that reads back to the same double ("0.01", "-1", "inf", "nan").
std::string format_number(double value);

// "field: message" lines joined by "; ", each field prefixed with prefix (e.g. "controller.").
std::string describe(const std::vector<ConfigProblem>& problems, const std::string& prefix = "");

}  // namespace frugal::control

#pragma once
// The search for the largest push force a robot survives, as a state machine driven by outcomes (no
// simulation inside), so that the push study runs many searches side by side, a round of runs at a
// time, and tests drive it with fake outcomes:
//   bracket  from the initial force, doubled while survived (halved while not) until one force survived
//            and the next one up did not, within max_doublings steps;
//   bisect   the bracket [lower, upper] at its midpoint until upper − lower ≤ resolution · lower;
//   check    forces at check_fractions × lower, all at once: a fall among them means the outcome is
//            not monotone in the force, which the result reports (limit_N is then below lower_N).
#include <limits>
#include <vector>

namespace frugal::experiment {

struct ForceSearchSettings {
  double initial_N = 100;       // first force tried (> 0)
  double resolution = 0.02;     // relative width of the final bracket (> 0, < 1)
  int max_doublings = 5;        // the bracket search gives up beyond initial · 2^±max_doublings (≥ 1)
  std::vector<double> check_fractions = {0.5, 0.75, 0.9};   // each in (0, 1)
};
// Throws std::invalid_argument naming the bad field.
void validate(const ForceSearchSettings& s);

struct ForceTrial {
  double force_N = 0;
  bool survived = false;
  int qp_failures = 0;
};

class ForceSearch {
 public:
  enum class Phase { Bracket, Bisect, Check, Done };

  explicit ForceSearch(ForceSearchSettings settings = {});   // validates the settings

  Phase phase() const { return phase_; }
  bool done() const { return phase_ == Phase::Done; }
  // The forces to run now: one while bracketing or bisecting, every check at once; none when done.
  std::vector<double> pending() const;
  // The outcome of a pending force. Throws std::logic_error for a force that is not pending.
  void record(double force_N, bool survived, int qp_failures = 0);

  const ForceSearchSettings& settings() const { return settings_; }
  const std::vector<ForceTrial>& trials() const { return trials_; }   // in the order they were run
  // The bracket: the largest force survived below the smallest one that fell (0 when none survived),
  // and that smallest fell force (+inf when none fell).
  double lower_N() const { return lower_; }
  double upper_N() const { return upper_; }
  bool bracketed() const { return lower_ > 0 && upper_ < kInf; }
  // The largest tried force such that it and every tried force below it survived (0 when the smallest
  // tried fell): lower_N() when the outcomes are monotone in the force, less when a check fell.
  double limit_N() const;
  // As limit_N, and also without a QP failure in any of those runs.
  double limit_without_qp_failure_N() const;
  // Some tried force fell below one that survived.
  bool non_monotone() const;
  // The runs at the limit and at the smallest force above it that fell (nullptr when there is none).
  const ForceTrial* at_limit() const;
  const ForceTrial* above_limit() const;

  static constexpr double kInf = std::numeric_limits<double>::infinity();

 private:
  std::vector<ForceTrial> sorted() const;
  void start_checks();

  ForceSearchSettings settings_;
  Phase phase_ = Phase::Bracket;
  std::vector<double> pending_;
  std::vector<ForceTrial> trials_;
  double lower_ = 0, upper_ = kInf;
  int steps_ = 0;   // bracket steps taken
};

}  // namespace frugal::experiment

#include "experiment/push_search.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace frugal::experiment {

void validate(const ForceSearchSettings& s) {
  if (!(std::isfinite(s.initial_N) && s.initial_N > 0))
    throw std::invalid_argument(fmt::format("push search: the initial force must be > 0 N, got {}", s.initial_N));
  if (!(s.resolution > 0 && s.resolution < 1))
    throw std::invalid_argument(fmt::format("push search: the resolution must be in (0, 1), got {}", s.resolution));
  if (s.max_doublings < 1)
    throw std::invalid_argument(fmt::format("push search: max_doublings must be >= 1, got {}", s.max_doublings));
  for (const double f : s.check_fractions)
    if (!(f > 0 && f < 1))
      throw std::invalid_argument(fmt::format("push search: every check fraction must be in (0, 1), got {}", f));
}

ForceSearch::ForceSearch(ForceSearchSettings settings) : settings_(std::move(settings)) {
  validate(settings_);
  pending_ = {settings_.initial_N};
}

std::vector<double> ForceSearch::pending() const { return pending_; }

void ForceSearch::record(double force_N, bool survived, int qp_failures) {
  const auto it = std::find(pending_.begin(), pending_.end(), force_N);
  if (it == pending_.end()) throw std::logic_error(fmt::format("ForceSearch::record: {} N is not pending", force_N));
  pending_.erase(it);
  trials_.push_back({force_N, survived, qp_failures});
  switch (phase_) {
    case Phase::Bracket:
    case Phase::Bisect:
      // Only the bracket and the bisection move the bracket; the checks below it test monotonicity.
      if (survived) lower_ = std::max(lower_, force_N);
      else upper_ = std::min(upper_, force_N);
      break;
    case Phase::Check:
      if (pending_.empty()) phase_ = Phase::Done;
      return;
    case Phase::Done: return;
  }
  if (phase_ == Phase::Bracket && !bracketed()) {
    if (++steps_ > settings_.max_doublings) {
      phase_ = Phase::Done;   // no fall up to initial · 2^max_doublings, or none survived down to its inverse
      return;
    }
    pending_ = {survived ? 2 * force_N : 0.5 * force_N};
    return;
  }
  phase_ = Phase::Bisect;
  if (upper_ - lower_ <= settings_.resolution * lower_) {
    start_checks();
    return;
  }
  pending_ = {0.5 * (lower_ + upper_)};
}

void ForceSearch::start_checks() {
  phase_ = Phase::Check;
  pending_.clear();
  const double tolerance = settings_.resolution * lower_;
  for (const double f : settings_.check_fractions) {
    const double force = f * lower_;
    const auto near = [&](double g) { return std::abs(g - force) <= tolerance; };
    const bool tried = std::any_of(trials_.begin(), trials_.end(), [&](const ForceTrial& t) { return near(t.force_N); });
    if (!tried && std::none_of(pending_.begin(), pending_.end(), near)) pending_.push_back(force);
  }
  if (pending_.empty()) phase_ = Phase::Done;
}

std::vector<ForceTrial> ForceSearch::sorted() const {
  std::vector<ForceTrial> t = trials_;
  std::stable_sort(t.begin(), t.end(), [](const ForceTrial& a, const ForceTrial& b) { return a.force_N < b.force_N; });
  return t;
}

double ForceSearch::limit_N() const {
  const ForceTrial* t = at_limit();
  return t ? t->force_N : 0;
}

double ForceSearch::limit_without_qp_failure_N() const {
  double limit = 0;
  for (const ForceTrial& t : sorted()) {
    if (!t.survived || t.qp_failures > 0) break;
    limit = t.force_N;
  }
  return limit;
}

bool ForceSearch::non_monotone() const {
  bool fell = false;
  for (const ForceTrial& t : sorted()) {
    if (!t.survived) fell = true;
    else if (fell) return true;
  }
  return false;
}

const ForceTrial* ForceSearch::at_limit() const {
  const ForceTrial* best = nullptr;
  for (const ForceTrial& t : sorted()) {
    if (!t.survived) break;
    best = &*std::find_if(trials_.begin(), trials_.end(), [&](const ForceTrial& u) { return u.force_N == t.force_N; });
  }
  return best;
}

const ForceTrial* ForceSearch::above_limit() const {
  for (const ForceTrial& t : sorted())
    if (!t.survived)
      return &*std::find_if(trials_.begin(), trials_.end(), [&](const ForceTrial& u) { return u.force_N == t.force_N; });
  return nullptr;
}

}  // namespace frugal::experiment

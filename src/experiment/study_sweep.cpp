#include "experiment/study_sweep.hpp"

#include <algorithm>

namespace frugal::experiment {

using namespace detail;

std::optional<RunRecord> SweepResult::at_choice() const {
  for (const auto& r : runs)
    if (r.config.controller.update_ratio == choice.r) return r;
  return std::nullopt;
}

namespace {

int first_failure(const SweepResult& s, SweepRule rule) {
  if (rule == SweepRule::FivePercent) return s.choice.first_violation;
  for (const auto& r : s.runs)
    if (!r.run.meets_accuracy) return r.config.controller.update_ratio;
  return 0;
}

// The rules' answers on the runs so far.
void judge(SweepResult& s) {
  std::vector<RatioPoint> points;
  for (const auto& r : s.runs) points.push_back(ratio_point(r.run));
  s.choice = choose_update_ratio(points);
  s.highest_meeting_r = 0;
  for (std::size_t j = 0; j < s.runs.size() && s.runs[j].run.meets_accuracy; ++j)
    s.highest_meeting_r = s.runs[j].config.controller.update_ratio;
}

}  // namespace

std::vector<SweepResult> sweep_ratios(const StudyOptions& o, const RunStore& store, const std::vector<SweepSpec>& specs,
                                      SweepRule rule, const std::string& label) {
  // Points run past the first failure, so the figures show the degradation, not just its onset.
  const int extra = o.quick ? 0 : 2;
  const int chunk = std::max(4, o.jobs);
  std::vector<SweepResult> out(specs.size());
  std::vector<bool> done(specs.size(), false);
  for (std::size_t i = 0; i < specs.size(); ++i) out[i].base = specs[i].base;
  for (;;) {
    std::vector<RunConfig> configs;
    std::vector<std::size_t> owner;
    for (std::size_t i = 0; i < specs.size(); ++i) {
      if (done[i]) continue;
      const int next = out[i].swept_r_max() + 1;
      for (int r = next; r < next + chunk && r <= specs[i].r_max; ++r) {
        RunConfig c = specs[i].base;
        c.controller.update_ratio = r;
        configs.push_back(c);
        owner.push_back(i);
      }
    }
    if (configs.empty()) break;
    const auto runs = run_configs(o, store, configs, label);
    for (std::size_t j = 0; j < runs.size(); ++j) out[owner[j]].runs.push_back(runs[j]);
    for (std::size_t i = 0; i < specs.size(); ++i) {
      if (done[i]) continue;
      judge(out[i]);
      const int last = out[i].swept_r_max(), fail = first_failure(out[i], rule);
      if (last >= specs[i].r_max || (fail > 0 && last >= fail + extra) || out[i].runs.front().run.fell) done[i] = true;
    }
  }
  return out;
}

}  // namespace frugal::experiment

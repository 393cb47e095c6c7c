#include "experiment/study.hpp"

#include <fmt/format.h>

#include <stdexcept>

#include "experiment/io.hpp"
#include "experiment/study_all.hpp"
#include "experiment/study_scenario.hpp"

namespace frugal::experiment {

namespace {
constexpr StudyKind kKinds[] = {StudyKind::Noise,    StudyKind::Ratio,  StudyKind::Frequency, StudyKind::Cheapest,
                                StudyKind::Headline, StudyKind::Square, StudyKind::Push,      StudyKind::Gait,
                                StudyKind::All};
// A share of `all` (--shard) goes as far as the split runs go: noise, ratio, frequency and the cheapest
// search's screening, then the walk's noise, ratio and frequency. The tuner's finalists and the
// headline are re-measured sequentially in one process, and the square and the push study start from
// the headline's cheapest case: they belong to the compose step (or, the push study, to a second
// sharded pass after `study headline`: docs/studies_at_scale.md).
void run_share_of_all(const StudyOptions& o) {
  run_noise_study(o);
  run_ratio_study(o);
  run_frequency_study(o);  // (the tuner behind the cheapest search does not run it)
  run_cheapest_search(o);
  if (o.all_walk) {
    const StudyOptions walk = scenario_study_options(o, Scenario::walk);
    run_noise_study(walk);
    run_ratio_study(walk);
    run_frequency_study(walk);
  }
  throw ShardStop(fmt::format("shard {} of all: this share's runs of noise, ratio, frequency and cheapest are done; "
                              "the headline's timing runs are sequential: compose with `frugal study all` (it runs "
                              "the headline, the square and the push study) once every share is done",
                              o.shard.str()),
                  false);
}

}  // namespace

std::string to_string(StudyKind kind) {
  switch (kind) {
    case StudyKind::Noise: return "noise";
    case StudyKind::Ratio: return "ratio";
    case StudyKind::Frequency: return "frequency";
    case StudyKind::Cheapest: return "cheapest";
    case StudyKind::Headline: return "headline";
    case StudyKind::Square: return "square";
    case StudyKind::Push: return "push";
    case StudyKind::Gait: return "gait";
    case StudyKind::All: return "all";
  }
  return "?";
}

std::string study_kind_names(const char* separator) {
  std::string s;
  for (const StudyKind k : kKinds) s += (s.empty() ? "" : separator) + to_string(k);
  return s;
}

StudyKind parse_study_kind(const std::string& name) {
  for (const StudyKind k : kKinds)
    if (to_string(k) == name) return k;
  throw std::invalid_argument("unknown study '" + name + "' (expected one of: " + study_kind_names() + ")");
}

nlohmann::json run_study(StudyKind kind, const StudyOptions& o) {
  validate(o);
  if (o.shard.active() && kind == StudyKind::Headline)
    throw std::invalid_argument("study headline: --shard: the headline re-measures its configurations sequentially in "
                                "one process, so it is not split; shard `cheapest` (or `all`), then run the headline");
  prepare_output_directory(o.out_dir);  // an unusable DIR fails here, before any run
  if (o.shard.active() && kind == StudyKind::All) run_share_of_all(o);
  switch (kind) {
    case StudyKind::Noise: return to_json(run_noise_study(o));
    case StudyKind::Ratio: return to_json(run_ratio_study(o));
    case StudyKind::Frequency: return to_json(run_frequency_study(o));
    case StudyKind::Cheapest: return to_json(run_cheapest_search(o));
    case StudyKind::Headline: return to_json(run_headline(o));
    case StudyKind::Square: return to_json(run_square_study(o));
    case StudyKind::Push: return to_json(run_push_study(o));
    case StudyKind::Gait: return to_json(run_gait_study(o.base.scenario == Scenario::walk ? o : scenario_options(o, Scenario::walk)));
    case StudyKind::All: return to_json(run_all_studies(o));
  }
  throw std::invalid_argument("run_study: unknown kind");
}

}  // namespace frugal::experiment

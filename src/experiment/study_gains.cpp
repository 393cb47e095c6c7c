#include "experiment/study_gains.hpp"

#include <algorithm>
#include <cmath>

#include "experiment/study_rules.hpp"

namespace frugal::experiment {

using namespace detail;

bool GainSearch::best_meets_accuracy() const {
  const auto it = tried.find(k_best);
  return it != tried.end() && it->second.run.meets_accuracy;
}

namespace {

void pick_best(GainSearch& g) {
  g.cost_best = std::numeric_limits<double>::infinity();
  g.k_best = g.k_center;
  for (const auto& [k, r] : g.tried) {
    const double c = tracking_cost(r.run);
    if (c < g.cost_best) {
      g.cost_best = c;
      g.k_best = k;
    }
  }
}

// Runs the gains ks[i] (rounded to 3 digits, each once) of search i and updates every best.
void run_gains(const StudyOptions& o, const RunStore& store, std::vector<GainSearch>& gs,
               const std::vector<std::vector<double>>& ks, const std::string& label) {
  std::vector<RunConfig> configs;
  std::vector<std::size_t> owner;
  for (std::size_t i = 0; i < gs.size(); ++i)
    for (double k : ks[i]) {
      k = round_sig3(k);
      if (gs[i].tried.count(k)) continue;
      if (std::any_of(configs.begin(), configs.end(), [&](const RunConfig& c) {
            return c.controller.control_frequency_hz == gs[i].f_hz && tracked_gain(c.scenario, c.controller) == k;
          }))
        continue;
      configs.push_back(make_config(o, gs[i].f_hz, k, 1, false, 0, 0));
      owner.push_back(i);
    }
  const auto runs = run_configs(o, store, configs, label);
  for (std::size_t j = 0; j < runs.size(); ++j)
    gs[owner[j]].tried[tracked_gain(runs[j].config.scenario, runs[j].config.controller)] = runs[j];
  for (auto& g : gs) pick_best(g);
}

// While a best gain sits on the edge of those tried, one more factor of 2 beyond it (twice at most).
void extend_edges(const StudyOptions& o, const RunStore& store, std::vector<GainSearch>& gs, const std::string& label) {
  std::vector<std::vector<double>> ks(gs.size());
  for (int extension = 0; extension < 2; ++extension) {
    bool any = false;
    for (std::size_t i = 0; i < gs.size(); ++i) {
      ks[i].clear();
      const auto& g = gs[i];
      if (!std::isfinite(g.cost_best)) continue;
      if (g.k_best == g.tried.begin()->first) ks[i].push_back(g.k_best / 2);
      else if (g.k_best == g.tried.rbegin()->first) ks[i].push_back(g.k_best * 2);
      any = any || !ks[i].empty();
    }
    if (!any) return;
    run_gains(o, store, gs, ks, label);
  }
}

}  // namespace

std::vector<GainSearch> search_gains(const StudyOptions& o, const RunStore& store, const std::vector<double>& freqs,
                                     const std::vector<double>& centers, const std::string& label) {
  std::vector<GainSearch> gs(freqs.size());
  for (std::size_t i = 0; i < freqs.size(); ++i) {
    gs[i].f_hz = freqs[i];
    gs[i].k_center = centers[i];
  }
  std::vector<std::vector<double>> ks(gs.size());
  const std::vector<double> coarse = o.quick ? std::vector<double>{-1, 0, 1} : std::vector<double>{-2, -1, 0, 1, 2};
  for (std::size_t i = 0; i < gs.size(); ++i)
    for (double e : coarse) ks[i].push_back(gs[i].k_center * std::exp2(e));
  run_gains(o, store, gs, ks, label);
  if (o.quick) return gs;
  extend_edges(o, store, gs, label);
  for (double step : {0.5, 0.25}) {
    for (std::size_t i = 0; i < gs.size(); ++i) {
      ks[i].clear();
      if (std::isfinite(gs[i].cost_best)) ks[i] = {gs[i].k_best * std::exp2(-step), gs[i].k_best * std::exp2(step)};
    }
    run_gains(o, store, gs, ks, label);
  }
  return gs;
}

}  // namespace frugal::experiment

#include "experiment/tune.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <stdexcept>

#include "experiment/study_push.hpp"
#include "experiment/study_rules.hpp"
#include "qp/stopwatch.hpp"

namespace frugal::experiment {

namespace fs = std::filesystem;
using namespace detail;
using nlohmann::json;

namespace {

double load_average() {
  std::ifstream in("/proc/loadavg");
  double l = std::numeric_limits<double>::quiet_NaN();
  in >> l;
  return l;
}

// A geometric grid from `from` toward `to` (either direction), `per_octave` values per factor 2,
// rounded by `round`, without repeats; `from` first, `to` last.
template <class Round>
std::vector<double> geometric(double from, double to, double per_octave, Round&& round) {
  std::vector<double> g{from};
  const double steps = std::abs(std::log2(to / from)) * per_octave;
  for (int i = 1; i <= static_cast<int>(std::ceil(steps - 1e-9)); ++i) {
    const double v = round(i >= steps ? to : from * std::pow(to / from, i / steps));
    if (v != g.back()) g.push_back(v);
  }
  return g;
}

void scale_gains(RunConfig& c, const RunConfig& ref, double factor) {
  c.controller.hand.gain = round_sig3(ref.controller.hand.gain * factor);
  for (std::size_t i = 0; i < c.controller.frame_tasks.size() && i < ref.controller.frame_tasks.size(); ++i)
    c.controller.frame_tasks[i].gain = round_sig3(ref.controller.frame_tasks[i].gain * factor);
}

// The JSON node of a dotted path ("controller.qp.max_iterations"); throws naming the path.
json& node_at(json& j, const std::string& dotted) {
  json* n = &j;
  std::stringstream ss(dotted);
  for (std::string part; std::getline(ss, part, '.');) {
    if (!n->is_object() || !n->contains(part))
      throw std::invalid_argument("tune: lever field '" + dotted + "' is not a field of the run configuration");
    n = &n->at(part);
  }
  return *n;
}

std::string lever_value_text(const Lever& l, double v) {
  if (l.grid.size() == 2 && l.grid[0] == 0 && l.grid[1] == 1) return v != 0 ? "on" : "off";
  return fmt::format("{:g}", v);
}

}  // namespace

Lever field_lever(std::string name, std::string field, std::vector<double> grid) {
  Lever l{std::move(name), field, std::move(grid), false, false, {}, false};
  l.apply = [field](RunConfig& c, double v, const RunConfig&) {
    json j = to_json(c);
    json& n = node_at(j, field);
    if (n.is_boolean()) n = v != 0;
    else if (n.is_number_integer()) n = static_cast<long long>(std::llround(v));
    else if (n.is_number()) n = v;
    else throw std::invalid_argument("tune: lever field '" + field + "' is not a number or a boolean");
    c = run_config_from_json(j);
  };
  return l;
}

std::vector<Lever> default_levers(const RunConfig& ref, bool quick, int max_update_ratio) {
  const auto& k = ref.controller;
  std::vector<Lever> levers;
  // Control frequency with its gains: k ∝ f² keeps the discrete PD's k·dt² (Table III follows it).
  Lever f{"control_frequency_hz", "controller.control_frequency_hz",
          geometric(k.control_frequency_hz, quick ? 25.0 : 10.0, quick ? 2 : 8, [](double x) { return std::round(x); }),
          false, true, {}, false};
  f.apply = [](RunConfig& c, double v, const RunConfig& r) {
    c.controller.control_frequency_hz = v;
    const double s = v / r.controller.control_frequency_hz;
    scale_gains(c, r, s * s);
  };
  levers.push_back(f);
  std::vector<double> ratios;
  for (int i = k.update_ratio; i <= (quick ? std::min(8, max_update_ratio) : max_update_ratio); ++i) ratios.push_back(i);
  levers.push_back(field_lever("update_ratio", "controller.update_ratio", ratios));
  levers.back().sure_gain = true;
  levers.push_back(field_lever("warm_start", "controller.warm_start", {k.warm_start ? 1.0 : 0.0, 1.0}));
  levers.back().grid.erase(std::unique(levers.back().grid.begin(), levers.back().grid.end()), levers.back().grid.end());
  // Decades (thirds of them with --quick) of the tolerance up to 1e-3.
  std::vector<double> tols;
  for (double t = k.qp.feasibility_tol; t <= 1e-3 * (1 + 1e-9); t *= quick ? 1e3 : 10) tols.push_back(t);
  if (tols.empty()) tols.push_back(k.qp.feasibility_tol);
  levers.push_back(field_lever("feasibility_tol", "controller.qp.feasibility_tol", tols));
  levers.push_back(field_lever("max_iterations", "controller.qp.max_iterations",
                               geometric(k.qp.max_iterations, 20, quick ? 0.3 : 0.6, [](double x) { return std::round(x); })));
  // The model terms kept between refreshes: M enters only G and C, so at_refresh gives the same QPs
  // for less work (docs/levers.md).
  Lever terms{"model_terms", "controller.model_terms", {0.0, 1.0}, false, true, {}, false};
  terms.apply = [](RunConfig& c, double v, const RunConfig&) {
    c.controller.model_terms = v != 0 ? control::ModelTerms::AtRefresh : control::ModelTerms::EveryPeriod;
  };
  if (k.model_terms == control::ModelTerms::EveryPeriod) levers.push_back(terms);
  // Iteration cap with the last iterate, from off toward one active-set change per solve. Its capped
  // iterate may violate the inequalities not yet added, which an unpushed run may never need: guarded.
  if (k.iteration_cap == 0) {
    levers.push_back(field_lever("iteration_cap", "controller.iteration_cap",
                                 quick ? std::vector<double>{0, 4, 1} : std::vector<double>{0, 16, 8, 4, 2, 1}));
    levers.back().guarded = true;
  }
  // The state-triggered refresh as an alternative to the fixed r: 0 is the fixed ratio, a threshold T
  // [√kg·m] refreshes when the state has moved by T (or a contact switched), r then bounds the interval.
  // A small T refreshes more, so it buys accuracy for refreshes instead of saving them; it pays only by
  // letting r grow: tried in the local search at each T (cost-neutral), then r is descended again.
  if (k.refresh_trigger == control::RefreshTrigger::Period) {
    Lever t{"refresh_threshold", "controller.refresh_trigger, controller.refresh_threshold",
            quick ? std::vector<double>{0, 0.1} : std::vector<double>{0, 0.3, 0.2, 0.1, 0.05}, true, false, {}, false};
    t.apply = [](RunConfig& c, double v, const RunConfig&) {
      c.controller.refresh_trigger = v > 0 ? control::RefreshTrigger::State : control::RefreshTrigger::Period;
      if (v > 0) c.controller.refresh_threshold = v;
    };
    levers.push_back(t);
  }
  // The gains' factor on top of k ∝ f²: a softer gain tolerates staler G and C (more phase margin).
  Lever g{"gain_factor", "controller.hand.gain", quick ? std::vector<double>{1, 0.707} : std::vector<double>{1, 0.707, 1.41, 0.5},
          true, false, {}, false};
  g.apply = [](RunConfig& c, double v, const RunConfig&) {
    const RunConfig before = c;
    scale_gains(c, before, v);
  };
  levers.push_back(g);
  // The QP solver's J in float (docs/levers.md): no effect on the model, an effect on the solve's bytes.
  Lever precision{"factor_precision", "controller.qp.factor_precision", {0.0, 1.0}, false, false, {}};
  precision.apply = [](RunConfig& c, double v, const RunConfig&) {
    c.controller.qp.factor_precision = v != 0 ? qp::FactorPrecision::Single : qp::FactorPrecision::Double;
  };
  if (k.qp.factor_precision == qp::FactorPrecision::Double) levers.push_back(precision);
  return levers;
}

sim::Push default_guard_push(const StudyOptions& study) {
  sim::Push p;
  p.duration_s = 0.2;
  if (study.base.scenario == Scenario::walk) {
    p.force_world_N = Eigen::Vector3d(0, -40, 0);
    p.start_s = walk_push_start_s(study.base.walk, p.duration_s);
  } else {
    p.force_world_N = Eigen::Vector3d(0, 100, 0);
    p.start_s = 1.0;
  }
  return p;
}

TuneOptions tune_options(const StudyOptions& study, Budget budget) {
  TuneOptions t;
  t.study = study;
  t.budget = std::move(budget);
  t.guard_push = default_guard_push(study);
  if (study.quick) {
    t.max_passes = 1;
    t.neighbor_rounds = 0;
    t.finalists = 3;
  }
  return t;
}

namespace {

class Search {
 public:
  Search(const TuneOptions& o, TuneResult& r, const RunStore& store)
      : o_(o), r_(r), store_(store), reference_(reference_config(o.study)) {}

  double min_gain() const { return o_.min_gain; }
  bool meets(int p) const { return r_.points[static_cast<std::size_t>(p)].meets(o_.min_margin); }
  double cost(int p) const { return r_.points[static_cast<std::size_t>(p)].cost(); }
  const std::vector<int>& at(int p) const { return r_.points[static_cast<std::size_t>(p)].at; }

  RunConfig config_at(const std::vector<int>& at) const {
    RunConfig c = reference_;
    for (std::size_t i = 0; i < r_.levers.size(); ++i)
      if (at[i] != 0) r_.levers[i].apply(c, r_.levers[i].grid[static_cast<std::size_t>(at[i])], reference_);
    return c;
  }

  // Evaluates the points not evaluated yet (in parallel); returns every point's index in order.
  std::vector<int> evaluate(const std::vector<std::vector<int>>& ats, const std::string& phase) {
    std::vector<RunConfig> configs;
    std::vector<std::vector<int>> fresh;
    for (const auto& a : ats)
      if (!index_.count(a) && std::find(fresh.begin(), fresh.end(), a) == fresh.end()) {
        fresh.push_back(a);
        configs.push_back(config_at(a));
      }
    if (!configs.empty()) {
      const auto runs = run_configs(o_.study, store_, configs, "tune: " + phase);
      for (std::size_t i = 0; i < runs.size(); ++i) {
        TunePoint p{fresh[i], runs[i].config, runs[i].run, judge(o_.budget, runs[i].run), phase, std::nullopt};
        index_[fresh[i]] = static_cast<int>(r_.points.size());
        r_.points.push_back(std::move(p));
      }
      guard(fresh, phase);
    }
    std::vector<int> out;
    for (const auto& a : ats) out.push_back(index_.at(a));
    return out;
  }
  int evaluate_one(const std::vector<int>& a, const std::string& phase) { return evaluate({a}, phase).front(); }
  int find(const std::vector<int>& a) const {
    const auto it = index_.find(a);
    return it == index_.end() ? -1 : it->second;
  }

  // The guard push on the fresh points that move a guarded lever and met the budget unpushed: a point
  // that falls, fails a QP or (the walk) does not finish its steps under it does not meet the budget.
  // The reference is checked first; a guard the reference does not survive rejects every such point.
  void guard(const std::vector<std::vector<int>>& fresh, const std::string& phase) {
    std::vector<int> pts;
    for (const auto& a : fresh) {
      bool moves = false;
      for (std::size_t L = 0; L < r_.levers.size(); ++L) moves = moves || (r_.levers[L].guarded && a[L] != 0);
      if (moves && meets(index_.at(a))) pts.push_back(index_.at(a));
    }
    if (pts.empty()) return;
    if (!o_.guard_push) {
      for (int p : pts) reject(p, "a guarded lever without a guard push");
      note("no guard push: the guarded levers (iteration cap) are not accepted");
      return;
    }
    const auto pushed = [&](const RunConfig& c) {
      RunConfig g = c;
      g.push = *o_.guard_push;
      g.record_qp_dir.clear();
      // The square's run lasts at least a second after the push (the walk runs its plan).
      if (g.scenario == Scenario::square)
        g.duration_s = std::max(g.duration_s, g.push->start_s + g.push->duration_s + 1.0);
      return g;
    };
    const auto survived = [](const RunSummary& s) {
      return !s.fell && s.qp_failures == 0 && (s.scenario != Scenario::walk || walk_survived(s));
    };
    const sim::Push& gp = *o_.guard_push;
    const std::string push_text = fmt::format("{:g} N × {:g} s from {:g} s", gp.force_world_N.norm(), gp.duration_s, gp.start_s);
    if (!reference_guard_) {
      reference_guard_ = run_configs(o_.study, store_, {pushed(reference_)}, "tune: guard push (reference)").front().run;
      if (!survived(*reference_guard_))
        note("the reference does not survive the guard push (" + push_text + "): the guarded levers are not accepted");
    }
    std::vector<RunConfig> configs;
    for (int p : pts) configs.push_back(pushed(r_.points[static_cast<std::size_t>(p)].config));
    const auto runs = run_configs(o_.study, store_, configs, "tune: " + phase + " (guard push)");
    for (std::size_t i = 0; i < pts.size(); ++i) {
      TunePoint& p = r_.points[static_cast<std::size_t>(pts[i])];
      p.guard = runs[i].run;
      const RunSummary& g = runs[i].run;
      if (!survived(*reference_guard_)) reject(pts[i], "the reference does not survive the guard push");
      else if (!survived(g))
        reject(pts[i], fmt::format("under the guard push ({}): {}", push_text,
                                   g.fell ? fmt::format("fell at {:.2f} s", g.fall_time_s)
                                   : g.qp_failures > 0 ? fmt::format("{} failed QPs", g.qp_failures)
                                                       : std::string("did not finish the walk on both feet")));
    }
  }
  void reject(int p, const std::string& why) {
    Judgement& j = r_.points[static_cast<std::size_t>(p)].judgement;
    j.meets = false;
    j.failure = why;
  }

  // The farthest grid index of lever L from point `from` that meets the budget, assuming it is met up
  // to some index and not beyond (k-section, jobs probes per round); then two checks of that assumption:
  // the lever's cheap end (should fail when the bracket stopped before it) and a point halfway.
  int bisect(std::size_t L, int from, const std::string& phase) {
    const Lever& lv = r_.levers[L];
    const int n = static_cast<int>(lv.grid.size()), start = at(from)[L];
    const auto with = [&](int i) {
      std::vector<int> a = at(from);
      a[L] = i;
      return a;
    };
    const std::string label = phase + ": " + lv.name;
    int lo = start, hi = n;
    const int m = std::max(1, o_.study.jobs);
    while (hi - lo > 1) {
      std::vector<int> idx;
      for (int j = 1; j <= m; ++j) {
        const int p = lo + static_cast<int>(std::lround((hi - lo) * j / (m + 1.0)));
        if (p > lo && p < hi && std::find(idx.begin(), idx.end(), p) == idx.end()) idx.push_back(p);
      }
      if (idx.empty()) idx.push_back(lo + 1);
      std::vector<std::vector<int>> ats;
      for (int i : idx) ats.push_back(with(i));
      const std::vector<int> pts = evaluate(ats, label);
      int first_bad = hi;
      for (std::size_t k = 0; k < idx.size(); ++k)
        if (!meets(pts[k])) {
          first_bad = idx[k];
          break;
        }
      for (std::size_t k = 0; k < idx.size(); ++k) {
        if (idx[k] < first_bad) lo = std::max(lo, idx[k]);
        else if (idx[k] > first_bad && meets(pts[k])) non_monotone(lv, at(from), first_bad, idx[k]);
      }
      hi = first_bad;
    }
    std::vector<std::vector<int>> checks;
    if (hi < n - 1 && find(with(n - 1)) < 0) checks.push_back(with(n - 1));
    const int mid = start + (lo - start) / 2;
    if (lo - start >= 2 && find(with(mid)) < 0) checks.push_back(with(mid));
    if (!checks.empty()) evaluate(checks, label + " (monotonicity check)");
    if (hi < n - 1 && meets(find(with(n - 1)))) non_monotone(lv, at(from), hi, n - 1);
    // A failing point below the limit: the budget is not met monotonically; keep the part that is.
    for (int i = start + 1; i <= lo; ++i) {
      const int p = find(with(i));
      if (p >= 0 && !meets(p)) {
        non_monotone(lv, at(from), i, lo);
        int keep = start;
        for (int j = start + 1; j < i; ++j)
          if (const int q = find(with(j)); q >= 0 && meets(q)) keep = j;
        lo = keep;
        break;
      }
    }
    const int limit = lo == start ? from : find(with(lo));
    ends_.push_back(limit);
    limits_.push_back({L, lo});
    return limit;
  }

  // Coordinate descent over the cost levers from `start` (a point meeting the budget), skipping one.
  int descend(int start, int skip, int passes, const std::string& phase) {
    int cur = start;
    for (int pass = 1; pass <= passes; ++pass) {
      bool changed = false;
      for (std::size_t L = 0; L < r_.levers.size(); ++L) {
        if (r_.levers[L].cost_neutral || static_cast<int>(L) == skip) continue;
        const int lim = bisect(L, cur, fmt::format("{} pass {}", phase, pass));
        if (lim == cur) continue;
        if (r_.levers[L].sure_gain || cost(lim) < cost(cur) * (1 - o_.min_gain)) {
          cur = lim;
          changed = true;
        } else {
          note(fmt::format("{}: {} → {} meets the budget but its screened effort {:.4g} ms/s is not {:.0f} % below {:.4g}: "
                           "not kept", r_.levers[L].name, value_text(L, at(cur)[L]), value_text(L, at(lim)[L]),
                           cost(lim), 100 * o_.min_gain, cost(cur)));
        }
      }
      if (!changed) break;
    }
    ends_.push_back(cur);
    return cur;
  }

  // Moves from the best point to neighbours (a cost lever backed off by a coarse step, a cost-neutral
  // lever at another value), each followed by a descent of the other levers.
  int local_search(int best) {
    for (int round = 1; round <= o_.neighbor_rounds; ++round) {
      std::vector<std::vector<int>> starts;
      std::vector<int> moved;
      for (std::size_t L = 0; L < r_.levers.size(); ++L) {
        const Lever& lv = r_.levers[L];
        const int i = at(best)[L], n = static_cast<int>(lv.grid.size());
        std::vector<int> targets;
        if (lv.cost_neutral) {
          for (int t = 0; t < n; ++t)
            if (t != i) targets.push_back(t);
        } else if (i > 0) {
          targets.push_back(std::max(0, i - std::max(1, n / 8)));
        }
        for (int t : targets) {
          std::vector<int> a = at(best);
          a[L] = t;
          starts.push_back(a);
          moved.push_back(static_cast<int>(L));
        }
      }
      if (starts.empty()) break;
      const std::string phase = fmt::format("local {}", round);
      const std::vector<int> pts = evaluate(starts, phase);
      int next = best;
      for (std::size_t s = 0; s < pts.size(); ++s) {
        if (!meets(pts[s])) continue;
        const int skip = r_.levers[static_cast<std::size_t>(moved[s])].cost_neutral ? -1 : moved[s];
        const int end = descend(pts[s], skip, 1, fmt::format("{} ({})", phase, r_.levers[static_cast<std::size_t>(moved[s])].name));
        if (cost(end) < cost(next) * (1 - o_.min_gain)) next = end;
      }
      if (next == best) break;
      best = next;
    }
    return best;
  }

  // The points where a bisection or a descent stopped: the finalists come from these (a point met
  // only beyond a lever's failing bracket, found by a monotonicity check, is not one).
  const std::vector<int>& ends() const { return ends_; }
  // The farthest grid index of lever L at which a bisection stopped (0 when it never moved).
  int lever_limit(std::size_t L) const {
    int best = 0;
    for (const auto& [l, i] : limits_)
      if (l == L) best = std::max(best, i);
    return best;
  }

  void note(const std::string& s) {
    if (std::find(r_.notes.begin(), r_.notes.end(), s) == r_.notes.end()) r_.notes.push_back(s);
  }

 private:
  std::string value_text(std::size_t L, int i) const {
    return lever_value_text(r_.levers[L], r_.levers[L].grid[static_cast<std::size_t>(i)]);
  }
  void non_monotone(const Lever& lv, const std::vector<int>& a, int bad, int good) {
    const std::size_t L = static_cast<std::size_t>(&lv - r_.levers.data());
    std::string where;
    for (std::size_t i = 0; i < r_.levers.size(); ++i)
      if (i != L) where += fmt::format("{}{} = {}", where.empty() ? "" : ", ", r_.levers[i].name, value_text(i, a[i]));
    const int lo = std::min(bad, good), hi = std::max(bad, good);
    note(fmt::format("non-monotone: {} meets the budget at {} but not at {} ({}); the search keeps the part "
                     "met from the reference", lv.name, value_text(L, bad < good ? hi : lo), value_text(L, bad), where));
  }

  const TuneOptions& o_;
  TuneResult& r_;
  const RunStore& store_;
  const RunConfig reference_;
  std::map<std::vector<int>, int> index_;
  std::optional<RunSummary> reference_guard_;
  std::vector<int> ends_;
  std::vector<std::pair<std::size_t, int>> limits_;
};

void check_options(const TuneOptions& o) {
  validate(o.study);
  if (o.levers.empty()) throw std::invalid_argument("tune: no levers");
  for (const auto& l : o.levers) {
    if (l.grid.empty() || !l.apply)
      throw std::invalid_argument("tune: lever '" + l.name + "' needs a grid of at least one value and an apply function");
  }
  if (!(o.min_gain >= 0 && o.min_gain < 1))
    throw std::invalid_argument(fmt::format("tune: min_gain {} must be in [0, 1)", o.min_gain));
  if (!(o.min_margin >= 0 && o.min_margin < 1))
    throw std::invalid_argument(fmt::format("tune: --margin {} must be in [0, 1)", o.min_margin));
  if (o.max_passes < 1 || o.neighbor_rounds < 0 || o.finalists < 1)
    throw std::invalid_argument("tune: max_passes and finalists must be >= 1, neighbor_rounds >= 0");
  if (o.budget.scenario != o.study.base.scenario)
    throw std::invalid_argument(fmt::format("tune: the budget is the {}'s but the scenario is the {}",
                                            to_string(o.budget.scenario), to_string(o.study.base.scenario)));
}

std::string tune_dir(const TuneOptions& o) { return o.dir.empty() ? o.study.out_dir : o.dir; }

// The path from the reference to the search's best: each point's predecessor differs from it in one
// lever (the chain of accepted moves, read back through the points that first reached each lever value).
std::vector<TuneStep> path_to(const TuneResult& r, int best) {
  std::vector<TuneStep> steps;
  if (best < 0) return steps;
  std::vector<int> cur(r.levers.size(), 0);
  const std::vector<int>& goal = r.points[static_cast<std::size_t>(best)].at;
  const auto find = [&](const std::vector<int>& a) {
    for (std::size_t i = 0; i < r.points.size(); ++i)
      if (r.points[i].at == a) return static_cast<int>(i);
    return -1;
  };
  // Lever by lever in the list's order, as the descent moves them (a point off the evaluated set is skipped).
  for (std::size_t L = 0; L < r.levers.size(); ++L) {
    if (cur[L] == goal[L]) continue;
    std::vector<int> next = cur;
    next[L] = goal[L];
    const int p = find(next);
    if (p < 0) continue;
    steps.push_back({r.levers[L].name, r.points[static_cast<std::size_t>(p)].phase,
                     r.levers[L].grid[static_cast<std::size_t>(cur[L])], r.levers[L].grid[static_cast<std::size_t>(goal[L])], p});
    cur = next;
  }
  return steps;
}


}  // namespace

TuneResult tune(const TuneOptions& in) {
  TuneOptions o = in;
  if (o.levers.empty()) o.levers = default_levers(reference_config(o.study), o.study.quick, o.study.max_update_ratio);
  check_options(o);
  const qp::Stopwatch wall;
  TuneResult r;
  r.load_before = load_average();
  r.budget = o.budget;
  r.levers = o.levers;
  // Within a study directory, the scenario's own noise, ratio and frequency runs are reused (the walk's
  // under DIR/walk/).
  const RunStore store = o.dir.empty() ? RunStore((fs::path(o.study.out_dir) / "runs").string())
                                       : RunStore((fs::path(o.dir) / "runs").string(),
                                                  {(fs::path(study_dir(o.study, "noise")) / "runs").string(),
                                                   (fs::path(study_dir(o.study, "ratio")) / "runs").string(),
                                                   (fs::path(study_dir(o.study, "frequency")) / "runs").string()});
  Search s(o, r, store);
  const int ref = s.evaluate_one(std::vector<int>(o.levers.size(), 0), "reference");
  if (!s.meets(ref)) {
    s.note("infeasible: the reference itself does not meet the budget (" +
           (r.points[0].judgement.failure.empty() ? "margin below --margin" : r.points[0].judgement.failure) +
           "); no cheaper configuration is searched");
  } else {
    const int descended = s.descend(ref, -1, o.max_passes, "descent");
    const int best = s.local_search(descended);
    r.best = best;
    // Finalists: the search's best; the descent's when the local search moved on; the best without
    // (or with) each lever of uncertain gain, screened first where not yet; then the cheapest points
    // where a bisection or a descent stopped.
    std::vector<int> order{best, descended};
    std::vector<std::vector<int>> alternatives;
    for (std::size_t L = 0; L < o.levers.size(); ++L) {
      const Lever& lv = o.levers[L];
      if (lv.sure_gain || lv.cost_neutral) continue;
      std::vector<int> a = s.at(best);
      const int reached = s.lever_limit(L);
      a[L] = a[L] != 0 ? 0 : reached;
      if (a[L] != s.at(best)[L]) alternatives.push_back(a);
    }
    for (int p : s.evaluate(alternatives, "finalist alternatives")) order.push_back(p);
    std::vector<int> ends;
    for (int p : s.ends()) ends.push_back(p);
    std::sort(ends.begin(), ends.end(), [&](int a, int b) { return s.cost(a) < s.cost(b); });
    order.insert(order.end(), ends.begin(), ends.end());
    for (int p : order)
      if (p != ref && s.meets(p) && static_cast<int>(r.finalists.size()) < o.finalists &&
          std::find(r.finalists.begin(), r.finalists.end(), p) == r.finalists.end())
        r.finalists.push_back(p);
  }
  std::vector<RunConfig> finalists;
  for (int p : r.finalists) finalists.push_back(r.points[static_cast<std::size_t>(p)].config);
  r.headline = measure_headline(o.study, finalists, o.budget);
  for (const auto& c : r.headline.candidates)
    if (!c.meets_accuracy())
      s.note(fmt::format("rejected in the re-measurement: {} ({}): {}", c.role, describe(c.config), c.judgement.failure));
  r.path = path_to(r, r.best);
  r.quick = o.study.quick;
  r.wall_s = wall.elapsed_s();
  r.load_after = load_average();
  return r;
}

namespace {

// One row per evaluated point: the lever values, the outcome against the budget and the effort.
Table candidates_table(const TuneResult& r) {
  std::vector<std::string> cols{"point", "phase"};
  for (const auto& l : r.levers) cols.push_back(l.name);
  cols.insert(cols.end(), {"hand_gain", "meets_budget", "failure", "worst_margin", "binding", "qp_solve_ms_per_s",
                           "controller_ms_per_s", "finalist"});
  for (const auto& t : r.budget.thresholds) cols.push_back("margin_" + t.measure);
  Table t(cols);
  for (std::size_t i = 0; i < r.points.size(); ++i) {
    const TunePoint& p = r.points[i];
    t.row().add(static_cast<int>(i)).add(p.phase);
    for (std::size_t L = 0; L < r.levers.size(); ++L) t.add(r.levers[L].grid[static_cast<std::size_t>(p.at[L])]);
    t.add(p.config.controller.hand.gain).add(p.judgement.meets).add(p.judgement.failure);
    t.add(std::isfinite(p.judgement.worst_margin) ? p.judgement.worst_margin : std::nan(""));
    t.add(p.judgement.binding >= 0 ? r.budget.thresholds[static_cast<std::size_t>(p.judgement.binding)].measure : "");
    t.add(p.run.qp_solve_ms_per_s).add(p.run.controller_ms_per_s);
    t.add(std::find(r.finalists.begin(), r.finalists.end(), static_cast<int>(i)) != r.finalists.end());
    for (double m : p.judgement.margins) t.add(std::isfinite(m) ? m : std::nan(""));
  }
  return t;
}

void write_pareto(const std::string& dir, const TuneResult& r) {
  Table meets({"worst_margin", "controller_ms_per_s", "qp_solve_ms_per_s"}), fails(meets.columns()),
      front(meets.columns()), path({"worst_margin", "controller_ms_per_s", "label"}),
      final({"worst_margin", "controller_ms_per_s", "min", "max"});
  std::vector<std::pair<double, double>> ok;
  for (const auto& p : r.points) {
    const double m = std::isfinite(p.judgement.worst_margin) ? p.judgement.worst_margin : -1.0;
    (p.judgement.meets ? meets : fails).row().add(std::max(m, -1.0)).add(p.cost()).add(p.run.qp_solve_ms_per_s);
    if (p.judgement.meets) ok.push_back({m, p.cost()});
  }
  // Non-dominated: no other point has both a larger margin and a lower effort.
  std::sort(ok.begin(), ok.end(), [](auto& a, auto& b) { return a.second < b.second; });
  double best_margin = -std::numeric_limits<double>::infinity();
  for (const auto& [m, c] : ok)
    if (m > best_margin) {
      front.row().add(m).add(c).add_empty();
      best_margin = m;
    }
  const auto add_path = [&](int p, const std::string& label) {
    const TunePoint& q = r.points[static_cast<std::size_t>(p)];
    path.row().add(q.judgement.worst_margin).add(q.cost()).add(label);
  };
  if (!r.points.empty()) add_path(0, "reference");
  for (const auto& s : r.path) {
    std::string label = s.lever;
    std::replace(label.begin(), label.end(), '_', '-');
    add_path(s.point, label);
  }
  for (const auto& c : r.headline.candidates)
    if (c.meets_accuracy()) {
      const Spread e = c.controller();
      final.row().add(c.judgement.worst_margin).add(e.median).add(e.min).add(e.max);
    }
  write_text(dir + "/pareto_meets.dat", meets.dat());
  write_text(dir + "/pareto_fails.dat", fails.dat());
  write_text(dir + "/pareto_front.dat", front.dat());
  write_text(dir + "/pareto_path.dat", path.dat());
  write_text(dir + "/pareto_final.dat", final.dat());
  Panel p;
  p.title = "configurations of the search (screened in parallel; finalists re-measured sequentially)";
  p.xlabel = "worst margin to the budget's thresholds (relative; > 0: met)";
  p.ylabel = "whole-controller effort [ms per s of motion]";
  p.logy = true;
  p.key = "top right";
  p.series = {{"meets the budget", "pareto_meets.dat", "1:2", "points", "pt 7 ps 0.8 lc rgb '#1f77b4'"},
              {"misses it (falls, failed QP or a threshold; margin clipped at -1)", "pareto_fails.dat", "1:2", "points",
               "pt 6 ps 0.8 lc rgb '#aaaaaa'"},
              {"Pareto front", "pareto_front.dat", "1:2", "steps", "lw 1 dt 2 lc rgb '#2ca02c'"},
              {"search path, each lever's move", "pareto_path.dat", "1:2", "linespoints", "lw 2 pt 5 lc rgb '#d62728'"},
              {"", "pareto_path.dat", "1:2:3", "labels", "offset 1,0.6 left font ',9'"},
              {"finalists: sequential median, min-max", "pareto_final.dat", "1:2:3:4", "yerrorbars",
               "pt 9 ps 1.5 lc rgb '#000000'"}};
  p.commands = {"set xzeroaxis"};
  Figure fig;
  fig.width_px = 1000;
  fig.height_px = 700;
  fig.title = "frugal tune: effort against the worst threshold margin";
  fig.panels = {p};
  render_figure(fig, dir, "pareto");
}

}  // namespace

json to_json(const TuneResult& r) {
  json levers = json::array();
  for (const auto& l : r.levers)
    levers.push_back({{"name", l.name}, {"field", l.field}, {"grid", l.grid}, {"cost_neutral", l.cost_neutral}});
  const auto point_json = [&](int p) -> json {
    if (p < 0) return nullptr;
    const TunePoint& q = r.points[static_cast<std::size_t>(p)];
    json v = json::object();
    for (std::size_t L = 0; L < r.levers.size(); ++L) v[r.levers[L].name] = r.levers[L].grid[static_cast<std::size_t>(q.at[L])];
    return {{"point", p}, {"phase", q.phase}, {"levers", v}, {"meets_budget", q.judgement.meets},
            {"worst_margin", nan_to_null(q.judgement.worst_margin)}, {"controller_ms_per_s", q.cost()},
            {"qp_solve_ms_per_s", q.run.qp_solve_ms_per_s}};
  };
  json path = json::array();
  for (const auto& s : r.path) {
    json j = point_json(s.point);
    j["lever"] = s.lever;
    j["from"] = s.from;
    j["to"] = s.to;
    path.push_back(j);
  }
  json finalists = json::array();
  for (int p : r.finalists) finalists.push_back(point_json(p));
  const json headline = to_json(r.headline);
  const TimedConfig* c = r.cheapest();
  return {{"study", "cheapest"},
          {"minimized", "controller_ms_per_s: the whole controller's time per second of motion (model terms, tasks, "
                        "constraints, QP assembly and solve), what the robot's computer pays; qp_solve_ms_per_s reported"},
          {"budget", to_json(r.budget)},
          {"levers", levers},
          {"evaluations", r.points.size()},
          {"feasible", r.feasible()},
          {"search_best", point_json(r.best)},
          {"path", path},
          {"finalists", finalists},
          {"notes", r.notes},
          {"headline", headline},
          {"cheapest", headline.at("cheapest")},
          {"cheapest_config", c ? to_json(c->config) : json(nullptr)},
          {"quick", r.quick},
          {"wall_time_s", r.wall_s},
          {"load_average_1min", {{"before", nan_to_null(r.load_before)}, {"after", nan_to_null(r.load_after)}}}};
}

std::vector<LeverSummary> lever_summaries(const TuneResult& r) {
  std::vector<LeverSummary> out;
  // The point of the headline's cheapest configuration (the finalist re-measured as the cheapest).
  int cheapest_point = r.best;
  if (const TimedConfig* c = r.cheapest())
    for (int p : r.finalists)
      if (to_json(r.points[static_cast<std::size_t>(p)].config) == to_json(c->config)) cheapest_point = p;
  for (std::size_t L = 0; L < r.levers.size(); ++L) {
    LeverSummary s;
    s.lever = L;
    for (const TunePoint& p : r.points) {
      const int i = p.at[L];
      if (i == 0) continue;
      ++s.screened;
      if (!p.judgement.meets) continue;
      const int q = static_cast<int>(&p - r.points.data());
      if (i > s.farthest_met ||
          (i == s.farthest_met && p.cost() < r.points[static_cast<std::size_t>(s.farthest_met_point)].cost())) {
        s.farthest_met = i;
        s.farthest_met_point = q;
      }
    }
    int miss_index = std::numeric_limits<int>::max();
    for (const TunePoint& p : r.points)
      if (!p.judgement.meets && p.at[L] > std::max(0, s.farthest_met) && p.at[L] < miss_index) {
        miss_index = p.at[L];
        s.first_miss_point = static_cast<int>(&p - r.points.data());
      }
    for (std::size_t k = 0; k < r.path.size(); ++k)
      if (r.path[k].lever == r.levers[L].name) s.path_step = static_cast<int>(k);
    s.cheapest_value = r.levers[L].grid[cheapest_point >= 0 ? static_cast<std::size_t>(
                                                                  r.points[static_cast<std::size_t>(cheapest_point)].at[L])
                                                            : 0];
    out.push_back(s);
  }
  return out;
}

void write_tune(const TuneOptions& o, const TuneResult& r) {
  const std::string dir = tune_dir(o);
  const json s = to_json(r);
  write_text(dir + "/candidates.csv", candidates_table(r).csv());
  write_summary(dir, "cheapest", s);  // (frugal tune and study all's cheapest search: one format)
  if (const TimedConfig* c = r.cheapest()) write_json(dir + "/tuned.json", to_json(c->config));
  else if (fs::exists(dir + "/tuned.json")) fs::remove(dir + "/tuned.json");  // never a stale result
  write_headline(o.study, r.headline);
  if (o.write_figure) write_pareto(dir, r);
}

TuneResult run_tune(const TuneOptions& o) {
  TuneResult r = tune(o);
  write_tune(o, r);
  return r;
}

}  // namespace frugal::experiment

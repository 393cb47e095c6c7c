#include "experiment/study_push.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <stdexcept>

#include "experiment/io.hpp"
#include "experiment/study_cheapest.hpp"
#include "experiment/study_rules.hpp"
#include "experiment/study_scenario.hpp"
#include "experiment/support_polygon.hpp"
#include "model/model.hpp"
#include "sim/simulator.hpp"
#include "qp/stopwatch.hpp"

namespace frugal::experiment {

namespace fs = std::filesystem;
using namespace detail;
using nlohmann::json;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// The bracket starts at the capture-point force through the CoM; this when the bound has none.
constexpr double kFallbackInitialForce_N = 100;
// The bracket search doubles (or halves) at most this many times from its initial force.
constexpr int kMaxDoublings = 5;

ForceSearchSettings search_settings(const PushStudyOptions& p, const PushBound& b) {
  ForceSearchSettings s;
  const double f = b.impulse_Ns / p.duration_s;
  s.initial_N = std::isfinite(f) && f > 0 ? round_sig3(f) : kFallbackInitialForce_N;
  s.resolution = p.resolution;
  s.max_doublings = kMaxDoublings;
  s.check_fractions = p.check_fractions;
  return s;
}

const RunRecord* run_of(const PushLimit& l, const ForceTrial* t) {
  if (!t) return nullptr;
  for (std::size_t i = 0; i < l.search.trials().size(); ++i)
    if (l.search.trials()[i].force_N == t->force_N) return &l.runs[i];
  return nullptr;
}

std::string trajectory_dir(const StudyOptions& o, const PushCase& c, const PushLimit& l, const char* which) {
  return fmt::format("{}/{}/{}_{}", study_dir(o, "push"), c.role, l.direction.label, which);
}

// Displacement of the CoM along the push from its nominal position, and of the capture point ξ = c + ċ/ω0,
// from a run's trajectory (ċ by central differences).
std::string com_dat(const std::string& trajectory_csv, const StandingGeometry& g, const Eigen::Vector2d& u) {
  const auto rows = read_csv(trajectory_csv);
  std::vector<double> t, s;
  for (const auto& row : rows) {
    t.push_back(std::stod(row.at("t_s")));
    const Eigen::Vector2d c(std::stod(row.at("com_x_m")), std::stod(row.at("com_y_m")));
    s.push_back(u.dot(c - g.com_m.head<2>()));
  }
  const double w = g.pendulum().omega0();
  Table tab({"t_s", "com_along_push_m", "capture_point_along_push_m"});
  for (std::size_t i = 0; i < t.size(); ++i) {
    const std::size_t a = i == 0 ? 0 : i - 1, b = i + 1 < t.size() ? i + 1 : i;
    const double v = b > a ? (s[b] - s[a]) / (t[b] - t[a]) : 0;
    tab.row().add(t[i]).add(s[i]).add(s[i] + v / w);
  }
  return tab.dat();
}

// The JSON of a run's constraint activity and QP failures (a share NaN/null when not recorded).
json constraint_json(const RunSummary& s) {
  return {{"control_periods", s.control_periods},
          {"qp_failures", s.qp_failures},
          {"qp_active_inequality_periods", s.active_set.periods_with_inequality},
          {"active_inequality_share", nan_to_null(active_inequality_share(s))},
          {"active_inequalities_max", s.active_set.inequalities_max},
          {"qp_iterations_max", s.active_set.changes_max}};
}

std::string describe_case(const PushCase& c) { return c.role + " (" + describe(c.config, ", warm") + ")"; }

}  // namespace

double run_duration_s(const PushStudyOptions& p) { return p.start_s + p.duration_s + p.recovery_s; }

namespace {
// A push run's simulated time in a result: the walk's runs are its whole walk.
double runs_duration_s(const PushResult& r) {
  return r.options.scenario == "walk" && !r.cases.empty() ? run_duration_s(r.cases.front().config)
                                                          : run_duration_s(r.options);
}
}  // namespace

PushStudyOptions PushStudyOptions::quick_defaults() {
  PushStudyOptions p;
  p.resolution = 0.1;
  p.recovery_s = 2.5;
  p.check_fractions = {0.75};
  return p;
}

const std::vector<PushDirection>& push_directions() {
  static const std::vector<PushDirection> d = {{"+x", "forward", Eigen::Vector2d(1, 0)},
                                               {"-x", "backward", Eigen::Vector2d(-1, 0)},
                                               {"+y", "left", Eigen::Vector2d(0, 1)},
                                               {"-y", "right", Eigen::Vector2d(0, -1)}};
  return d;
}

const PushDirection& push_direction(const std::string& name) {
  for (const auto& d : push_directions())
    if (d.name == name || d.label == name) return d;
  std::string valid;
  for (const auto& d : push_directions()) valid += (valid.empty() ? "" : ", ") + d.name + " (" + d.label + ")";
  throw std::invalid_argument("push study: unknown direction '" + name + "' (expected one of: " + valid + ")");
}

const std::vector<std::string>& push_scenarios() {
  static const std::vector<std::string> s = {"square", "walk"};
  return s;
}

void validate(const PushStudyOptions& p) {
  if (std::find(push_scenarios().begin(), push_scenarios().end(), p.scenario) == push_scenarios().end())
    throw std::invalid_argument(fmt::format("push study: unknown scenario '{}' (expected one of: {})", p.scenario,
                                            fmt::join(push_scenarios(), ", ")));
  const auto positive = [](const char* flag, double x, const char* unit) {
    if (!(std::isfinite(x) && x > 0))
      throw std::invalid_argument(fmt::format("push study: {} must be > 0 {}, got {}", flag, unit, x));
  };
  if (!(std::isfinite(p.start_s) && p.start_s >= 0))
    throw std::invalid_argument(fmt::format("push study: --push-start must be >= 0 s, got {}", p.start_s));
  positive("--push-duration", p.duration_s, "s");
  positive("--recovery", p.recovery_s, "s");
  if (!(p.resolution > 0 && p.resolution < 1))
    throw std::invalid_argument(fmt::format("push study: --push-resolution must be in (0, 1), got {}", p.resolution));
  if (p.directions.empty()) throw std::invalid_argument("push study: --push-directions is empty");
  for (std::size_t i = 0; i < p.directions.size(); ++i) {
    const PushDirection& d = push_direction(p.directions[i]);
    for (std::size_t j = 0; j < i; ++j)
      if (push_direction(p.directions[j]).name == d.name)
        throw std::invalid_argument("push study: direction " + d.name + " given twice");
  }
  for (const double f : p.check_fractions)
    if (!(f > 0 && f < 1))
      throw std::invalid_argument(fmt::format("push study: every check fraction must be in (0, 1), got {}", f));
}

bool back_at_rest(const RunSummary& s, double omega0_per_s) {
  return s.final_com_error_m + s.final_com_speed_mps / omega0_per_s <= kRecoveredOffset_m;  // NaN: false
}

double active_inequality_share(const RunSummary& s) {
  return s.active_set.periods_with_inequality >= 0 && s.control_periods > 0
             ? static_cast<double>(s.active_set.periods_with_inequality) / s.control_periods
             : kNaN;
}

bool walk_survived(const RunSummary& s) {
  return !s.fell && s.walk && s.walk->steps_completed == s.walk->steps_planned && s.walk->stopped_on_both_feet;
}

bool push_survived(const RunSummary& s, double omega0_per_s) {
  if (s.scenario == Scenario::walk) return walk_survived(s);
  return !s.fell && back_at_rest(s, omega0_per_s);
}

double walk_push_start_s(const WalkConfig& walk, double push_duration_s) {
  const control::walking::FootstepPlanConfig& p = walk.plan;
  const int step = (p.steps + 1) / 2;  // 1-based
  const double lift = p.initial_double_support_s + (step - 1) * p.step_duration_s;
  return lift + 0.5 * (p.step_duration_s - p.double_support_s) - 0.5 * push_duration_s;
}

StandingGeometry measure_walking_geometry(const RunConfig& walk, double t_s) {
  RunConfig c = walk;
  c.push.reset();
  c.record_qp_dir.clear();
  c.duration_s = t_s;
  RunTrace trace;
  const RunSummary s = run_simulation(c, "", &trace);
  if (s.fell || trace.walk.empty())
    throw std::runtime_error(fmt::format("push study: the unpushed walk fell before t = {:g} s", t_s));
  const model::Model model = model::Model::load(c.robot.empty() ? model::default_robot_path() : c.robot);
  sim::Simulator simulator(model.description());
  simulator.reset(trace.final_q, Eigen::VectorXd::Zero(model.nv()));
  model::Data data(model);
  model::compute_terms(model, data, trace.final_q, Eigen::VectorXd::Zero(model.nv()));
  StandingGeometry g;
  g.mass_kg = model.total_mass();
  g.gravity_mps2 = model.gravity().norm();
  g.com_m = data.com;
  g.push_point_m = simulator.body_com();
  const std::vector<Eigen::Vector3d> corners = simulator.contact_points();  // left 4, right 4
  const WalkSample& at = trace.walk.back();
  const std::size_t half = corners.size() / 2;
  for (std::size_t i = 0; i < corners.size(); ++i)
    if (i < half ? at.left_active : at.right_active) g.contact_points_m.push_back(corners[i]);
  std::vector<Eigen::Vector2d> xy;
  for (const auto& p : g.contact_points_m) {
    g.support_height_m += p.z() / static_cast<double>(g.contact_points_m.size());
    xy.push_back(p.head<2>());
  }
  g.support_polygon = convex_hull(xy);
  return g;
}

PushBound push_bound(const StandingGeometry& g, const PushDirection& d, double duration_s) {
  PushBound b;
  b.edge_distance_m = g.edge_distance_m(d.u);
  if (!(b.edge_distance_m >= 0)) {  // the CoM outside its support polygon: no bound
    b.impulsive_Ns = b.impulse_Ns = b.impulse_at_push_height_Ns = kNaN;
    return b;
  }
  const Pendulum p = g.pendulum();
  b.impulsive_Ns = capture_impulse_limit_Ns(p, b.edge_distance_m, 0);
  b.impulse_Ns = capture_impulse_limit_Ns(p, b.edge_distance_m, duration_s);
  b.impulse_at_push_height_Ns = capture_impulse_limit_Ns(p, b.edge_distance_m, duration_s, g.push_height_ratio());
  return b;
}

double PushLimit::limit_impulse_Ns() const {
  const double T = runs.empty() || !runs.front().config.push ? kNaN : runs.front().config.push->duration_s;
  return search.limit_N() * T;
}

RunConfig push_run_config(const RunConfig& base, const PushStudyOptions& p, const PushDirection& d, double force_N) {
  RunConfig c = base;
  // The walk runs its whole plan: survived means it completes its steps and stops.
  c.duration_s = base.scenario == Scenario::walk ? 0 : run_duration_s(p);
  c.record_qp_dir.clear();
  c.push = sim::Push{Eigen::Vector3d(d.u.x() * force_N, d.u.y() * force_N, 0), p.start_s, p.duration_s, ""};
  return c;
}

const PushCase* PushResult::find(const std::string& role) const {
  for (const auto& c : cases)
    if (c.role == role) return &c;
  return nullptr;
}

std::vector<double> PushResult::margin_ratios(const std::string& role) const {
  std::vector<double> out(directions.size(), kNaN);
  const PushCase *ref = find("reference"), *cheap = find(role);
  if (!ref || !cheap || !ref->searched() || !cheap->searched()) return out;
  for (std::size_t i = 0; i < out.size(); ++i) {
    const double a = ref->limits[i].limit_impulse_Ns(), b = cheap->limits[i].limit_impulse_Ns();
    out[i] = a > 0 ? b / a : kNaN;
  }
  return out;
}

double PushResult::smallest_margin_ratio(const std::string& role) const {
  const std::vector<double> m = margin_ratios(role);
  double smallest = kNaN;
  for (const double x : m) {
    if (std::isnan(x)) return kNaN;
    smallest = std::isnan(smallest) ? x : std::min(smallest, x);
  }
  return smallest;
}

bool PushResult::cheapest_keeps_most_of_the_margin() const { return smallest_margin_ratio() >= kMostOfTheMargin; }

bool RobustScreen::all() const {
  return meets_budget && !survived.empty() && std::all_of(survived.begin(), survived.end(), [](bool b) { return b; });
}

namespace {

// The push study's runs go through its own store (the push runs share no configuration with the other
// studies), counted in r.
std::vector<RunSummary> execute_push_runs(const StudyOptions& o, const std::vector<RunJob>& jobs, const std::string& label,
                                          PushResult& r) {
  const RunStore store((fs::path(study_dir(o, "push")) / "runs").string());
  BatchStats stats;
  std::vector<RunSummary> out = run_batch(jobs, store, runner(o), batch_options(o, label), &stats);
  r.runs_total += static_cast<int>(jobs.size());
  r.runs_executed += stats.executed;
  return out;
}

}  // namespace

PushResult measure_push(const StudyOptions& o, const std::vector<std::pair<std::string, RunConfig>>& cases) {
  validate(o);
  validate(o.push);
  if (o.push.scenario != to_string(o.base.scenario))
    throw std::invalid_argument(fmt::format("push study: the pushes' scenario '{}' is not the study's '{}'",
                                            o.push.scenario, to_string(o.base.scenario)));
  const qp::Stopwatch wall;
  PushResult r;
  r.options = o.push;
  r.quick = o.quick;
  r.geometry = o.base.scenario == Scenario::walk ? measure_walking_geometry(reference_config(o), o.push.start_s)
                                                 : measure_standing_geometry(o.robot);
  for (const auto& name : o.push.directions) {
    r.directions.push_back(push_direction(name));
    r.bounds.push_back(push_bound(r.geometry, r.directions.back(), o.push.duration_s));
  }
  const double omega0 = r.geometry.pendulum().omega0();
  const auto execute = [&](const std::vector<RunJob>& jobs, const std::string& label) {
    return execute_push_runs(o, jobs, label, r);
  };

  // Without a push first: a configuration that falls by itself has no push limit to search.
  std::vector<RunJob> jobs;
  for (const auto& [role, config] : cases) {
    RunConfig c = config;
    c.duration_s = c.scenario == Scenario::walk ? 0 : run_duration_s(o.push);
    c.record_qp_dir.clear();
    c.push.reset();
    jobs.push_back(RunJob{c, "", "", true});
    r.cases.push_back(PushCase{role, config, {}, {}});
  }
  const std::vector<RunSummary> unpushed = execute(jobs, "push: no push");
  for (std::size_t i = 0; i < r.cases.size(); ++i) {
    PushCase& pc = r.cases[i];
    pc.unpushed = {jobs[i].config, unpushed[i]};
    if (!push_survived(unpushed[i], omega0)) {
      log_line(o, fmt::format("frugal: push study: the {} does not stay at rest without a push; not searched",
                              describe_case(pc)));
      continue;
    }
    for (std::size_t d = 0; d < r.directions.size(); ++d)
      pc.limits.push_back(PushLimit{r.directions[d], ForceSearch(search_settings(o.push, r.bounds[d])), {}, {}, {}});
  }

  // Every search's pending forces as one batch per round, until all are done.
  for (int round = 1;; ++round) {
    jobs.clear();
    std::vector<std::pair<PushLimit*, double>> of;
    for (auto& pc : r.cases)
      for (auto& l : pc.limits)
        for (const double f : l.search.pending()) {
          jobs.push_back(RunJob{push_run_config(pc.config, o.push, l.direction, f), "", "", true});
          of.emplace_back(&l, f);
        }
    if (jobs.empty()) break;
    const std::vector<RunSummary> runs = execute(jobs, fmt::format("push: round {}", round));
    for (std::size_t k = 0; k < runs.size(); ++k) {
      of[k].first->search.record(of[k].second, push_survived(runs[k], omega0), runs[k].qp_failures);
      of[k].first->runs.push_back({jobs[k].config, runs[k]});
    }
  }

  // The runs at each limit and just above it again, for their trajectories (kept once written).
  jobs.clear();
  std::vector<std::optional<RunRecord>*> slots;
  for (auto& pc : r.cases)
    for (auto& l : pc.limits) {
      const std::pair<const RunRecord*, std::optional<RunRecord>*> wanted[] = {
          {run_of(l, l.search.at_limit()), &l.at_limit}, {run_of(l, l.search.above_limit()), &l.above_limit}};
      const char* which[] = {"limit", "above"};
      for (int w = 0; w < 2; ++w) {
        if (!wanted[w].first) continue;
        const std::string dir = trajectory_dir(o, pc, l, which[w]);
        jobs.push_back(RunJob{wanted[w].first->config, "", dir, fs::is_regular_file(dir + "/trajectory.csv")});
        slots.push_back(wanted[w].second);
      }
    }
  const std::vector<RunSummary> again = execute(jobs, "push: trajectories");
  for (std::size_t k = 0; k < again.size(); ++k) *slots[k] = RunRecord{jobs[k].config, again[k]};
  r.wall_time_s = wall.elapsed_s();
  return r;
}

void write_push(const StudyOptions& o, const PushResult& r) {
  const std::string dir = study_dir(o, "push");
  ensure_directory(dir);
  const double T = r.options.duration_s;

  const double omega0 = r.geometry.pendulum().omega0();
  Table trials(with_run_columns({"role", "direction", "trial", "force_N", "impulse_Ns", "survived", "back_at_rest",
                                 "final_com_error_m", "final_com_speed_mps", "control_periods",
                                 "qp_active_inequality_periods", "active_inequality_share", "active_inequalities_max",
                                 "qp_iterations_max"},
                                parse_scenario(r.options.scenario)));
  Table limits({"role", "direction", "edge_distance_m", "bound_impulsive_Ns", "bound_Ns", "bound_at_push_height_Ns",
                "initial_N", "lower_N", "upper_N", "limit_N", "limit_impulse_Ns", "limit_over_bound",
                "limit_over_bound_at_push_height", "non_monotone",
                "limit_qp_failures", "limit_without_qp_failure_N", "survived_runs_with_qp_failures", "trials",
                "cheapest_over_reference", "unpushed_active_inequality_share", "limit_active_inequality_share",
                "limit_active_inequalities_max", "limit_qp_iterations_max", "above_N", "above_fell",
                "above_qp_failures", "above_active_inequality_share"});
  const std::vector<double> ratios = r.margin_ratios(), robust_ratios = r.margin_ratios("robust");
  for (const auto& pc : r.cases)
    for (std::size_t d = 0; d < pc.limits.size(); ++d) {
      const PushLimit& l = pc.limits[d];
      int with_failures = 0;
      for (std::size_t i = 0; i < l.runs.size(); ++i) {
        const ForceTrial& t = l.search.trials()[i];
        with_failures += t.survived && t.qp_failures > 0;
        const RunSummary& s = l.runs[i].run;
        trials.row().add(pc.role).add(l.direction.name).add(static_cast<int>(i + 1)).add(t.force_N).add(t.force_N * T)
            .add(t.survived).add(back_at_rest(s, omega0)).add(s.final_com_error_m).add(s.final_com_speed_mps)
            .add(s.control_periods).add(s.active_set.periods_with_inequality).add(active_inequality_share(s))
            .add(s.active_set.inequalities_max).add(s.active_set.changes_max);
        add_run_cells(trials, l.runs[i]);
      }
      const PushBound& b = r.bounds[d];
      const ForceTrial* at = l.search.at_limit();
      limits.row().add(pc.role).add(l.direction.name).add(b.edge_distance_m).add(b.impulsive_Ns).add(b.impulse_Ns)
          .add(b.impulse_at_push_height_Ns).add(l.search.settings().initial_N).add(l.search.lower_N())
          .add(l.search.upper_N()).add(l.search.limit_N()).add(l.limit_impulse_Ns())
          .add(l.limit_impulse_Ns() / b.impulse_Ns).add(l.limit_impulse_Ns() / b.impulse_at_push_height_Ns)
          .add(l.search.non_monotone());
      if (at) limits.add(at->qp_failures);
      else limits.add_empty();
      limits.add(l.search.limit_without_qp_failure_N()).add(with_failures).add(static_cast<int>(l.runs.size()));
      if (pc.role == "cheapest") limits.add(ratios[d]);
      else if (pc.role == "robust") limits.add(robust_ratios[d]);
      else limits.add_empty();
      limits.add(active_inequality_share(pc.unpushed.run));
      if (const RunRecord* a = run_of(l, at)) {
        limits.add(active_inequality_share(a->run)).add(a->run.active_set.inequalities_max).add(a->run.active_set.changes_max);
      } else {
        limits.add_empty().add_empty().add_empty();
      }
      if (const RunRecord* a = run_of(l, l.search.above_limit())) {
        limits.add(l.search.above_limit()->force_N).add(a->run.fell).add(a->run.qp_failures)
            .add(active_inequality_share(a->run));
      } else {
        limits.add_empty().add_empty().add_empty().add_empty();
      }
    }
  write_text(dir + "/trials.csv", trials.csv());
  write_text(dir + "/limits.csv", limits.csv());

  // Figure 1: per direction, the measured limits beside the capture-point bounds.
  const PushCase *ref = r.find("reference"), *cheap = r.find("cheapest");
  const auto limit_of = [](const PushCase* c, std::size_t d) {
    return c && c->searched() ? c->limits[d].limit_impulse_Ns() : kNaN;
  };
  Table bars({"i", "reference_Ns", "cheapest_Ns", "bound_Ns", "bound_at_push_height_Ns", "bound_impulsive_Ns"});
  std::string xtics;
  for (std::size_t d = 0; d < r.directions.size(); ++d) {
    bars.row().add(static_cast<int>(d)).add(limit_of(ref, d)).add(limit_of(cheap, d)).add(r.bounds[d].impulse_Ns)
        .add(r.bounds[d].impulse_at_push_height_Ns).add(r.bounds[d].impulsive_Ns);
    xtics += fmt::format("{}'{} {}' {}", d ? ", " : "", r.directions[d].label, r.directions[d].name, d);
  }
  write_text(dir + "/limits.dat", bars.dat());
  Panel p;
  p.title = fmt::format("largest impulse survived, {:g} s push on the torso", T);
  p.xlabel = "push direction (world; the robot faces +x)";
  p.ylabel = "impulse J = F T [N s]";
  p.key = "outside right top";
  p.commands = {"set style fill solid 0.7 border -1", "set boxwidth 0.3", "set xtics (" + xtics + ")",
                fmt::format("set xrange [-0.6:{}]", r.directions.size() - 0.4), "set yrange [0:*]", "set grid noxtics"};
  if (ref) p.series.push_back({describe_case(*ref), "limits.dat", "($1-0.16):2", "boxes", "lc rgb '#1f77b4'"});
  if (cheap) p.series.push_back({describe_case(*cheap), "limits.dat", "($1+0.16):3", "boxes", "lc rgb '#d62728'"});
  p.series.push_back({"capture-point bound, force through the CoM", "limits.dat", "1:4:(0.38)", "xerrorbars",
                      "pt 7 ps 0.8 lw 3 lc rgb '#2ca02c'"});
  p.series.push_back({"capture-point bound, force at the torso's height", "limits.dat", "1:5:(0.38)", "xerrorbars",
                      "pt 7 ps 0.8 lw 3 lc rgb '#9467bd'"});
  p.series.push_back({"impulsive bound m ω0 d (T → 0)", "limits.dat", "1:6:(0.38)", "xerrorbars",
                      "pt 1 ps 0.8 lw 1 lc rgb '#555555'"});
  Figure limits_fig;
  limits_fig.width_px = 1500;
  limits_fig.height_px = 620;
  limits_fig.title = "Push recovery of the standing robot: measured limit and capture-point bound";
  limits_fig.panels = {p};
  render_figure(limits_fig, dir, "limits");

  // Figure 2: per direction, the CoM and the capture point along the push at the limit and just above.
  std::vector<Panel> panels;
  for (std::size_t d = 0; d < r.directions.size(); ++d) {
    Panel c;
    c.title = fmt::format("{} ({})", r.directions[d].label, r.directions[d].name);
    c.xlabel = "time t [s]";
    c.ylabel = "along the push [m] (from the nominal CoM)";
    c.key = "top left";
    const double t0 = r.options.start_s, t1 = r.options.start_s + T;
    c.commands = {fmt::format("set xrange [{}:{}]", std::max(0.0, t0 - 0.3), runs_duration_s(r)),
                  fmt::format("set arrow from {0},graph 0 to {0},graph 1 nohead lc rgb '#999999'", t0),
                  fmt::format("set arrow from {0},graph 0 to {0},graph 1 nohead lc rgb '#999999'", t1),
                  fmt::format("set yrange [*:{}]", 2.5 * r.bounds[d].edge_distance_m)};
    const char* colors[] = {"#1f77b4", "#d62728"};
    for (std::size_t k = 0; k < r.cases.size() && k < 2; ++k) {
      const PushCase& pc = r.cases[k];
      if (!pc.searched()) continue;
      const PushLimit& l = pc.limits[d];
      for (const auto& [which, rec] : {std::pair{"limit", &l.at_limit}, std::pair{"above", &l.above_limit}}) {
        if (!*rec) continue;
        const std::string traj = trajectory_dir(o, pc, l, which) + "/trajectory.csv";
        if (!fs::is_regular_file(traj)) continue;
        const std::string dat = fmt::format("com_{}_{}_{}.dat", pc.role, l.direction.label, which);
        write_text(dir + "/" + dat, com_dat(traj, r.geometry, l.direction.u));
        const double J = (*rec)->config.push->force_world_N.norm() * T;
        const bool limit = std::string(which) == "limit";
        const char* outcome = limit ? "" : (*rec)->run.fell ? " (fell)" : " (not back at rest)";
        c.series.push_back({fmt::format("{} CoM, J = {:.3g} N s{}", pc.role, J, outcome), dat, "1:2",
                            "lines", fmt::format("lw {} {}lc rgb '{}'", limit ? 2 : 1, limit ? "" : "dt 3 ", colors[k])});
        if (limit)
          c.series.push_back({fmt::format("{} capture point", pc.role), dat, "1:3", "lines",
                              fmt::format("lw 1 dt 2 lc rgb '{}'", colors[k])});
      }
    }
    c.thresholds.push_back({r.bounds[d].edge_distance_m, "support polygon's edge", "#2ca02c"});
    panels.push_back(c);
  }
  Figure com_fig;
  com_fig.cols = panels.size() > 1 ? 2 : 1;
  com_fig.rows = static_cast<int>((panels.size() + 1) / 2);
  com_fig.width_px = 700 * com_fig.cols;
  com_fig.height_px = 520 * com_fig.rows;
  com_fig.title = "CoM and capture point along the push, at the limit (solid) and just above it (dotted, not survived)";
  com_fig.panels = panels;
  render_figure(com_fig, dir, "com");

  write_summary(dir, "push", to_json(r));
}

namespace {

// Per grid point: its configuration, the unpushed run judged against the budget, one push per direction.
RobustScreen screen_robust(const StudyOptions& o, PushResult& r, const RunConfig& config) {
  const PushCase* ref = r.find("reference");
  const double omega0 = r.geometry.pendulum().omega0();
  std::vector<RunJob> jobs{RunJob{config, "", "", true}};
  for (std::size_t d = 0; d < r.directions.size(); ++d) {
    const double force = PushResult::kMostOfTheMargin * ref->limits[d].search.limit_N();
    jobs.push_back(RunJob{push_run_config(config, o.push, r.directions[d], force), "", "", true});
  }
  const std::vector<RunSummary> runs = execute_push_runs(
      o, jobs, fmt::format("push: screening {} for the margin", describe(config)), r);
  RobustScreen screen;
  screen.config = config;
  const Judgement j = judge(default_budget(o.base.scenario), runs[0]);
  screen.meets_budget = j.meets;
  screen.failure = j.failure;
  for (std::size_t d = 0; d < r.directions.size(); ++d) {
    screen.survived.push_back(push_survived(runs[d + 1], omega0));
    screen.qp_failures.push_back(runs[d + 1].qp_failures);
  }
  return screen;
}

// The path from the cheapest toward the reference (RobustChoice): the reference's solver settings, then the
// update ratio down to 1 at the cheapest's frequency, then the frequency up to the reference's at r = 1;
// bisection along it, the last first.
RobustChoice choose_robust(const StudyOptions& o, PushResult& r, const RunConfig& cheapest) {
  RobustChoice choice;
  const RunConfig reference = reference_config(o);
  const double f0 = cheapest.controller.control_frequency_hz, f1 = reference.controller.control_frequency_hz;
  // First the reference's solver settings: an iteration limit or a tolerance that never binds unpushed
  // can fail the QPs of a pushed robot, and restoring them costs nothing where they do not bind.
  RunConfig base = cheapest;
  base.controller.qp = reference.controller.qp;
  if (to_json(base) != to_json(cheapest)) choice.path.push_back(base);
  for (int ratio = cheapest.controller.update_ratio - 1; ratio >= 1; --ratio) {
    RunConfig c = base;
    c.controller.update_ratio = ratio;
    choice.path.push_back(c);
  }
  if (f1 > f0) {
    // The tuner's own frequency lever sets f and scales the gains ∝ f² from the cheapest's.
    const Lever frequency = default_levers(cheapest, false, 1).front();
    const int steps = std::max(2, static_cast<int>(std::ceil(4 * std::log2(f1 / f0))));  // 4 per octave
    double last = f0;
    for (int i = 1; i <= steps; ++i) {
      const double f = std::round(f0 * std::pow(f1 / f0, static_cast<double>(i) / steps));
      if (f <= last) continue;
      last = f;
      RunConfig c = base;
      frequency.apply(c, f, base);
      c.controller.update_ratio = 1;
      choice.path.push_back(c);
    }
  }
  if (choice.path.empty()) return choice;
  // Index 0 of the bisection is the cheapest itself (known not to keep the margin), i the path's i − 1.
  std::size_t lo = 0, hi = choice.path.size();
  const auto screen = [&](std::size_t i) {
    choice.screened.push_back(screen_robust(o, r, choice.path[i - 1]));
    return choice.screened.back().all();
  };
  if (!screen(hi)) return choice;
  int best = 0;
  while (hi - lo > 1) {
    const std::size_t mid = (lo + hi) / 2;
    if (screen(mid)) {
      hi = mid;
      best = static_cast<int>(choice.screened.size()) - 1;
    } else {
      lo = mid;
    }
  }
  choice.chosen = best;
  return choice;
}

}  // namespace

PushResult run_push_study(const StudyOptions& o, std::optional<RunConfig> cheapest) {
  validate(o);
  validate(o.push);
  const qp::Stopwatch wall;
  std::string source = "given";
  // The walk's cheapest configuration comes from the tuner (issue 20): pushed only when given.
  if (!cheapest && o.base.scenario == Scenario::walk) source = "none";
  else if (!cheapest) cheapest = find_cheapest_config(o, source);
  std::vector<std::pair<std::string, RunConfig>> cases = {{"reference", reference_config(o)}};
  if (cheapest) cases.emplace_back("cheapest", *cheapest);
  PushResult r = measure_push(o, cases);
  const PushCase *ref = r.find("reference"), *cheap = r.find("cheapest");
  if (ref && ref->searched() && cheap && cheap->searched() && !r.cheapest_keeps_most_of_the_margin()) {
    log_line(o, fmt::format("frugal: push study: the cheapest keeps {:.0f} % of the reference's margin; looking for "
                            "the least change toward the reference that keeps most of it",
                            100 * r.smallest_margin_ratio()));
    const int searched_total = r.runs_total;
    RobustChoice choice = choose_robust(o, r, *cheapest);
    if (choice.chosen >= 0) {
      const RunConfig robust = choice.screened[static_cast<std::size_t>(choice.chosen)].config;
      cases.emplace_back("robust", robust);
      // The reference's and the cheapest's runs come from the store: counted once, executed once.
      PushResult with_robust = measure_push(o, cases);
      with_robust.runs_total += r.runs_total - searched_total;
      with_robust.runs_executed += r.runs_executed;
      r = std::move(with_robust);
      choice.effort = measure_headline(o, {robust});
    }
    r.robust = std::move(choice);
    r.wall_time_s = wall.elapsed_s();
  }
  r.cheapest_source = source;
  write_push(o, r);
  return r;
}

namespace {

json robust_json(const PushResult& r) {
  const RobustChoice& c = *r.robust;
  json screened = json::array();
  for (const RobustScreen& x : c.screened) {
    json survived = json::object(), failures = json::object();
    for (std::size_t d = 0; d < r.directions.size(); ++d) {
      survived[r.directions[d].name] = static_cast<bool>(x.survived[d]);
      failures[r.directions[d].name] = x.qp_failures[d];
    }
    screened.push_back({{"configuration", describe(x.config)},
                        {"control_frequency_hz", x.config.controller.control_frequency_hz},
                        {"update_ratio", x.config.controller.update_ratio},
                        {"meets_budget", x.meets_budget},
                        {"failure", x.failure},
                        {"survived", survived},
                        {"qp_failures", failures}});
  }
  json path = json::array();
  for (const RunConfig& x : c.path) path.push_back(describe(x));
  json j = {{"path", path}, {"screened", screened}, {"chosen", c.chosen >= 0},
            {"margin_ratios", json::array()},
            {"smallest_margin_ratio", nan_to_null(r.smallest_margin_ratio("robust"))}, {"effort", nullptr}};
  for (const double m : r.margin_ratios("robust")) j["margin_ratios"].push_back(nan_to_null(m));
  j["keeps_most_of_the_margin"] = r.smallest_margin_ratio("robust") >= PushResult::kMostOfTheMargin;
  if (c.chosen >= 0) j["configuration"] = describe(c.screened[static_cast<std::size_t>(c.chosen)].config);
  if (c.effort) {
    const HeadlineResult& h = *c.effort;
    const TimedConfig* robust = h.cheapest();
    j["effort"] = {{"repetitions", h.repetitions},
                   {"meets_accuracy", robust != nullptr},
                   {"reference_qp_ms_per_s", to_json(h.reference.qp())},
                   {"reference_controller_ms_per_s", to_json(h.reference.controller())},
                   {"qp_ms_per_s", h.candidates.empty() ? json(nullptr) : to_json(h.candidates.front().qp())},
                   {"controller_ms_per_s", h.candidates.empty() ? json(nullptr) : to_json(h.candidates.front().controller())},
                   {"qp_effort_reduction", nan_to_null(h.effort_reduction())},
                   {"controller_effort_reduction", nan_to_null(h.controller_effort_reduction())},
                   {"qp_ratio", to_json(h.qp_ratio())},
                   {"controller_ratio", to_json(h.controller_ratio())}};
  }
  return j;
}

}  // namespace

json to_json(const PushResult& r) {
  const StandingGeometry& g = r.geometry;
  const Pendulum lip = g.pendulum();
  json polygon = json::array(), directions = json::array(), cases = json::array();
  for (const auto& v : g.support_polygon) polygon.push_back({v.x(), v.y()});
  const std::vector<double> ratios = r.margin_ratios();
  for (std::size_t d = 0; d < r.directions.size(); ++d) {
    const PushBound& b = r.bounds[d];
    directions.push_back({{"name", r.directions[d].name},
                          {"label", r.directions[d].label},
                          {"u", {r.directions[d].u.x(), r.directions[d].u.y()}},
                          {"edge_distance_m", nan_to_null(b.edge_distance_m)},
                          {"bound_impulsive_Ns", nan_to_null(b.impulsive_Ns)},
                          {"bound_Ns", nan_to_null(b.impulse_Ns)},
                          {"bound_at_push_height_Ns", nan_to_null(b.impulse_at_push_height_Ns)},
                          {"cheapest_over_reference", nan_to_null(ratios[d])}});
  }
  for (const auto& pc : r.cases) {
    json limits = json::array();
    for (std::size_t d = 0; d < pc.limits.size(); ++d) {
      const PushLimit& l = pc.limits[d];
      json trials = json::array();
      for (std::size_t i = 0; i < l.runs.size(); ++i) {
        const ForceTrial& t = l.search.trials()[i];
        const RunSummary& s = l.runs[i].run;
        trials.push_back({{"force_N", t.force_N},
                          {"impulse_Ns", t.force_N * r.options.duration_s},
                          {"survived", t.survived},
                          {"fell", s.fell},
                          {"fall_time_s", s.fell ? json(s.fall_time_s) : json(nullptr)},
                          {"final_com_error_m", nan_to_null(s.final_com_error_m)},
                          {"final_com_speed_mps", nan_to_null(s.final_com_speed_mps)},
                          {"qp_failures", t.qp_failures},
                          {"qp_iterations_mean", s.qp_iterations_mean},
                          {"constraints", constraint_json(s)}});
      }
      const auto run_or_null = [](const std::optional<RunRecord>& x) {
        if (!x) return json(nullptr);
        json j = to_json(*x);
        j["constraints"] = constraint_json(x->run);
        return j;
      };
      limits.push_back({{"direction", l.direction.name},
                        {"initial_N", l.search.settings().initial_N},
                        {"bracketed", l.search.bracketed()},
                        {"lower_N", l.search.lower_N()},
                        {"upper_N", nan_to_null(l.search.upper_N())},
                        {"limit_N", l.search.limit_N()},
                        {"limit_impulse_Ns", nan_to_null(l.limit_impulse_Ns())},
                        {"limit_over_bound", nan_to_null(l.limit_impulse_Ns() / r.bounds[d].impulse_Ns)},
                        {"limit_over_bound_at_push_height",
                         nan_to_null(l.limit_impulse_Ns() / r.bounds[d].impulse_at_push_height_Ns)},
                        {"non_monotone", l.search.non_monotone()},
                        {"limit_without_qp_failure_N", l.search.limit_without_qp_failure_N()},
                        {"at_limit", run_or_null(l.at_limit)},
                        {"above_limit", run_or_null(l.above_limit)},
                        {"trials", trials}});
    }
    cases.push_back({{"role", pc.role},
                     {"config", to_json(pc.config)},
                     {"unpushed", to_json(pc.unpushed)},
                     {"unpushed_constraints", constraint_json(pc.unpushed.run)},
                     {"searched", pc.searched()},
                     {"limits", limits}});
  }
  const json figures = {"push/limits.png", "push/com.png"};
  return {{"study", "push"},
          {"criterion", fmt::format("survived: no fall within the recovery window after the push, and back at rest at its "
                                    "end (e_CoM + |CoM velocity| / omega0 <= {:g} m); QP failures reported apart",
                                    kRecoveredOffset_m)},
          {"quick", r.quick},
          {"push",
           {{"scenario", r.options.scenario},
            {"start_s", r.options.start_s},
            {"duration_s", r.options.duration_s},
            {"recovery_s", r.options.recovery_s},
            {"run_duration_s", runs_duration_s(r)},
            {"resolution", r.options.resolution},
            {"check_fractions", r.options.check_fractions},
            {"body", "torso"}}},
          {"geometry",
           {{"mass_kg", g.mass_kg},
            {"gravity_mps2", g.gravity_mps2},
            {"com_m", {g.com_m.x(), g.com_m.y(), g.com_m.z()}},
            {"com_height_m", lip.com_height_m},
            {"omega0_per_s", lip.omega0()},
            {"push_point_m", {g.push_point_m.x(), g.push_point_m.y(), g.push_point_m.z()}},
            {"push_height_ratio", g.push_height_ratio()},
            {"support_polygon_m", polygon}}},
          {"directions", directions},
          {"cases", cases},
          {"cheapest_source", r.cheapest_source},
          {"smallest_margin_ratio", nan_to_null(r.smallest_margin_ratio())},
          {"cheapest_keeps_most_of_the_margin", r.cheapest_keeps_most_of_the_margin()},
          {"most_of_the_margin", PushResult::kMostOfTheMargin},
          {"robust", r.robust ? robust_json(r) : json(nullptr)},
          {"runs", {{"total", r.runs_total}, {"executed", r.runs_executed}}},
          {"wall_time_s", r.wall_time_s},
          {"figures", figures}};
}

}  // namespace frugal::experiment

#pragma once
// A cheap, deterministic stand-in for run_simulation with the qualitative shape of the real loop, so
// that the study drivers (sweeps, rules, resume, files, report) are tested in milliseconds:
//   hand errors grow with the distance of log2 k from a per-frequency optimum, with 200/f, and beyond
//   a per-frequency knee r > f/9 in the update ratio; noise adds to every error; a gain far above
//   the optimum or a noise ≥ 1 makes the robot fall; QP effort = solves + factorizations per second;
//   a push falls when its impulse exceeds push_limit_Ns (larger sideways, smaller below 200 Hz), and
//   the QPs of a pushed run have active inequalities, those of an unpushed one none;
//   the state-triggered refresh (threshold T) refreshes f/min(r, f T) times per second and is as
//   accurate as a fixed ratio of min(r, f T/4) (its refreshes fall where they are needed); an iteration cap k
//   makes the solves cheaper (×0.3 + 0.1 min(k, 7)) and the hand errors a little larger, and a pushed
//   robot with k ≤ 2 falls (the inequalities a push needs are left out).
#include <atomic>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "experiment/io.hpp"
#include "experiment/run.hpp"
#include "experiment/study.hpp"
#include "experiment/study_scenario.hpp"

namespace frugal::testing {

struct FakeLoop {
  std::atomic<int> calls{0};

  static double k_opt(double f) { return 18000.0 * 1.2 * (f / 200) * (f / 200); }
  static int r_knee(double f) { return std::max(1, static_cast<int>(std::lround(f / 9))); }

  // The largest impulse [N s] a fake run survives: 20 N s forward or backward, 30 N s sideways, 0.8× that
  // below 200 Hz.
  static double push_limit_Ns(const experiment::RunConfig& c) {
    const Eigen::Vector3d& f = c.push->force_world_N;
    const double sideways = f.norm() > 0 ? std::abs(f.y()) / f.norm() : 0;
    return (20 + 10 * sideways) * (c.controller.control_frequency_hz < 200 ? 0.8 : 1.0);
  }

  experiment::RunSummary operator()(const experiment::RunConfig& c, const std::string& out_dir) {
    ++calls;
    const auto& k = c.controller;
    experiment::RunSummary s;
    s.scenario = c.scenario;
    s.control_frequency_hz = k.control_frequency_hz;
    s.hand_gain = k.hand.gain;
    s.update_ratio = k.update_ratio;
    s.noise = k.noise;
    s.seed = k.seed;
    s.duration_s = c.duration_s;
    const double f = k.control_frequency_hz;
    // The scenario's tracked gain (the walk: the feet's) around an optimum scaled from the square's.
    const experiment::StudyScenario& sc = experiment::study_scenario(c.scenario);
    const double dk = std::log2(experiment::tracked_gain(c.scenario, k) /
                                (k_opt(f) * sc.standard_gain / experiment::paper::kStandardHandGain));
    const bool triggered = k.refresh_trigger == control::RefreshTrigger::State;
    // The interval between refreshes as far as accuracy goes, and the refreshes' mean interval (cost).
    const double r_acc = triggered ? std::min<double>(k.update_ratio, f * k.refresh_threshold / 4) : k.update_ratio;
    const double r_cost = triggered ? std::min<double>(k.update_ratio, f * k.refresh_threshold) : k.update_ratio;
    const double knee = r_acc > r_knee(f) ? 1 + 0.3 * (r_acc - r_knee(f)) : 1.0;
    const double capped = k.iteration_cap > 0 ? 1 + 0.2 / k.iteration_cap : 1.0;
    // A seed-dependent factor only where noise is present (the real loop's seed drives the noise only).
    const double jitter = k.noise > 0 ? 1 + 0.1 * static_cast<double>(k.seed % 3) : 1.0;
    const double base = 2e-4 * (200 / f) * (1 + 0.5 * dk * dk) * knee * capped;
    s.hand_position_m = {0.5 * base + k.noise * 1e-3 * jitter, base + k.noise * 2e-3 * jitter};
    s.hand_orientation_rad = {0.4 * base + k.noise * 1e-3 * jitter, 0.8 * base + k.noise * 2e-3 * jitter};
    s.com_m = {1e-4 + k.noise * 1e-3 * jitter, 2e-4 + k.noise * 3e-3 * jitter};
    s.posture_m = {5e-4 + k.noise * 1e-3 * jitter, 1e-3 + k.noise * 2e-3 * jitter};
    s.fell = k.noise >= 1 || dk > 2.2;
    s.active_set.periods_with_inequality = s.active_set.inequalities_max = 0;
    s.active_set.changes_max = 18;
    if (c.push) {
      const double J = c.push->force_world_N.norm() * c.push->duration_s;
      s.fell = s.fell || J > push_limit_Ns(c) || (k.iteration_cap > 0 && k.iteration_cap <= 2);
      s.active_set.periods_with_inequality = static_cast<int>(std::lround(J * k.control_frequency_hz / 100));
      s.active_set.inequalities_max = 4;
      s.active_set.changes_max = 30;
      s.qp_failures = J > 0.9 * push_limit_Ns(c) ? 1 : 0;
    }
    s.fall_time_s = s.fell ? 0.5 * c.duration_s : -1;
    if (!s.fell) {  // back at rest
      s.final_com_error_m = 1e-4;
      s.final_com_speed_mps = 0;
    }
    const double solve_ms = 0.02, factor_ms = 0.3;
    const double cap_factor = k.iteration_cap > 0 ? 0.3 + 0.1 * std::min(k.iteration_cap, 7) : 1.0;
    s.qp_solve_ms_per_s = f * solve_ms * (k.warm_start ? 0.5 : 1.0) * cap_factor + f / r_cost * factor_ms;
    s.controller_ms_per_s = s.qp_solve_ms_per_s + f * 0.05;
    s.qp_iterations_mean = k.warm_start ? 2 : 10;
    s.control_periods = static_cast<int>(std::lround(c.duration_s * f));
    s.meets_accuracy = !s.fell && s.hand_position_m.max < experiment::kHandPositionThreshold_m &&
                       s.hand_orientation_rad.max < experiment::kHandOrientationThreshold_rad &&
                       s.com_m.max < experiment::kComThreshold_m && s.posture_m.max < experiment::kPostureThreshold_m;
    if (c.scenario == experiment::Scenario::walk) {
      // The walk's measures from the same shapes, within its thresholds at the standard point.
      const auto& w = sc.measures;
      s.measures = {{w[0].name, s.com_m, w[0].threshold},
                    {w[1].name, s.hand_position_m, w[1].threshold},
                    {w[2].name, {10 * s.hand_orientation_rad.mean, 10 * s.hand_orientation_rad.max}, w[2].threshold},
                    {w[3].name, s.posture_m, w[3].threshold},
                    {w[4].name, {1e-4, 2e-4}, w[4].threshold},
                    {w[5].name, {0.04, 0.05, 0.03 - k.noise * 0.1}, w[5].threshold, true}};
      s.walk = experiment::WalkOutcome{8, s.fell ? 3 : 8, !s.fell, 0.0, 0};
      s.meets_accuracy = !s.fell;
      for (const auto& m : s.measures) s.meets_accuracy = s.meets_accuracy && m.met();
    }
    if (!out_dir.empty()) {
      // A square in the y–z plane, tracked with a small lag, in the runner's trajectory format.
      std::vector<experiment::TrajectorySample> samples;
      const int n = std::max(8, s.control_periods);
      for (int i = 0; i < n; ++i) {
        experiment::TrajectorySample t;
        t.t_s = i / f;
        const double phase = std::fmod(t.t_s / 4.0, 1.0) * 4;
        const int side = static_cast<int>(phase);
        const double u = phase - side;
        const double y[] = {u, 1, 1 - u, 0}, z[] = {0, u, 1, 1 - u};
        t.hand_reference_m = {0.3, 0.2 + 0.15 * y[side], 0.9 + 0.15 * z[side]};
        t.hand_m = t.hand_reference_m + Eigen::Vector3d(0, base, -base);
        t.e_hand_position_m = std::sqrt(2.0) * base;
        samples.push_back(t);
      }
      experiment::write_file_atomic(out_dir + "/trajectory.csv", experiment::trajectory_csv(samples));
    }
    return s;
  }
};

// Small, quiet study options that run the fake loop: 2 jobs, 2 seeds, 1 s runs, no snapshot.
inline experiment::StudyOptions quick_options(const std::string& dir, FakeLoop& fake) {
  experiment::StudyOptions o;
  o.out_dir = dir;
  o.jobs = 2;
  o.quick = true;
  o.seeds = 2;
  o.duration_s = 1.0;
  o.progress = false;
  o.render_snapshot = false;
  o.run = [&fake](const experiment::RunConfig& c, const std::string& d) { return fake(c, d); };
  return o;
}

// The fake loop with a controller slower than slow_below_hz resisting 1/weakness of the impulse it would
// (0.8 / weakness of the reference's below 200 Hz): a cheapest configuration there gives up the push margin.
inline experiment::RunFunction weak_below(FakeLoop& fake, double slow_below_hz, double weakness = 2) {
  return [&fake, slow_below_hz, weakness](const experiment::RunConfig& c, const std::string& d) {
    experiment::RunConfig felt = c;
    if (felt.push && felt.controller.control_frequency_hz < slow_below_hz) felt.push->force_world_N *= weakness;
    return fake(felt, d);
  };
}

// A configuration at f_hz where the fake stands and meets Table I (its optimal gain), refreshed every r.
inline experiment::RunConfig standing_at(const experiment::RunConfig& reference, double f_hz, int r) {
  experiment::RunConfig c = reference;
  c.controller.control_frequency_hz = f_hz;
  c.controller.update_ratio = r;
  c.controller.hand.gain = FakeLoop::k_opt(f_hz);
  return c;
}

}  // namespace frugal::testing

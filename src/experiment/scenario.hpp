#pragma once
// What the closed loop (run.cpp) asks of a scenario — the square or the walk: the loop owns the
// model, the simulator, the controller, the effort accounting and the fall; the scenario sets the
// controller's targets and contacts each period, measures its own accuracy on the simulated robot
// (with its own model::Data, outside the controller's timed effort) and writes its rows.
//
// Per control period at time t, with the simulator's state at the start of the period:
//   command(t)            targets and contacts for the coming step (before controller.step)
//   record(t, out, ...)   its measures of that state and its trajectory row (after the step, before
//                         the physics steps)
// then, once, finish(summary) fills the measures, meets_accuracy and what the scenario adds.
#include <memory>
#include <string>

#include "control/controller.hpp"
#include "experiment/run.hpp"
#include "model/model.hpp"
#include "sim/simulator.hpp"

namespace frugal::experiment {

// What the loop knows of a period that a scenario's row reports.
struct PeriodInfo {
  const control::StepOutput& out;
  int active_inequalities = 0;
};

// The solver's columns of a scenario's trajectory row (TrajectorySample, WalkSample): the same
// fields in both.
template <class Row>
void set_solver_columns(const PeriodInfo& period, Row& row) {
  const control::StepOutput& out = period.out;
  row.qp_status = out.status;
  row.qp_failed = out.qp_failed;
  row.refactorized = out.refactorized;
  row.qp_iterations = out.qp_iterations;
  row.qp_solve_us = out.qp_solve_us;
  row.controller_us = out.controller_us;
  row.active_inequalities = period.active_inequalities;
}

class ScenarioRun {
 public:
  virtual ~ScenarioRun() = default;
  virtual void command(double t_s, control::WholeBodyController& controller) = 0;
  virtual void record(double t_s, const control::WholeBodyController& controller, const PeriodInfo& period) = 0;
  // The loop's summary so far (fell, qp_failures, periods, effort) in; measures, meets_accuracy and
  // the scenario's own fields out.
  virtual void finish(RunSummary& summary) = 0;
  virtual std::string trajectory_csv() const = 0;
  virtual void hand_over(RunTrace& trace) = 0;  // moves its rows out
};

// The scenario of a configuration on a simulator and a controller reset at the robot's start state
// (both outlive the returned object). Throws std::invalid_argument for what only the robot tells
// (e.g. a walk whose feet are too close).
std::unique_ptr<ScenarioRun> start_scenario(const RunConfig& config, const model::Model& model,
                                            const sim::Simulator& sim, control::WholeBodyController& controller);
std::unique_ptr<ScenarioRun> start_square(const RunConfig& config, const model::Model& model, const sim::Simulator& sim,
                                          control::WholeBodyController& controller);
std::unique_ptr<ScenarioRun> start_walk(const RunConfig& config, const model::Model& model, const sim::Simulator& sim,
                                        control::WholeBodyController& controller);

}  // namespace frugal::experiment

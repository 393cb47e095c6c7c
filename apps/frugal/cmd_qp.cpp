// frugal qp solve FILE | frugal qp replay DIR — the solver on recorded `.qp` files.
// The computing lives in frugal_qp (read_qp_file, Solver, replay); this file only parses the
// command line and prints (JSON via nlohmann::json, so that frugal_qp depends on Eigen only).
#include <fmt/core.h>

#include <cmath>
#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "commands.hpp"
#include "qp/qp_file.hpp"
#include "qp/qp_sequence.hpp"
#include "qp/replay.hpp"
#include "qp/solver.hpp"

namespace frugal::cli {
namespace {

using nlohmann::json;
using qp::Status;

struct SolverArgs {
  int max_iterations = qp::Settings{}.max_iterations;
  double tolerance = qp::Settings{}.feasibility_tol;
  bool proximal = false;
  bool json = false;
  qp::Settings settings() const {
    qp::Settings s;
    s.max_iterations = max_iterations;
    s.feasibility_tol = tolerance;
    s.proximal = proximal;
    return s;
  }
};

// CLI::PositiveNumber's message spells out DBL_MAX in full; this one says what is wanted.
const CLI::Validator kPositive(
    [](std::string& s) -> std::string {
      char* end = nullptr;
      const double v = std::strtod(s.c_str(), &end);
      return end != s.c_str() && *end == '\0' && std::isfinite(v) && v > 0 ? "" : "must be a positive number, got '" + s + "'";
    },
    "POSITIVE");

// A tolerance: a number in (0, 1).
const CLI::Validator kTolerance(
    [](std::string& s) -> std::string {
      char* end = nullptr;
      const double v = std::strtod(s.c_str(), &end);
      return end != s.c_str() && *end == '\0' && v > 0 && v < 1 ? "" : "must be a number in (0, 1), got '" + s + "'";
    },
    "in (0, 1)");

void add_solver_options(CLI::App* cmd, SolverArgs& a) {
  cmd->add_flag("--json", a.json, "Print one JSON object on stdout instead of a summary");
  cmd->add_option("--max-iterations", a.max_iterations, "Active-set changes allowed per solve")
      ->check(kPositive)
      ->capture_default_str();
  cmd->add_option("--tolerance", a.tolerance, "Feasibility tolerance (row-norm scaled), in (0, 1)")
      ->check(kTolerance)
      ->capture_default_str();
  cmd->add_flag("--proximal", a.proximal, "Proximal outer iterations, for positive semidefinite G");
}

json kkt_json(const qp::KKTResiduals& k) {
  return {{"stationarity", k.stationarity},
          {"primal", k.primal},
          {"complementarity", k.complementarity},
          {"dual_sign", k.dual_sign}};
}

json statuses_json(const std::array<int, qp::kStatusCount>& counts) {
  json j = json::object();
  for (int s = 0; s < qp::kStatusCount; ++s) j[std::string(qp::to_string(static_cast<Status>(s)))] = counts[s];
  return j;
}


int run_solve(const std::string& file, const SolverArgs& args) {
  const qp::Problem p = qp::read_qp_file(file);
  qp::Solver solver;
  bool convex = false;
  Status status = Status::NonConvex;
  try {  // the solver rejects what the file's syntax allows (l > u, ...): say which file
    solver.setup(p.n(), p.m(), args.settings());
    convex = solver.factorize(p.G, p.C) == Status::NotSolved;
    if (convex) status = solver.solve(p.a, p.l, p.u, p.xl, p.xu);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(file + ": " + e.what());
  }
  const qp::Info& info = solver.info();
  const bool have_x = convex;  // without a factorization there is no iterate to report
  // ½xᵀGx + aᵀx + c0, so that it compares with the references directly (the solver's value is
  // overflow-safe: ±inf beyond the double range, which JSON writes as null, never NaN).
  const double f = have_x ? info.objective + p.c0 : std::nan("");

  if (args.json) {
    json j;
    j["name"] = p.name;
    j["n"] = p.n();
    j["m"] = p.m();
    j["status"] = std::string(qp::to_string(status));
    j["objective"] = have_x ? json(f) : json(nullptr);
    j["c0"] = p.c0;
    j["iterations"] = convex ? info.iterations : 0;
    j["active_set_size"] = convex ? info.active_set_size : 0;
    j["factorize_time_us"] = info.factorize_time_us;
    j["solve_time_us"] = convex ? info.solve_time_us : 0.0;
    j["x"] = have_x ? json(std::vector<double>(solver.x().data(), solver.x().data() + solver.x().size()))
                    : json(nullptr);
    j["kkt"] = convex ? kkt_json(info.kkt) : json(nullptr);
    j["kkt_relative"] = convex ? kkt_json(info.kkt_relative) : json(nullptr);
    fmt::print("{}\n", j.dump());
    return 0;
  }
  fmt::print("{}: n = {}, m = {}\n", p.name, p.n(), p.m());
  fmt::print("  status      {}\n", qp::to_string(status));
  if (!convex) {
    fmt::print("  G is not positive definite{}\n", args.proximal ? "" : " (try --proximal if it is semidefinite)");
    return 0;
  }
  fmt::print("  objective   {:.12e}  (½xᵀGx + aᵀx + c0, c0 = {})\n", f, p.c0);
  fmt::print("  iterations  {}   active set {}\n", info.iterations, info.active_set_size);
  fmt::print("  time        factorize {:.1f} µs, solve {:.1f} µs\n", info.factorize_time_us, info.solve_time_us);
  fmt::print("  KKT         stationarity {:.2e}, primal {:.2e}, complementarity {:.2e}, dual sign {:.2e}\n",
             info.kkt.stationarity, info.kkt.primal, info.kkt.complementarity, info.kkt.dual_sign);
  return 0;
}

int run_replay(const std::string& dir, int update_ratio, bool warm_start, const SolverArgs& args) {
  qp::ReplayOptions options;
  options.update_ratio = update_ratio;
  options.warm_start = warm_start;
  options.settings = args.settings();
  const qp::ReplayResult r = qp::replay_directory(dir, options);
  const auto nan_to_null = [](double v) { return std::isnan(v) ? json(nullptr) : json(v); };

  if (args.json) {
    json j;
    j["dir"] = dir;
    j["problems"] = r.steps.size();
    j["update_ratio"] = r.update_ratio;
    j["warm_start"] = r.warm_start;
    j["median_solve_us"] = r.median_solve_us;
    j["p99_solve_us"] = r.p99_solve_us;
    j["median_total_us"] = r.median_total_us;  // including the factorizations
    j["p99_total_us"] = r.p99_total_us;
    j["mean_iterations"] = r.mean_iterations;
    j["statuses"] = statuses_json(r.status_counts);
    j["max_deviation_inf"] = r.deviations_compared ? json(r.max_deviation_inf) : json(nullptr);
    j["worst"] = r.worst_step >= 0 ? json(r.steps[r.worst_step].name) : json(nullptr);
    j["deviations_compared"] = r.deviations_compared;
    j["exact_not_optimal"] = r.exact_not_optimal;
    json steps = json::array();
    for (const qp::ReplayStep& s : r.steps)
      steps.push_back({{"name", s.name},
                       {"refactorized", s.refactorized},
                       {"status", std::string(qp::to_string(s.status))},
                       {"iterations", s.iterations},
                       {"factorize_us", s.factorize_us},
                       {"solve_us", s.solve_us},
                       {"exact_status", std::string(qp::to_string(s.exact_status))},
                       {"deviation_inf", nan_to_null(s.deviation_inf)}});
    j["steps"] = std::move(steps);
    fmt::print("{}\n", j.dump());
    return 0;
  }
  fmt::print("replayed {} problems from {}: update ratio {}, {} start\n", r.steps.size(), dir, r.update_ratio,
             r.warm_start ? "warm" : "cold");
  fmt::print("  per solve   median {:.2f} µs, p99 {:.2f} µs (solve only)\n", r.median_solve_us, r.p99_solve_us);
  fmt::print("              median {:.2f} µs, p99 {:.2f} µs (including factorization)\n", r.median_total_us,
             r.p99_total_us);
  fmt::print("  iterations  mean {:.2f}\n", r.mean_iterations);
  fmt::print("  statuses   ");
  for (int s = 0; s < qp::kStatusCount; ++s)
    if (r.status_counts[s]) fmt::print(" {} {}", qp::to_string(static_cast<Status>(s)), r.status_counts[s]);
  fmt::print("\n");
  if (r.deviations_compared)
    fmt::print("  deviation   max ‖x − x_exact‖∞ = {:.3e} ({}), over {} solves\n", r.max_deviation_inf,
               r.steps[r.worst_step].name, r.deviations_compared);
  else
    fmt::print("  deviation   none compared (no step where both solves are optimal)\n");
  if (r.exact_not_optimal) fmt::print("  note        {} reference solves were not optimal\n", r.exact_not_optimal);
  return 0;
}

// The .qp files of dir, from the first-th in name order, count of them, into one .qps sequence.
int run_pack(const std::string& dir, const std::string& out, int first, int count) {
  const std::vector<std::string> files = qp::list_qp_files(dir);
  if (first >= static_cast<int>(files.size()))
    throw std::invalid_argument(fmt::format("--first {}: {} holds {} .qp files", first, dir, files.size()));
  const int end = count > 0 ? std::min<int>(first + count, static_cast<int>(files.size())) : static_cast<int>(files.size());
  std::vector<qp::Problem> problems;
  for (int k = first; k < end; ++k) problems.push_back(qp::read_qp_file(files[static_cast<std::size_t>(k)]));
  qp::write_qp_sequence(out, problems);
  fmt::print("{}: {} problems (n = {}, m = {}) from {} [{}, {}), {} bytes\n", out, problems.size(), problems.front().n(),
             problems.front().m(), dir, first, end, std::filesystem::file_size(out));
  return 0;
}

}  // namespace

void add_qp_commands(CLI::App& app, Action& action) {
  CLI::App* qp = app.add_subcommand("qp", "Solve recorded QPs (.qp files)");
  qp->require_subcommand(1);

  struct SolveArgs {
    std::string file;
    SolverArgs solver;
  };
  auto solve_args = std::make_shared<SolveArgs>();
  CLI::App* solve = qp->add_subcommand("solve", "Solve one .qp file");
  solve->add_option("FILE", solve_args->file, "The .qp file")->required();
  add_solver_options(solve, solve_args->solver);
  solve->callback([&action, solve_args] {
    action = [solve_args] { return run_solve(solve_args->file, solve_args->solver); };
  });

  struct ReplayArgs {
    std::string dir;
    int update_ratio = 1;
    bool warm_start = false;
    SolverArgs solver;
  };
  auto replay_args = std::make_shared<ReplayArgs>();
  CLI::App* replay = qp->add_subcommand(
      "replay", "Solve the .qp files of a directory in name order as the controller would (frozen G, C)");
  replay->add_option("DIR", replay_args->dir, "Directory of .qp files (all with the same n and m)")->required();
  replay->add_option("--update-ratio", replay_args->update_ratio, "Refactorize G and C every R-th problem")
      ->check(kPositive)
      ->capture_default_str();
  replay->add_flag("--warm-start", replay_args->warm_start, "Start each solve from the previous active set");
  add_solver_options(replay, replay_args->solver);
  replay->callback([&action, replay_args] {
    action = [replay_args] {
      return run_replay(replay_args->dir, replay_args->update_ratio, replay_args->warm_start, replay_args->solver);
    };
  });

  struct PackArgs {
    std::string dir, out;
    int first = 0, count = 0;
  };
  auto pack_args = std::make_shared<PackArgs>();
  CLI::App* pack = qp->add_subcommand(
      "pack", "Write the .qp files of a directory (name order) as one compact .qps sequence (qp/qp_sequence.hpp)");
  pack->add_option("DIR", pack_args->dir, "Directory of .qp files (all with the same n and m)")->required();
  pack->add_option("OUT", pack_args->out, "The .qps file to write")->required();
  pack->add_option("--first", pack_args->first, "Index of the first file taken (name order)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  pack->add_option("--count", pack_args->count, "Files taken (0: all from --first)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  pack->callback([&action, pack_args] {
    action = [pack_args] { return run_pack(pack_args->dir, pack_args->out, pack_args->first, pack_args->count); };
  });
}

}  // namespace frugal::cli

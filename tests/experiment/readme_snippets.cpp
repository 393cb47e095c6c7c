// The C++ snippets of README.md, compiled and run here so that they cannot rot: each block between
// "// [readme:NAME]" and "// [/readme:NAME]" must appear verbatim (dedented) in README.md, and does
// what the README says it does.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "control/controller.hpp"
#include "experiment/io.hpp"
#include "experiment/run.hpp"
#include "model/model.hpp"
#include "qp/solver.hpp"
#include "sim/simulator.hpp"

namespace {

namespace fs = std::filesystem;
using frugal::experiment::kHandPositionThreshold_m;

// The lines between the markers, with the indentation of the first one removed.
std::string snippet(const std::string& name) {
  std::istringstream in(frugal::experiment::read_file(FRUGAL_SOURCE_DIR "/tests/experiment/readme_snippets.cpp"));
  const std::string begin = "// [readme:" + name + "]", end = "// [/readme:" + name + "]";
  std::string line, out;
  bool inside = false;
  std::size_t indent = 0;
  while (std::getline(in, line)) {
    const std::size_t first = line.find_first_not_of(' ');
    if (first != std::string::npos && line.compare(first, end.size(), end) == 0) break;
    if (inside) out += (line.size() > indent ? line.substr(indent) : "") + "\n";
    if (first != std::string::npos && line.compare(first, begin.size(), begin) == 0) {
      inside = true;
      indent = first;
    }
  }
  return out;
}

TEST(Readme, SnippetsAreInTheReadme) {
  const std::string readme = frugal::experiment::read_file(FRUGAL_SOURCE_DIR "/README.md");
  for (const char* name : {"solver", "closed_loop"}) {
    const std::string s = snippet(name);
    ASSERT_FALSE(s.empty()) << name;
    EXPECT_NE(readme.find(s), std::string::npos) << "README.md lacks the snippet '" << name << "':\n" << s;
  }
}

TEST(Readme, SolverSnippet) {
  // [readme:solver]
  // minimize ½‖x‖² + aᵀx  subject to  x₀ + x₁ ≤ 1,  x ≥ 0
  const double inf = std::numeric_limits<double>::infinity();
  Eigen::MatrixXd G = Eigen::MatrixXd::Identity(2, 2), C(1, 2);
  C << 1, 1;
  Eigen::VectorXd a(2), l(1), u(1), xl = Eigen::VectorXd::Zero(2), xu = Eigen::VectorXd::Constant(2, inf);
  a << -1, -1;
  l << -inf;
  u << 1;

  frugal::qp::Solver solver;
  solver.setup(2, 1);                        // allocates; nothing after it does
  solver.factorize(G, C);                    // the O(n³) work, kept until the next factorize
  frugal::qp::Status status = solver.solve(a, l, u, xl, xu);   // x = (0.5, 0.5)

  // Next control period: new vectors, G and C frozen, warm start from the last active set.
  a << -1.5, -1;
  std::vector<frugal::qp::ActiveConstraint> warm = solver.active_set();
  status = solver.solve(a, l, u, xl, xu, &warm);               // x = (0.75, 0.25)
  // [/readme:solver]
  EXPECT_EQ(status, frugal::qp::Status::Optimal);
  EXPECT_NEAR(solver.x()[0], 0.75, 1e-12);
  EXPECT_NEAR(solver.x()[1], 0.25, 1e-12);
  EXPECT_EQ(solver.info().active_set_size, 1);
}

TEST(Readme, ClosedLoopSnippet) {
  const fs::path out_dir = fs::temp_directory_path() / ("frugal_readme_" + std::to_string(::getpid()));
  const std::string out = out_dir.string();
  // [readme:closed_loop]
  frugal::experiment::RunConfig config;       // the reference: 200 Hz, k = 18000, r = 1, 8 s
  config.controller.control_frequency_hz = 50;
  config.controller.hand.gain = 1150;
  config.controller.update_ratio = 5;         // G, C and their factorization kept for 5 periods
  config.controller.warm_start = true;
  config.duration_s = 4;                      // one lap of the square
  const frugal::experiment::RunSummary s = frugal::experiment::run_simulation(config, out);
  // s.meets_accuracy, s.hand_position_m.max, s.qp_solve_ms_per_s, …; out/summary.json, out/trajectory.csv
  // [/readme:closed_loop]
  EXPECT_FALSE(s.fell);
  EXPECT_EQ(s.qp_failures, 0);
  EXPECT_EQ(s.control_periods, 200);
  EXPECT_TRUE(fs::is_regular_file(out_dir / "summary.json"));
  EXPECT_TRUE(fs::is_regular_file(out_dir / "trajectory.csv"));
  fs::remove_all(out_dir);
}

// The loop a program of its own runs (what run_simulation does, without the measures and files): the
// controller sees only the measured state; the servos sample its references at every physics step.
TEST(Readme, OwnLoopWithTheControllerAndTheSimulator) {
  const frugal::model::Model model = frugal::model::Model::load(frugal::model::default_robot_path());
  frugal::control::ControllerConfig config;    // 200 Hz: 5 physics steps of 1 ms per period
  frugal::sim::Simulator sim(model.description());
  sim.reset_to_nominal();
  frugal::control::WholeBodyController controller(model, config);
  controller.reset(sim.q(), sim.v());          // every task holds where the robot stands
  const frugal::model::Pose hand = controller.frame_task(0).target().pose;
  const int steps = 5;
  for (int k = 0; k < 100; ++k) {
    const frugal::control::StepOutput& out = controller.step(sim.q(), sim.v());
    sim.set_servo_reference(out.servo);        // the servos sample it at every physics step
    for (int i = 0; i < steps; ++i) sim.step();
    ASSERT_FALSE(out.qp_failed) << "period " << k;
  }
  EXPECT_FALSE(sim.fallen());
  frugal::model::Data data(model);   // where the simulated hand is, by the model's kinematics
  frugal::model::compute_terms(model, data, sim.q(), sim.v());
  EXPECT_LT((frugal::model::frame_pose(model, data, model.left_hand()).p - hand.p).norm(), kHandPositionThreshold_m);
}

}  // namespace

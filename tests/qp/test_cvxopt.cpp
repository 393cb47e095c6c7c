// Cross-check against an independent solver: Debian's python3-cvxopt (interior point, kktsolver
// 'ldl', tolerance 1e-12) on 36 random strictly convex problems with equalities, two-sided and
// one-sided rows, bounds and fixed variables. The problems go through .qp files
// (write_qp_file) and tests/qp/cvxopt_reference.py reads them with its own reader, so the file
// format is cross-checked as well.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>
#include <random>
#include <string>

#include "qp/qp_file.hpp"
#include "qp/solver.hpp"

namespace fs = std::filesystem;
using frugal::qp::Problem;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr const char* kPython = "/usr/bin/python3";

// Random strictly convex problem, feasible by construction (every constraint holds at x0 with
// room to spare), whose unconstrained minimizer lies far from x0 so that many constraints are active.
Problem random_problem(std::mt19937_64& rng, int index) {
  std::uniform_int_distribution<int> pick_n(5, 40);
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> unit(0, 1);
  const int n = pick_n(rng);
  const int m_eq = std::uniform_int_distribution<int>(0, std::min(6, n / 3))(rng);
  const int m_two = std::uniform_int_distribution<int>(0, n / 2)(rng);
  const int m_one = std::uniform_int_distribution<int>(0, n / 2)(rng);
  const int m = m_eq + m_two + m_one;

  Problem p;
  p.name = "random" + std::to_string(index);
  Eigen::MatrixXd B(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) B(i, j) = normal(rng);
  p.G = B.transpose() * B / n + 0.1 * Eigen::MatrixXd::Identity(n, n);
  p.G = 0.5 * (p.G + p.G.transpose()).eval();  // exactly symmetric, as the file format requires

  Eigen::VectorXd x0(n), target(n);
  for (int j = 0; j < n; ++j) {
    x0[j] = 2 * unit(rng) - 1;
    target[j] = x0[j] + 3 * normal(rng);
  }
  p.a = -p.G * target;

  p.C.resize(m, n);
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < n; ++j) p.C(i, j) = normal(rng);
  const Eigen::VectorXd cx0 = p.C * x0;
  p.l.resize(m);
  p.u.resize(m);
  for (int i = 0; i < m; ++i) {
    if (i < m_eq) {
      p.l[i] = p.u[i] = cx0[i];
    } else if (i < m_eq + m_two) {
      p.l[i] = cx0[i] - 0.1 - unit(rng);
      p.u[i] = cx0[i] + 0.1 + unit(rng);
    } else if (unit(rng) < 0.5) {
      p.l[i] = cx0[i] - 0.1 - unit(rng);
      p.u[i] = kInf;
    } else {
      p.l[i] = -kInf;
      p.u[i] = cx0[i] + 0.1 + unit(rng);
    }
  }
  p.xl.resize(n);
  p.xu.resize(n);
  for (int j = 0; j < n; ++j) {
    const double r = unit(rng);
    p.xl[j] = r < 0.6 ? x0[j] - 0.05 - unit(rng) : -kInf;
    p.xu[j] = r < 0.3 || r > 0.8 ? x0[j] + 0.05 + unit(rng) : kInf;
  }
  if (index % 4 == 0) p.xl[index % n] = p.xu[index % n] = x0[index % n];  // a fixed variable
  p.c0 = index % 3 == 0 ? 10 * normal(rng) : 0.0;
  return p;
}

double objective(const Problem& p, const Eigen::VectorXd& x) { return 0.5 * x.dot(p.G * x) + p.a.dot(x) + p.c0; }

struct TempDir {
  fs::path path = fs::temp_directory_path() / ("frugal_cvxopt_" + std::to_string(::getpid()));
  TempDir() {
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};

// Runs a shell command, returns its stdout and exit status.
std::pair<std::string, int> run(const std::string& command) {
  std::string out;
  std::FILE* f = ::popen(command.c_str(), "r");
  if (!f) return {out, -1};
  char buf[4096];
  std::size_t got;
  while ((got = std::fread(buf, 1, sizeof buf, f)) > 0) out.append(buf, got);
  const int status = ::pclose(f);
  return {out, WIFEXITED(status) ? WEXITSTATUS(status) : -1};
}

}  // namespace

TEST(Cvxopt, RandomProblemsAgreeWithCvxopt) {
  // scripts/deps.sh installs both (make test runs it): a missing one is a failure, not a skip.
  ASSERT_TRUE(fs::exists(kPython)) << kPython << " not found: cannot run the CVXOPT cross-check";
  ASSERT_EQ(run(std::string(kPython) + " -c 'import cvxopt, numpy' 2>/dev/null").second, 0)
      << "python3-cvxopt (or numpy) is not installed for " << kPython << ": run scripts/deps.sh";

  constexpr int kProblems = 36;
  TempDir dir;
  std::mt19937_64 rng(0xC0FFEE);
  std::vector<Problem> problems;
  for (int k = 0; k < kProblems; ++k) {
    problems.push_back(random_problem(rng, k));
    char name[32];
    std::snprintf(name, sizeof name, "random%02d.qp", k);
    problems.back().name = fs::path(name).stem().string();
    frugal::qp::write_qp_file((dir.path / name).string(), problems.back(), "random problem for the CVXOPT cross-check");
  }

  const std::string script = std::string(FRUGAL_SOURCE_DIR) + "/tests/qp/cvxopt_reference.py";
  const auto [out, status] = run(std::string(kPython) + " '" + script + "' '" + dir.path.string() + "'");
  ASSERT_EQ(status, 0) << "cvxopt_reference.py failed; output:\n" << out;
  const nlohmann::json ref = nlohmann::json::parse(out);

  int active_total = 0;
  double worst_f = 0, worst_x = 0;
  for (const Problem& p : problems) {
    SCOPED_TRACE(p.name + " (n = " + std::to_string(p.n()) + ", m = " + std::to_string(p.m()) + ")");
    ASSERT_TRUE(ref.contains(p.name));
    const auto& r = ref[p.name];
    ASSERT_EQ(r["status"], "optimal") << "CVXOPT did not converge";
    const std::vector<double> xr = r["x"].get<std::vector<double>>();
    ASSERT_EQ(int(xr.size()), p.n());
    const Eigen::Map<const Eigen::VectorXd> x_ref(xr.data(), p.n());

    frugal::qp::Solver s;
    s.setup(p.n(), p.m());
    ASSERT_EQ(s.factorize(p.G, p.C), frugal::qp::Status::NotSolved);
    ASSERT_EQ(s.solve(p.a, p.l, p.u, p.xl, p.xu), frugal::qp::Status::Optimal);
    const Eigen::VectorXd& x = s.x();
    const double f = objective(p, x), f_ref = r["objective"].get<double>();

    EXPECT_NEAR(f, f_ref, 1e-9 * std::max(1.0, std::abs(f_ref)));
    EXPECT_LE((x - x_ref).lpNorm<Eigen::Infinity>(), 1e-7 * (1 + x_ref.lpNorm<Eigen::Infinity>()));
    // frugal's own point is feasible to its tolerance, so its objective cannot be materially lower.
    EXPECT_LE(s.info().kkt.primal, 1e-8);
    EXPECT_GE(f, f_ref - 1e-8 * std::max(1.0, std::abs(f_ref)));
    active_total += s.info().active_set_size;
    worst_f = std::max(worst_f, std::abs(f - f_ref) / std::max(1.0, std::abs(f_ref)));
    worst_x = std::max(worst_x, (x - x_ref).lpNorm<Eigen::Infinity>() / (1 + x_ref.lpNorm<Eigen::Infinity>()));
  }
  std::printf("%d problems vs CVXOPT: worst objective error %.2e (mixed), worst x error %.2e (mixed), %.1f active per problem\n",
              kProblems, worst_f, worst_x, double(active_total) / kProblems);
  // The family is meant to exercise the active-set logic, not to be trivially unconstrained.
  EXPECT_GT(active_total, 3 * kProblems);
}

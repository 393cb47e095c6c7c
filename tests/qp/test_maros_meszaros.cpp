// Maros–Meszaros problems (the dense-sized subset in tests/qp/data/maros_meszaros): every
// strictly convex one solved directly, the small PSD ones in proximal mode; objectives compared
// with reference.csv (c0 included) and KKT residuals checked.
//
// Data directory: env FRUGAL_TESTDATA, else the compiled-in FRUGAL_TESTDATA_DIR; "/maros_meszaros"
// is appended. The tests fail with a message when it is absent.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "qp/qp_file.hpp"
#include "qp/solver.hpp"

namespace frugal::qp {
namespace {

std::string data_dir() {
  const char* env = std::getenv("FRUGAL_TESTDATA");
  return std::string(env && *env ? env : FRUGAL_TESTDATA_DIR) + "/maros_meszaros";
}

struct Reference {
  double objective = 0;
  bool strictly_convex = false;
  int n = 0, m = 0;
};

// reference.csv: header line, then one problem per line; columns are found by name.
std::map<std::string, Reference> read_reference(const std::string& path) {
  std::ifstream in(path);
  std::map<std::string, Reference> out;
  std::string line;
  if (!std::getline(in, line)) return out;
  auto split = [](const std::string& s) {
    std::vector<std::string> f;
    std::stringstream ss(s);
    std::string t;
    while (std::getline(ss, t, ',')) f.push_back(t);
    return f;
  };
  const auto head = split(line);
  auto col = [&](const char* name) {
    for (size_t i = 0; i < head.size(); ++i)
      if (head[i] == name) return static_cast<int>(i);
    ADD_FAILURE() << "reference.csv has no column " << name;
    return 0;
  };
  const int c_name = col("name"), c_obj = col("objective"), c_sc = col("strictly_convex"), c_n = col("n"), c_m = col("m");
  while (std::getline(in, line)) {
    const auto f = split(line);
    if (f.size() < head.size()) continue;
    Reference r;
    r.objective = std::stod(f[c_obj]);
    r.strictly_convex = f[c_sc] == "1";
    r.n = std::stoi(f[c_n]);
    r.m = std::stoi(f[c_m]);
    out[f[c_name]] = r;
  }
  return out;
}

struct Outcome {
  Status status;
  double objective;  // including c0
  int iterations;
  double solve_ms;
  KKTResiduals kkt;
};

Outcome solve_file(const std::string& name, const Settings& settings) {
  const Problem p = read_qp_file(data_dir() + "/" + name + ".qp");
  Solver s;
  s.setup(p.n(), p.m(), settings);
  if (s.factorize(p.G, p.C) != Status::NotSolved) return {Status::NonConvex, 0, 0, 0, {}};
  const Status st = s.solve(p.a, p.l, p.u, p.xl, p.xu);
  const KKTResiduals r = kkt_residuals(p.G, p.a, p.C, p.l, p.u, p.xl, p.xu, s.x(), s.active_set());
  // The solver's own residuals and the independent ones must agree, to rounding: the two sum the
  // terms of Gx + a − Cᵀy − z in different orders, so the tolerance follows the terms' size.
  Eigen::VectorXd terms = p.a.cwiseAbs() + p.G.cwiseAbs() * s.x().cwiseAbs();
  for (const ActiveConstraint& c : s.active_set()) {
    if (c.kind == ActiveConstraint::Kind::Row) terms += std::abs(c.multiplier) * p.C.row(c.index).transpose().cwiseAbs();
    else terms[c.index] += std::abs(c.multiplier);
  }
  EXPECT_NEAR(r.stationarity, s.info().kkt.stationarity,
              1e-9 * std::max(1.0, r.stationarity) + 1e-13 * terms.maxCoeff()) << name;
  EXPECT_NEAR(r.primal, s.info().kkt.primal, 1e-9 * std::max(1.0, r.primal)) << name;
  EXPECT_TRUE(s.x().allFinite()) << name;
  return {st, s.info().objective + p.c0, s.info().iterations,
          (s.info().solve_time_us + s.info().factorize_time_us) * 1e-3, r};
}

// Residuals scaled by the size of the data they come from.
void expect_kkt(const std::string& name, const Outcome& o, double tol) {
  EXPECT_LE(o.kkt.stationarity, tol) << name;
  EXPECT_LE(o.kkt.primal, tol) << name;
  EXPECT_LE(o.kkt.dual_sign, tol) << name;
  EXPECT_LE(o.kkt.complementarity, tol) << name;
}

class MarosMeszaros : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(std::filesystem::exists(data_dir() + "/reference.csv"))
        << "Maros–Meszaros data not found at " << data_dir()
        << " (set FRUGAL_TESTDATA to the directory that holds maros_meszaros/)";
    ref_ = read_reference(data_dir() + "/reference.csv");
  }
  std::map<std::string, Reference> ref_;
};

// HS268 and S268: the reference 5.7310705e-07 is really 0 (c0 = 14463 cancels the rest), so the
// comparison is absolute there.
double objective_tolerance(const std::string& name, double ref) {
  if (name == "HS268" || name == "S268") return 1e-6;
  return 1e-6 * std::max(1.0, std::abs(ref));
}

TEST_F(MarosMeszaros, StrictlyConvexAll) {
  int count = 0;
  for (const auto& [name, r] : ref_) {
    if (!r.strictly_convex) continue;
    ++count;
    const Outcome o = solve_file(name, Settings{});
    ASSERT_EQ(o.status, Status::Optimal) << name << " iterations " << o.iterations;
    EXPECT_NEAR(o.objective, r.objective, objective_tolerance(name, r.objective)) << name;
    // Absolute residuals; these problems have data up to ~1e7, residuals stay far below.
    expect_kkt(name, o, 1e-6 * std::max(1.0, std::abs(r.objective)));
    std::printf("  %-10s n=%4d m=%4d  iterations %5d  %8.2f ms  f=%.10g (ref %.8g)\n", name.c_str(), r.n, r.m,
                o.iterations, o.solve_ms, o.objective, r.objective);
  }
  EXPECT_EQ(count, 19) << "reference.csv should list 19 strictly convex problems";
}

// PSD problems in proximal mode (G + εI, outer iterations). All of them are solved except QFORPLAN,
// where precision is lost (reported as NumericalFailure, checked below); the README states the same.
// VALUES (slightly indefinite, λmin = −1.3e-5) needs ε above |λmin|: 1e-4.
TEST_F(MarosMeszaros, PsdProximal) {
  int solved = 0;
  for (const auto& [name, r] : ref_) {
    if (r.strictly_convex || name == "QFORPLAN") continue;
    Settings st;
    st.proximal = true;
    st.max_iterations = 20000;  // counts over all outer iterations; the largest need ~2000
    if (name == "VALUES") st.proximal_epsilon = 1e-4;
    const Outcome o = solve_file(name, st);
    ASSERT_EQ(o.status, Status::Optimal) << name << " iterations " << o.iterations;
    EXPECT_NEAR(o.objective, r.objective, objective_tolerance(name, r.objective)) << name;
    expect_kkt(name, o, 1e-6 * std::max(1.0, std::abs(r.objective)));
    std::printf("  %-10s n=%4d m=%4d  iterations %5d  %8.2f ms  f=%.10g (ref %.8g)\n", name.c_str(), r.n, r.m,
                o.iterations, o.solve_ms, o.objective, r.objective);
    ++solved;
  }
  EXPECT_EQ(solved, 52);
}

// On these degenerate PSD problems constraints with zero multipliers keep entering the active set
// after x has settled to rounding. The outer loop must stop on the stationarity residual ε·step all
// the same: waiting for an outer iteration without set changes cost more outer iterations, and
// with a cap of 4 QSCTAP1 ended in max_iterations.
TEST_F(MarosMeszaros, ProximalStopsOnStationarity) {
  for (const std::string name : {"QSCTAP1", "QSCSD1", "QSTAIR"}) {
    Settings st;
    st.proximal = true;
    st.max_iterations = 20000;
    st.proximal_max_outer = 4;
    const Outcome o = solve_file(name, st);
    ASSERT_EQ(o.status, Status::Optimal) << name << " iterations " << o.iterations;
    EXPECT_NEAR(o.objective, ref_[name].objective, objective_tolerance(name, ref_[name].objective)) << name;
    expect_kkt(name, o, 1e-6 * std::max(1.0, std::abs(ref_[name].objective)));
  }
}

// The one PSD problem proximal mode does not solve must not come back as a wrong "optimal".
TEST_F(MarosMeszaros, QforplanIsNotAWrongOptimal) {
  Settings st;
  st.proximal = true;
  st.max_iterations = 20000;
  const Outcome o = solve_file("QFORPLAN", st);
  if (o.status == Status::Optimal) {
    EXPECT_NEAR(o.objective, ref_["QFORPLAN"].objective, objective_tolerance("QFORPLAN", ref_["QFORPLAN"].objective));
  } else {
    EXPECT_EQ(o.status, Status::NumericalFailure);
  }
}

}  // namespace
}  // namespace frugal::qp

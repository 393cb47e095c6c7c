// Python bindings (pybind11 + NumPy): the module `frugal`.
//   frugal.Solver       the solver's lifecycle as in C++ (setup, factorize, update_G/C, solve with
//                       an optional warm start, status, info, active_set), canonical form of qp/solver.hpp
//   frugal.solve_qp     one call in the qpsolvers convention (P, q, G, h, A, b, lb, ub)
//   frugal.read_qp, read_qp_sequence   recorded QPs (.qp, .qps) as frugal.Problem
//   frugal.simulate     the closed loop of `frugal simulate`: (summary dict, trajectory array), and
//                       with out_dir= the files of `frugal simulate --out DIR`
// Matrices arrive as NumPy arrays (copied into Eigen's column-major storage when needed) and x is
// returned as a new array. See docs/library.md.
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <filesystem>
#include <limits>
#include <optional>

#include "experiment/io.hpp"
#include "experiment/run.hpp"
#include "experiment/schema.hpp"
#include "qp/qp_file.hpp"
#include "qp/qp_sequence.hpp"
#include "qp/solver.hpp"

namespace py = pybind11;
using Eigen::MatrixXd, Eigen::VectorXd;
namespace qp = frugal::qp;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// qpsolvers' form  min ½xᵀPx + qᵀx  s.t.  Gx ≤ h, Ax = b, lb ≤ x ≤ ub  in frugal's canonical form
// (C = [G; A], l = [−∞; b], u = [h; b]). A P that is only semidefinite is solved in proximal mode.
// Returns None unless the solver reports Optimal, as qpsolvers does.
std::optional<VectorXd> solve_qp(const MatrixXd& P, const VectorXd& q, const std::optional<MatrixXd>& G,
                                 const std::optional<VectorXd>& h, const std::optional<MatrixXd>& A,
                                 const std::optional<VectorXd>& b, const std::optional<VectorXd>& lb,
                                 const std::optional<VectorXd>& ub, std::optional<py::dict> settings) {
  const int n = static_cast<int>(q.size());
  const auto rows_of = [n](const std::optional<MatrixXd>& M, const std::optional<VectorXd>& v, const char* m,
                           const char* vn) -> int {
    if (M.has_value() != v.has_value()) throw std::invalid_argument(std::string(m) + " and " + vn + " go together");
    if (!M) return 0;
    if (M->cols() != n || M->rows() != v->size())
      throw std::invalid_argument(std::string(m) + " must be " + std::to_string(v->size()) + "×" + std::to_string(n) +
                                  " (" + vn + " has " + std::to_string(v->size()) + " entries, q has " +
                                  std::to_string(n) + ")");
    return static_cast<int>(M->rows());
  };
  if (P.rows() != n || P.cols() != n)
    throw std::invalid_argument("P must be " + std::to_string(n) + "×" + std::to_string(n) + " (q has " +
                                std::to_string(n) + " entries)");
  const int mi = rows_of(G, h, "G", "h"), me = rows_of(A, b, "A", "b");
  MatrixXd C(mi + me, n);
  VectorXd l(mi + me), u(mi + me);
  if (mi) C.topRows(mi) = *G, l.head(mi).setConstant(-kInf), u.head(mi) = *h;
  if (me) C.bottomRows(me) = *A, l.tail(me) = *b, u.tail(me) = *b;
  const VectorXd xl = lb ? *lb : VectorXd::Constant(n, -kInf), xu = ub ? *ub : VectorXd::Constant(n, kInf);
  if (xl.size() != n || xu.size() != n) throw std::invalid_argument("lb and ub must have as many entries as q");
  qp::Settings s;
  if (settings) {
    for (auto [k, v] : *settings) {
      const std::string key = py::str(k);
      if (key == "max_iterations") s.max_iterations = v.cast<int>();
      else if (key == "feasibility_tol") s.feasibility_tol = v.cast<double>();
      else if (key == "proximal") s.proximal = v.cast<bool>();
      else throw std::invalid_argument("solve_qp: unknown setting '" + key + "' (max_iterations, feasibility_tol, proximal)");
    }
  }
  qp::Solver solver;
  solver.setup(n, mi + me, s);
  if (solver.factorize(P, C) == qp::Status::NonConvex) {  // P only semidefinite: G + εI with outer iterations
    s.proximal = true;
    solver.update_settings(s);
    solver.factorize(P, C);
  }
  if (!solver.factorized() || solver.solve(q, l, u, xl, xu) != qp::Status::Optimal) return std::nullopt;
  return solver.x();
}

py::object json_to_python(const nlohmann::json& j) {
  return py::module_::import("json").attr("loads")(j.dump());
}

// The closed loop from a configuration (the JSON of `frugal simulate --config`, as a dict). With
// out_dir, the run writes what `frugal simulate --out DIR` writes (the same run_simulation); the
// directory is made ready and proved writable before the run, so that a bad path costs no run.
py::tuple simulate(const py::dict& config, const std::optional<std::filesystem::path>& out_dir) {
  const std::string text = py::str(py::module_::import("json").attr("dumps")(config));
  const frugal::experiment::RunConfig c = frugal::experiment::run_config_from_json(nlohmann::json::parse(text));
  std::string dir;
  if (out_dir) {
    dir = out_dir->string();
    if (dir.empty()) throw std::invalid_argument("simulate: out_dir is empty (give a directory, or None to write nothing)");
    try {
      frugal::experiment::prepare_output_directory(dir);
    } catch (const std::runtime_error& e) {
      PyErr_SetString(PyExc_OSError, ("simulate: out_dir '" + dir + "' cannot hold the results: " + e.what()).c_str());
      throw py::error_already_set();
    }
  }
  std::vector<frugal::experiment::TrajectorySample> samples;
  frugal::experiment::RunSummary s;
  {
    py::gil_scoped_release release;
    s = frugal::experiment::run_simulation(c, dir, &samples);
  }
  // The columns of trajectory.csv, in its order, as numbers (qp_status as 0 = optimal, 1 = failed).
  MatrixXd t(static_cast<Eigen::Index>(samples.size()), 20);
  for (std::size_t k = 0; k < samples.size(); ++k) {
    const auto& r = samples[k];
    t.row(static_cast<Eigen::Index>(k)) << r.t_s, r.hand_reference_m.transpose(), r.hand_m.transpose(),
        r.com_m.transpose(), r.e_hand_position_m, r.e_hand_orientation_rad, r.e_com_m, r.e_posture_m,
        r.qp_status == qp::Status::Optimal ? 0.0 : 1.0, r.qp_iterations, r.qp_solve_us, r.controller_us,
        r.refactorized ? 1.0 : 0.0, r.active_inequalities;
  }
  // summary.json's content: the run's summary, its configuration and the schema.
  nlohmann::json j = frugal::experiment::to_json(s);
  j["config"] = frugal::experiment::to_json(c);
  j["schema"] = frugal::experiment::kSimulateSchema;
  return py::make_tuple(json_to_python(j), t);
}

}  // namespace

PYBIND11_MODULE(frugal, m) {
  m.doc() = "frugal: a dense Goldfarb-Idnani QP solver with kept factorizations, and QP-based whole-body control";

  py::enum_<qp::Status>(m, "Status")
      .value("optimal", qp::Status::Optimal)
      .value("infeasible", qp::Status::Infeasible)
      .value("max_iterations", qp::Status::MaxIterations)
      .value("non_convex", qp::Status::NonConvex)
      .value("numerical_failure", qp::Status::NumericalFailure)
      .value("not_solved", qp::Status::NotSolved);

  py::class_<qp::Settings>(m, "Settings")
      .def(py::init<>())
      .def_readwrite("max_iterations", &qp::Settings::max_iterations)
      .def_readwrite("feasibility_tol", &qp::Settings::feasibility_tol)
      .def_readwrite("zero_row_tol", &qp::Settings::zero_row_tol)
      .def_readwrite("dependency_tol", &qp::Settings::dependency_tol)
      .def_readwrite("stationarity_check_tol", &qp::Settings::stationarity_check_tol)
      .def_readwrite("proximal", &qp::Settings::proximal)
      .def_readwrite("proximal_epsilon", &qp::Settings::proximal_epsilon);

  py::class_<qp::KKTResiduals>(m, "KKTResiduals")
      .def_readonly("stationarity", &qp::KKTResiduals::stationarity)
      .def_readonly("primal", &qp::KKTResiduals::primal)
      .def_readonly("complementarity", &qp::KKTResiduals::complementarity)
      .def_readonly("dual_sign", &qp::KKTResiduals::dual_sign);

  py::class_<qp::Info>(m, "Info")
      .def_readonly("status", &qp::Info::status)
      .def_readonly("iterations", &qp::Info::iterations)
      .def_readonly("active_set_size", &qp::Info::active_set_size)
      .def_readonly("factorize_time_us", &qp::Info::factorize_time_us)
      .def_readonly("solve_time_us", &qp::Info::solve_time_us)
      .def_readonly("objective", &qp::Info::objective)
      .def_readonly("kkt", &qp::Info::kkt);

  py::class_<qp::ActiveConstraint> ac(m, "ActiveConstraint");
  py::enum_<qp::ActiveConstraint::Kind>(ac, "Kind")
      .value("row", qp::ActiveConstraint::Kind::Row)
      .value("bound", qp::ActiveConstraint::Kind::Bound);
  py::enum_<qp::ActiveConstraint::Side>(ac, "Side")
      .value("lower", qp::ActiveConstraint::Side::Lower)
      .value("upper", qp::ActiveConstraint::Side::Upper)
      .value("equal", qp::ActiveConstraint::Side::Equal);
  ac.def_readonly("kind", &qp::ActiveConstraint::kind)
      .def_readonly("side", &qp::ActiveConstraint::side)
      .def_readonly("index", &qp::ActiveConstraint::index)
      .def_readonly("multiplier", &qp::ActiveConstraint::multiplier)
      .def("__repr__", [](const qp::ActiveConstraint& a) {
        return std::string(a.kind == qp::ActiveConstraint::Kind::Row ? "row " : "bound ") + std::to_string(a.index) +
               (a.side == qp::ActiveConstraint::Side::Lower   ? " lower"
                : a.side == qp::ActiveConstraint::Side::Upper ? " upper"
                                                              : " equal") +
               " λ=" + std::to_string(a.multiplier);
      });

  py::class_<qp::Solver>(m, "Solver",
                         "minimize ½xᵀGx + aᵀx  s.t.  l ≤ Cx ≤ u, xl ≤ x ≤ xu (see qp/solver.hpp); "
                         "setup, factorize once, solve many times")
      .def(py::init<>())
      .def("setup", &qp::Solver::setup, py::arg("n"), py::arg("m"), py::arg("settings") = qp::Settings{})
      .def_property_readonly("settings", py::overload_cast<>(&qp::Solver::settings, py::const_))
      // Python keeps a bool (True: ready to solve); the C++ Status is in .status.
      .def(
          "factorize",
          [](qp::Solver& s, const MatrixXd& G, const MatrixXd& C) { return s.factorize(G, C) != qp::Status::NonConvex; },
          py::arg("G"), py::arg("C"),
          "Cholesky of G and products with C; False (status non_convex) when G is not positive definite")
      .def(
          "update_G", [](qp::Solver& s, const MatrixXd& G) { return s.update_G(G) != qp::Status::NonConvex; },
          py::arg("G"))
      .def(
          "update_C", [](qp::Solver& s, const MatrixXd& C) { return s.update_C(C) != qp::Status::NonConvex; },
          py::arg("C"))
      .def(
          "solve",
          [](qp::Solver& s, const VectorXd& a, const VectorXd& l, const VectorXd& u, const VectorXd& xl,
             const VectorXd& xu, std::optional<std::vector<qp::ActiveConstraint>> warm) {
            return s.solve(a, l, u, xl, xu, warm ? &*warm : nullptr);
          },
          py::arg("a"), py::arg("l"), py::arg("u"), py::arg("xl"), py::arg("xu"), py::arg("warm") = py::none(),
          "Solves with the kept factorization; warm: a previous active_set to start from")
      .def_property_readonly("x", [](const qp::Solver& s) { return VectorXd(s.x()); })
      .def_property_readonly("status", [](const qp::Solver& s) { return s.info().status; })
      .def_property_readonly("info", [](const qp::Solver& s) { return s.info(); })
      .def_property_readonly("active_set", [](const qp::Solver& s) { return s.active_set(); })
      .def_property_readonly("row_multipliers", [](const qp::Solver& s) { return VectorXd(s.row_multipliers()); },
                             "y (m): G x + a = Cᵀy + z; ≥ 0 at a lower bound, ≤ 0 at an upper one, 0 when inactive")
      .def_property_readonly("bound_multipliers", [](const qp::Solver& s) { return VectorXd(s.bound_multipliers()); },
                             "z (n) for the bounds xl ≤ x ≤ xu, signed as row_multipliers")
      .def_property_readonly("n", &qp::Solver::n)
      .def_property_readonly("m", &qp::Solver::m)
      .def_property_readonly("factorized", &qp::Solver::factorized);

  // Recorded QPs (`frugal simulate --record-qp`, `frugal qp pack`), in the solver's canonical form.
  py::class_<qp::Problem>(m, "Problem", "A QP in the canonical form of Solver: G, a, C, l, u, xl, xu (and c0)")
      .def_readonly("name", &qp::Problem::name)
      .def_readonly("G", &qp::Problem::G)
      .def_readonly("a", &qp::Problem::a)
      .def_readonly("C", &qp::Problem::C)
      .def_readonly("l", &qp::Problem::l)
      .def_readonly("u", &qp::Problem::u)
      .def_readonly("xl", &qp::Problem::xl)
      .def_readonly("xu", &qp::Problem::xu)
      .def_readonly("c0", &qp::Problem::c0)
      .def_property_readonly("n", &qp::Problem::n)
      .def_property_readonly("m", &qp::Problem::m);
  m.def("read_qp", &qp::read_qp_file, py::arg("path"), "One .qp file (docs/solver.md) as a Problem");
  m.def("read_qp_sequence", &qp::read_qp_sequence, py::arg("path"),
        "The problems of a .qps file (frugal qp pack; bench/data/qp_sequences) as a list of Problem");
  m.def("kkt_residuals", &qp::kkt_residuals, py::arg("G"), py::arg("a"), py::arg("C"), py::arg("l"), py::arg("u"),
        py::arg("xl"), py::arg("xu"), py::arg("x"), py::arg("active"));
  m.def("solve_qp", &solve_qp, py::arg("P"), py::arg("q"), py::arg("G") = py::none(), py::arg("h") = py::none(),
        py::arg("A") = py::none(), py::arg("b") = py::none(), py::arg("lb") = py::none(), py::arg("ub") = py::none(),
        py::arg("settings") = py::none(),
        "min ½xᵀPx + qᵀx s.t. Gx ≤ h, Ax = b, lb ≤ x ≤ ub (qpsolvers' convention); x, or None unless optimal");
  m.def("simulate", &simulate, py::arg("config") = py::dict(), py::arg("out_dir") = py::none(),
        "Runs the closed loop of `frugal simulate` (config: the --config JSON as a dict); returns (summary dict, "
        "trajectory array with trajectory.csv's columns, qp_status as 0 optimal / 1 failed). out_dir (str or "
        "path): also writes summary.json and trajectory.csv there, as `frugal simulate --out DIR`; OSError "
        "before the run when it cannot be created or written");
  m.attr("trajectory_columns") =
      py::make_tuple("t_s", "ref_x_m", "ref_y_m", "ref_z_m", "hand_x_m", "hand_y_m", "hand_z_m", "com_x_m", "com_y_m",
                     "com_z_m", "e_hand_position_m", "e_hand_orientation_rad", "e_com_m", "e_posture_m", "qp_status",
                     "qp_iterations", "qp_solve_us", "controller_us", "refactorized", "active_inequalities");
}

#pragma once
// What every input of the .qp reader + solver must satisfy, checked by the libFuzzer target
// (fuzz/fuzz_qp.cpp) and by the regression test that replays every input that ever failed
// (tests/qp/test_fuzz_findings.cpp). check_qp_input returns "" when the input was handled
// correctly, else what went wrong:
//   - the reader either accepts the text, or throws ParseError "input.qp:LINE: expected …";
//     what it accepts is finite where it must be, G exactly symmetric, bounds without NaN;
//   - the solver (for problems small enough to fuzz quickly) never throws on what the reader
//     accepted, except std::invalid_argument for bounds that cross (l > u or xl > xu, which the
//     format does not forbid); factorize says NotSolved or NonConvex; x is finite, the objective
//     is never NaN;
//   - Optimal is confirmed by an independent check of the KKT conditions in long double (the
//     criteria of Info::kkt_relative, within 10× the tolerances);
//   - Infeasible is not contradicted: the projection of 0 onto the same constraints (G = I, a = 0)
//     is not a confirmed Optimal;
//   - a warm solve from the returned active set does not contradict the cold one (Optimal against
//     Infeasible).
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <string_view>

#include "qp/qp_file.hpp"
#include "qp/solver.hpp"

namespace frugal::fuzz {

// Problems beyond this are only parsed, not solved, so that an execution stays in the milliseconds.
inline constexpr int kMaxSolvedN = 400, kMaxSolvedM = 400;

// The relative KKT residuals of (x, active set) by the definitions of Info::kkt_relative, computed
// again from the problem's own data in long double, independently of the solver's internals.
inline qp::KKTResiduals independent_relative_kkt(const qp::Problem& p, const Eigen::VectorXd& x,
                                                 const std::vector<qp::ActiveConstraint>& active,
                                                 double feasibility_tol) {
  using L = long double;
  const int n = p.n(), m = p.m();
  // z_abs: per component the size of the multipliers' terms, |z_j| + (|C|ᵀ|y|)_j; bound_abs: |z_j| alone
  std::vector<L> r(n), a_abs(n), gx_abs(n), z_abs(n, 0), bound_abs(n, 0);
  L x_inf = 0, g_max = 0;
  for (int j = 0; j < n; ++j) {
    x_inf = std::max<L>(x_inf, std::fabs(L(x[j])));
    g_max = std::max<L>(g_max, std::fabs(L(p.G(j, j))));
  }
  for (int j = 0; j < n; ++j) {
    L gx = 0;
    for (int k = 0; k < n; ++k) gx += L(p.G(j, k)) * L(x[k]);
    r[j] = gx + L(p.a[j]);
    a_abs[j] = std::fabs(L(p.a[j]));
    gx_abs[j] = std::fabs(gx);
  }
  std::vector<L> row_norm(m, 0), cx(m, 0);
  for (int i = 0; i < m; ++i) {
    for (int j = 0; j < n; ++j) {
      row_norm[i] += L(p.C(i, j)) * L(p.C(i, j));
      cx[i] += L(p.C(i, j)) * L(x[j]);
    }
    row_norm[i] = std::sqrt(row_norm[i]);
  }
  qp::KKTResiduals rel;
  L sign_scaled = 0;
  const L allowance = L(feasibility_tol) + 64 * L(std::numeric_limits<double>::epsilon()) * x_inf;
  for (const qp::ActiveConstraint& c : active) {
    const bool row = c.kind == qp::ActiveConstraint::Kind::Row;
    const L lam = c.side == qp::ActiveConstraint::Side::Upper ? -L(c.multiplier) : L(c.multiplier);
    if (row) {
      for (int j = 0; j < n; ++j) {
        r[j] -= lam * L(p.C(c.index, j));
        z_abs[j] += std::fabs(lam * L(p.C(c.index, j)));
      }
    } else {
      r[c.index] -= lam;
      z_abs[c.index] += std::fabs(lam);
      bound_abs[c.index] += std::fabs(lam);
    }
    const L norm = row ? row_norm[c.index] : 1;
    const L value = row ? cx[c.index] : L(x[c.index]);
    const double lo = row ? p.l[c.index] : p.xl[c.index], hi = row ? p.u[c.index] : p.xu[c.index];
    const L slack = c.side == qp::ActiveConstraint::Side::Upper ? L(hi) - value : value - L(lo);
    if (c.multiplier != 0)
      rel.complementarity = std::max<double>(
          rel.complementarity, double(std::max<L>(0, std::fabs(slack) - allowance * norm) /
                                      std::max<L>(norm * x_inf + std::fabs(slack), std::numeric_limits<L>::min())));
    if (c.side != qp::ActiveConstraint::Side::Equal) sign_scaled = std::max<L>(sign_scaled, -L(c.multiplier) * norm);
  }
  L a_inf = 0, gx_inf = 0, z_inf = 0;
  for (int j = 0; j < n; ++j) {
    const L floor = a_abs[j] + gx_abs[j] + z_abs[j] + g_max * x_inf;
    if (r[j] != 0) rel.stationarity = std::max<double>(rel.stationarity, double(std::fabs(r[j]) / floor));
    a_inf = std::max(a_inf, a_abs[j]);
    gx_inf = std::max(gx_inf, gx_abs[j]);
    z_inf = std::max(z_inf, bound_abs[j]);
  }
  if (sign_scaled > 0) rel.dual_sign = double(sign_scaled / (a_inf + gx_inf + z_inf + g_max * x_inf));
  auto primal = [&](L viol, L norm) {
    const L excess = std::max<L>(0, viol - allowance * norm);
    if (excess > 0) rel.primal = std::max<double>(rel.primal, double(excess / (norm * x_inf + viol)));
  };
  for (int i = 0; i < m; ++i) primal(std::max(L(p.l[i]) - cx[i], cx[i] - L(p.u[i])), row_norm[i]);
  for (int j = 0; j < n; ++j) primal(std::max(L(p.xl[j]) - L(x[j]), L(x[j]) - L(p.xu[j])), 1);
  return rel;
}

inline std::string check_qp_input(std::string_view text) {
  const std::string name = "input.qp";
  qp::Problem p;
  try {
    p = qp::parse_qp(text, name);
  } catch (const qp::ParseError& e) {
    const std::string what = e.what();
    // "input.qp:LINE: expected …"
    std::size_t k = name.size() + 1;
    if (what.rfind(name + ":", 0) != 0 || k >= what.size() || !std::isdigit(static_cast<unsigned char>(what[k])))
      return "parse error without FILE:LINE: " + what;
    while (k < what.size() && std::isdigit(static_cast<unsigned char>(what[k]))) ++k;
    if (what.compare(k, 11, ": expected ") != 0) return "parse error without 'expected': " + what;
    return "";
  } catch (const std::exception& e) {
    return std::string("reader threw something else than ParseError: ") + e.what();
  }
  const int n = p.n(), m = p.m();
  if (!(p.G.allFinite() && p.C.allFinite() && p.a.allFinite() && std::isfinite(p.c0))) return "reader accepted non-finite data";
  if (p.G != p.G.transpose()) return "reader accepted an asymmetric G";
  auto no_nan = [](const Eigen::VectorXd& v) { return !v.array().isNaN().any(); };
  if (!(no_nan(p.l) && no_nan(p.u) && no_nan(p.xl) && no_nan(p.xu))) return "reader accepted a NaN bound";
  if ((p.l.array() == std::numeric_limits<double>::infinity()).any() ||
      (p.xl.array() == std::numeric_limits<double>::infinity()).any() ||
      (p.u.array() == -std::numeric_limits<double>::infinity()).any() ||
      (p.xu.array() == -std::numeric_limits<double>::infinity()).any())
    return "reader accepted an infinite bound on the wrong side";
  if (n > kMaxSolvedN || m > kMaxSolvedM) return "";

  const bool crossing = (p.l.array() > p.u.array()).any() || (p.xl.array() > p.xu.array()).any();
  qp::Solver s;
  const qp::Settings settings;
  qp::Status st;
  try {
    s.setup(n, m, settings);
    const qp::Status f = s.factorize(p.G, p.C);
    if (f == qp::Status::NonConvex) return "";
    if (f != qp::Status::NotSolved) return "factorize returned " + std::string(qp::to_string(f));
    st = s.solve(p.a, p.l, p.u, p.xl, p.xu);
  } catch (const std::invalid_argument& e) {
    if (crossing) return "";
    return std::string("solver threw on valid input: ") + e.what();
  } catch (const std::exception& e) {
    return std::string("solver threw: ") + e.what();
  }
  if (crossing) return "solver accepted crossing bounds";
  if (st == qp::Status::NotSolved) return "solve returned not_solved";
  if (!s.x().allFinite()) return "x is not finite";
  if (std::isnan(s.info().objective)) return "objective is NaN";
  const std::string status(qp::to_string(st));
  if (st == qp::Status::Optimal) {
    const qp::KKTResiduals r = independent_relative_kkt(p, s.x(), s.active_set(), settings.feasibility_tol);
    const double stol = 10 * settings.stationarity_check_tol, ptol = 10 * settings.primal_check_tol;
    if (!(r.stationarity <= stol && r.dual_sign <= stol && r.primal <= ptol && r.complementarity <= ptol))
      return "optimal not confirmed by the independent check: stationarity " + std::to_string(r.stationarity) +
             ", primal " + std::to_string(r.primal) + ", complementarity " + std::to_string(r.complementarity) +
             ", dual sign " + std::to_string(r.dual_sign);
  }
  // Warm start from the returned active set: no contradiction with the cold solve.
  const std::vector<qp::ActiveConstraint> warm = s.active_set();
  const qp::Status sw = s.solve(p.a, p.l, p.u, p.xl, p.xu, &warm);
  if ((st == qp::Status::Optimal && sw == qp::Status::Infeasible) || (st == qp::Status::Infeasible && sw == qp::Status::Optimal))
    return "cold solve " + status + ", warm solve " + std::string(qp::to_string(sw));
  if (st == qp::Status::Infeasible) {
    // The projection of 0 onto the same constraints must not be a confirmed optimum.
    qp::Solver proj;
    proj.setup(n, m, settings);
    if (proj.factorize(Eigen::MatrixXd::Identity(n, n), p.C) != qp::Status::NotSolved) return "identity not factorized";
    if (proj.solve(Eigen::VectorXd::Zero(n), p.l, p.u, p.xl, p.xu) == qp::Status::Optimal) {
      const qp::Problem& q = p;
      qp::Problem feas = q;
      feas.G = Eigen::MatrixXd::Identity(n, n);
      feas.a.setZero();
      const qp::KKTResiduals r = independent_relative_kkt(feas, proj.x(), proj.active_set(), settings.feasibility_tol);
      if (r.primal <= 10 * settings.primal_check_tol)
        return "infeasible, but the projection of 0 onto the constraints is feasible";
    }
  }
  return "";
}

}  // namespace frugal::fuzz

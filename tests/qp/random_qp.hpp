#pragma once
// Random QPs in frugal's canonical form with a KNOWN optimum, built backwards from the KKT
// conditions: pick x*, decide for every row/bound whether it is an equality, active at its lower
// or upper side (with a positive multiplier, or zero for a weakly active one) or inactive (with
// slack), then set a = −Gx* + Cᵀy + z so that (x*, y, z) satisfies stationarity exactly.
// Since G is positive definite, x* is the unique minimizer.
#include <Eigen/Core>
#include <Eigen/QR>
#include <cmath>
#include <limits>
#include <random>

#include "qp/qp_file.hpp"

namespace frugal::qp::testing {

struct RandomSpec {
  int n = 10;
  int m = 12;
  double p_eq = 0.15;          // probability that a row is an equality
  double p_active = 0.3;       // probability that an inequality row is active (either side)
  double p_bounded = 0.5;      // probability that a variable has bounds
  double p_bound_active = 0.3; // probability that a bounded variable sits at a bound
  double p_fixed = 0.0;        // probability that a variable is fixed
  double p_weak = 0.0;         // probability that an active constraint has a zero multiplier
  int zero_rows = 0;           // all-zero rows appended (with l ≤ 0 ≤ u)
  int dependent_eqs = 0;       // rows that are combinations of equality rows (consistent)
  double cond = 1e2;           // spread of the Hessian eigenvalues
};

struct KnownQP {
  Problem p;
  Eigen::VectorXd x_star;
  double f_star = 0;           // ½x*ᵀGx* + aᵀx*
};

inline KnownQP make_known_qp(const RandomSpec& s, std::mt19937& rng) {
  const double inf = std::numeric_limits<double>::infinity();
  std::normal_distribution<double> N(0.0, 1.0);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  auto randn = [&](int r, int c) {
    Eigen::MatrixXd M(r, c);
    for (int j = 0; j < c; ++j)
      for (int i = 0; i < r; ++i) M(i, j) = N(rng);
    return M;
  };
  const int n = s.n;
  KnownQP k;
  Problem& p = k.p;
  // G = Q diag(λ) Qᵀ with λ log-spaced over [1, cond].
  Eigen::MatrixXd A = randn(n, n);
  Eigen::MatrixXd Q = Eigen::HouseholderQR<Eigen::MatrixXd>(A).householderQ();
  Eigen::VectorXd lam(n);
  for (int i = 0; i < n; ++i) lam[i] = std::pow(s.cond, n > 1 ? double(i) / (n - 1) : 0.0);
  p.G = Q * lam.asDiagonal() * Q.transpose();
  p.G = 0.5 * (p.G + p.G.transpose()).eval();

  const int m_base = s.m;
  const int m = m_base + s.dependent_eqs + s.zero_rows;
  p.C = Eigen::MatrixXd::Zero(m, n);
  p.C.topRows(m_base) = randn(m_base, n);
  k.x_star = randn(n, 1);
  const Eigen::VectorXd& x = k.x_star;
  p.l.resize(m);
  p.u.resize(m);
  Eigen::VectorXd y = Eigen::VectorXd::Zero(m);
  std::vector<int> eq_rows;
  auto mult = [&]() { return U(rng) < s.p_weak ? 0.0 : 0.1 + 2.0 * U(rng); };
  for (int i = 0; i < m_base; ++i) {
    const double v = p.C.row(i).dot(x);
    const double r = U(rng);
    if (r < s.p_eq) {
      p.l[i] = p.u[i] = v;
      y[i] = N(rng);
      eq_rows.push_back(i);
    } else if (r < s.p_eq + s.p_active) {
      const bool lower = U(rng) < 0.5;
      const double other = U(rng) < 0.3 ? inf : 0.5 + 2 * U(rng);  // the other side: slack or none
      if (lower) {
        p.l[i] = v;
        p.u[i] = v + other;
        y[i] = mult();
      } else {
        p.u[i] = v;
        p.l[i] = v - other;
        y[i] = -mult();
      }
    } else {
      const double lo = U(rng) < 0.2 ? inf : 0.1 + 2 * U(rng);
      const double hi = U(rng) < 0.2 ? inf : 0.1 + 2 * U(rng);
      p.l[i] = v - lo;
      p.u[i] = (lo == inf && hi == inf) ? v + 1.0 : v + hi;
    }
  }
  // Dependent equalities: combinations of existing equality rows, consistent right-hand side.
  for (int t = 0; t < s.dependent_eqs; ++t) {
    const int i = m_base + t;
    if (eq_rows.empty()) {
      p.l[i] = -1;
      p.u[i] = 1;
      continue;
    }
    for (int e : eq_rows) p.C.row(i) += N(rng) * p.C.row(e);
    p.l[i] = p.u[i] = p.C.row(i).dot(x);
  }
  for (int t = 0; t < s.zero_rows; ++t) {
    const int i = m_base + s.dependent_eqs + t;
    p.l[i] = t % 2 ? 0.0 : -1.0;
    p.u[i] = t % 3 ? 1.0 : inf;
  }
  p.xl.resize(n);
  p.xu.resize(n);
  Eigen::VectorXd z = Eigen::VectorXd::Zero(n);
  for (int j = 0; j < n; ++j) {
    const double r = U(rng);
    if (r < s.p_fixed) {
      p.xl[j] = p.xu[j] = x[j];
      z[j] = N(rng);
    } else if (r < s.p_fixed + s.p_bounded) {
      if (U(rng) < s.p_bound_active) {
        if (U(rng) < 0.5) {
          p.xl[j] = x[j];
          p.xu[j] = x[j] + 0.5 + U(rng);
          z[j] = mult();
        } else {
          p.xu[j] = x[j];
          p.xl[j] = U(rng) < 0.3 ? -inf : x[j] - 0.5 - U(rng);
          z[j] = -mult();
        }
      } else {
        p.xl[j] = x[j] - 0.2 - U(rng);
        p.xu[j] = x[j] + 0.2 + U(rng);
      }
    } else {
      p.xl[j] = -inf;
      p.xu[j] = inf;
    }
  }
  p.a = -p.G * x + p.C.transpose() * y + z;
  p.c0 = 0;
  p.name = "random";
  k.f_star = 0.5 * x.dot(p.G * x) + p.a.dot(x);
  return k;
}

}  // namespace frugal::qp::testing

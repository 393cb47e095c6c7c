#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"  // (GCC 12's false positives in Eigen's AVX-512 code)
#include "qp/kkt_check.hpp"

#include "qp/kernels.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace frugal::qp {
namespace {
constexpr double kTiny = std::numeric_limits<double>::min();  // guards a ratio whose numerator is 0
constexpr double kRoundingUlps = 64;  // the rounding of x, in units of ε·‖x‖∞
}  // namespace

void KktCheck::setup(int n, int m) {
  Gx_.setZero(n);
  residual_.setZero(n);
  floor_terms_.setZero(n);
  active_rows_.assign(std::min(n, m) + 1, 0);
  active_row_mult_.setZero(std::min(n, m) + 1);
}

// For ‖x‖∞ beyond 2^400 the dot is taken with x/2^e and scaled back with ldexp (½Gx + a is finite:
// it is part of the finite stationarity residual).
double objective_value(const Eigen::VectorXd& x, const Eigen::VectorXd& Gx, const Eigen::VectorXd& a, double x_inf) {
  constexpr int kBig = 400;
  if (!(x_inf > std::ldexp(1.0, kBig))) return x.dot(0.5 * Gx + a);
  const int e = std::ilogb(x_inf);
  double dot = 0.0;
  for (Eigen::Index j = 0; j < x.size(); ++j) dot += std::ldexp(x[j], -e) * (0.5 * Gx[j] + a[j]);
  return std::ldexp(dot, e);
}

// Each residual is compared with the problem's own scale for it, without an absolute floor (a
// problem whose data are all 1e-150 is judged as one whose data are 1), and constraint by constraint
// or variable by variable, so that a huge term in one place does not hide a wrong answer in another
// (a linear term of 1.8e308 on x₀ must not excuse a wrong x₁):
//   stationarity  |(Gx + a − Cᵀy − z)_j| ≤ stationarity_check_tol · (|a_j| + |(Gx)_j| + (|C|ᵀ|y|)_j + |z_j| +
//                 gmax·‖x‖∞) for every j (gmax = max |G_jj| ≥ |G_jk|): the size of the terms that cancel
//                 in component j, whose rounding is what it can reach (a componentwise backward error:
//                 multipliers of 1e302 on rows with a coefficient of 0.01 on x₁ leave 1e284 in it)
//   dual sign     max −λ_k·‖n_k‖₂ over the inequalities ≤ stationarity_check_tol · (‖a‖∞ + ‖Gx‖∞ + ‖z‖∞ +
//                 gmax·‖x‖∞)
//   primal        for every constraint, the violation beyond (feasibility_tol + 64ε‖x‖∞)·‖row‖₂ ≤
//                 primal_check_tol · (‖row‖₂·‖x‖∞ + violation) (a bound's row is e_j)
//   complement.   for every active constraint with λ ≠ 0, the |slack| beyond the same allowance ≤
//                 primal_check_tol · (‖row‖₂·‖x‖∞ + |slack|)
// i.e. each constraint's or variable's own data times the solution's size, the scale at which x is
// determined.
bool KktCheck::check(const KktPoint& p, const Settings& settings, Info& info) {
  const int n = static_cast<int>(p.x.size()), m = p.C.rows();
  const ActiveSet& act = p.active;
  const ProblemBounds& b = p.bounds;
  const Eigen::VectorXd& x = p.x;
  const Eigen::VectorXd& Cx = p.Cx;
  const Eigen::VectorXd& a = p.a;
  p.G.times(x, Gx_);
  const double x_inf = x.lpNorm<Eigen::Infinity>();
  residual_ = Gx_ + a;
  // The scale of each component's terms: |z_j| of the active bounds, then (|C|ᵀ|y|)_j of the active
  // rows (their products cancel in stationarity, so their rounding is what component j can reach).
  Eigen::VectorXd& floor_terms = floor_terms_;
  floor_terms.setZero();
  KKTResiduals& kkt = info.kkt;
  KKTResiduals& rel = info.kkt_relative;
  kkt = KKTResiduals{};
  rel = KKTResiduals{};
  double sign_scaled = 0.0;
  int rows = 0;
  // A constraint may be off by feasibility_tol·‖row‖ (the tolerance of the dual loop) and by the
  // rounding of x itself, about ε·‖x‖∞ in every component whatever its size (x = Jy sums n terms).
  const double allowance = settings.feasibility_tol + kRoundingUlps * std::numeric_limits<double>::epsilon() * x_inf;
  for (int k = 0; k < act.size(); ++k) {
    const int id = act.id(k);
    const double mult = act.multiplier(k);
    const double lam = act.sign(k) * mult;
    const double norm = id < m ? p.C.row_norm(id) : 1.0;
    if (id >= m) {
      residual_[id - m] -= lam;
      floor_terms[id - m] += std::abs(lam);
    } else {
      active_rows_[rows] = id;
      active_row_mult_[rows++] = lam;
    }
    const double value = id < m ? Cx[id] : x[id - m];
    const double slack = (act.sign(k) > 0 ? value : -value) - b.rhs(id, act.sign(k), act.is_equality(k));
    kkt.complementarity = std::max(kkt.complementarity, std::abs(mult * slack));
    if (mult != 0.0)
      rel.complementarity = std::max(rel.complementarity, std::max(0.0, std::abs(slack) - allowance * norm) /
                                                              std::max(norm * x_inf + std::abs(slack), kTiny));
    if (!act.is_equality(k)) {
      kkt.dual_sign = std::max(kkt.dual_sign, -mult);
      sign_scaled = std::max(sign_scaled, -mult * norm);
    }
  }
  const double z_inf = floor_terms.lpNorm<Eigen::Infinity>();  // (bounds only: the dual sign's scale)
  // Cᵀy and |C|ᵀ|y| over the active rows only, by 8-row chunks in registers, reading those columns of Cᵀ only.
  {
    using kernels::Chunk;
    const double* ct = p.C.transposed().data();
    const Eigen::Index ld = p.C.row_stride();
    const int* ids = active_rows_.data();
    const double* lam = active_row_mult_.data();
    int i = 0;
    for (; i + 8 <= n; i += 8) {
      Chunk a0 = Chunk::Zero(), a1 = Chunk::Zero(), s0 = Chunk::Zero(), s1 = Chunk::Zero();
      int r = 0;
      for (; r + 2 <= rows; r += 2) {
        const auto c0 = Eigen::Map<const Chunk>(ct + ids[r] * ld + i);
        const auto c1 = Eigen::Map<const Chunk>(ct + ids[r + 1] * ld + i);
        a0 += lam[r] * c0;
        a1 += lam[r + 1] * c1;
        s0 += std::abs(lam[r]) * c0.cwiseAbs();
        s1 += std::abs(lam[r + 1]) * c1.cwiseAbs();
      }
      if (r < rows) {
        const auto c0 = Eigen::Map<const Chunk>(ct + ids[r] * ld + i);
        a0 += lam[r] * c0;
        s0 += std::abs(lam[r]) * c0.cwiseAbs();
      }
      residual_.segment<8>(i) -= a0 + a1;
      floor_terms.segment<8>(i) += s0 + s1;
    }
    for (; i < n; ++i)
      for (int r = 0; r < rows; ++r) {
        residual_[i] -= lam[r] * ct[ids[r] * ld + i];
        floor_terms[i] += std::abs(lam[r] * ct[ids[r] * ld + i]);
      }
  }
  kkt.stationarity = residual_.lpNorm<Eigen::Infinity>();
  info.objective = objective_value(x, Gx_, a, x_inf);
  const double g_terms = p.G.max_diagonal() * x_inf;
  rel.stationarity = (residual_.array().abs() /
                      (a.array().abs() + Gx_.array().abs() + floor_terms.array() + g_terms).max(kTiny))
                         .maxCoeff();
  rel.dual_sign = sign_scaled == 0.0 ? 0.0
                                     : sign_scaled / std::max(a.lpNorm<Eigen::Infinity>() + Gx_.lpNorm<Eigen::Infinity>() +
                                                                  z_inf + g_terms,
                                                              kTiny);
  // Primal, absolute then relative (vectorized: a free side is ∓inf, whose violation −inf gives 0).
  if (m > 0) {
    const Eigen::VectorXd& norms = p.C.row_norms();
    auto viol = (b.l - Cx).array().max(Cx.array() - b.u.array());
    kkt.primal = std::max(kkt.primal, viol.maxCoeff());
    // (A row skipped as all-zero, norm 0, is held to 0ᵀx within feasibility_tol, as solve does.)
    rel.primal = ((viol - allowance * norms.array() - (norms.array() == 0.0).cast<double>() * settings.feasibility_tol)
                      .max(0.0) /
                  (norms.array() * x_inf + viol).max(kTiny))
                     .maxCoeff();
  }
  {
    auto viol = (b.xl - x).array().max(x.array() - b.xu.array());
    kkt.primal = std::max(kkt.primal, viol.maxCoeff());
    rel.primal = std::max(rel.primal, ((viol - allowance).max(0.0) / (x_inf + viol).max(kTiny)).maxCoeff());
  }
  // (Comparisons written so that NaN fails them.)
  return rel.stationarity <= settings.stationarity_check_tol && rel.dual_sign <= settings.stationarity_check_tol &&
         rel.primal <= settings.primal_check_tol && rel.complementarity <= settings.primal_check_tol;
}

// y ≥ 0 on inequalities, Σ yᵢnᵢ = 0 and Σ yᵢbᵢ > 0 (no x can meet nᵢᵀx ≥ bᵢ for all i), accepted only
// when the normals cancel to rounding (‖Σ yᵢnᵢ‖∞ ≤ 1e-9·Σ|yᵢ|‖nᵢ‖∞) and Σ yᵢbᵢ is clearly positive
// (> 1e-9·Σ|yᵢbᵢ|); a problem with a feasible point x₀ has Σ yᵢbᵢ ≤ (Σ yᵢnᵢ)ᵀx₀ for every such y, so a
// feasible problem cannot pass with a rounding-level sum.
bool farkas_certificate_holds(int p, int psign, bool peq, const Eigen::VectorXd& rates, const ActiveSet& active,
                              const TiledRows& C, const ProblemBounds& bounds, Eigen::VectorXd& sum) {
  constexpr double kCertificateTol = 1e-9;
  const int m = C.rows();
  auto add_normal = [&](int id, double coef) {
    if (id < m) sum.noalias() += coef * C.row_vector(id);
    else sum[id - m] += coef;
  };
  auto normal_inf = [&](int id) { return id < m ? C.row_vector(id).lpNorm<Eigen::Infinity>() : 1.0; };
  sum.setZero();
  add_normal(p, psign);
  double weight = normal_inf(p), beta = bounds.rhs(p, psign, peq), beta_terms = std::abs(beta);
  for (int k = 0; k < active.size(); ++k) {
    const double y = -rates[k];
    if (!active.is_equality(k) && y < 0) return false;
    const int id = active.id(k);
    add_normal(id, y * active.sign(k));
    weight += std::abs(y) * normal_inf(id);
    const double rhs = bounds.rhs(id, active.sign(k), active.is_equality(k));
    beta += y * rhs;
    beta_terms += std::abs(y * rhs);
  }
  return sum.lpNorm<Eigen::Infinity>() <= kCertificateTol * weight && beta > kCertificateTol * beta_terms;
}

}  // namespace frugal::qp

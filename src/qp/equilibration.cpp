#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"  // (GCC 12's false positives in Eigen's AVX-512 code)
#include "qp/equilibration.hpp"

#include <cmath>
#include <limits>

namespace frugal::qp {

double inverse_sqrt_pow2(double v) {
  if (!(v > 0) || !(v < std::numeric_limits<double>::infinity())) return 1.0;
  const int e = std::ilogb(v);
  return std::ldexp(1.0, -static_cast<int>(std::floor(e / 2.0)));
}

void ruiz_equilibrate(Eigen::MatrixXd& G, Eigen::MatrixXd& C, Eigen::VectorXd& D, Eigen::VectorXd& E, double& sigma) {
  const Eigen::Index n = G.rows(), m = C.rows();
  D.setOnes(n);
  E.setOnes(m);
  Eigen::VectorXd d(n), e(m);
  for (int iteration = 0; iteration < 40; ++iteration) {
    bool changed = false;
    for (Eigen::Index j = 0; j < n; ++j) {
      double most = G.col(j).cwiseAbs().maxCoeff();
      if (m > 0) most = std::max(most, C.col(j).cwiseAbs().maxCoeff());
      d[j] = inverse_sqrt_pow2(most);
      changed |= d[j] != 1.0;
    }
    for (Eigen::Index i = 0; i < m; ++i) {
      e[i] = inverse_sqrt_pow2(C.row(i).cwiseAbs().maxCoeff());
      changed |= e[i] != 1.0;
    }
    if (!changed) break;
    G = d.asDiagonal() * G * d.asDiagonal();
    C = e.asDiagonal() * C * d.asDiagonal();
    D = D.cwiseProduct(d);
    E = E.cwiseProduct(e);
  }
  const double gmax = G.diagonal().cwiseAbs().maxCoeff();
  sigma = gmax > 0 && gmax < std::numeric_limits<double>::infinity() ? std::ldexp(1.0, -std::ilogb(gmax)) : 1.0;
  G *= sigma;
}

}  // namespace frugal::qp

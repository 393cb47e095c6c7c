#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"  // (GCC 12's false positives in Eigen's AVX-512 code)
#include "qp/equality_block.hpp"

#include <algorithm>

namespace frugal::qp {

void EqualityBlock::setup(int n, int m) {
  metric_.setZero(m + n);
  candidates_.assign(n + m, -1);
  added_ids_.assign(n, -1);
  invalidate();
}

void EqualityBlock::allocate(int padded_n, bool single) {
  const auto n = added_ids_.size();
  J_.setZero(single ? 0 : padded_n, single ? 0 : n);
  Jf_.setZero(single ? padded_n : 0, single ? n : 0);
  R_.setZero(n, n);
  R_inverse_.setZero(n, n);
}

void EqualityBlock::release() {
  for (Eigen::MatrixXd* M : {&J_, &R_, &R_inverse_}) M->resize(0, 0);
  Jf_.resize(0, 0);
  kept_ = false;
}

void EqualityBlock::keep(const int* ids, int count, int added, double dependency_tol, GIUpdates& gi,
                         const ActiveSet& active, const Eigen::VectorXd& metric) {
  count_ = count;
  added_ = added;
  dependency_tol_ = dependency_tol;  // (the settings may change between solves)
  std::copy(ids, ids + count, candidates_.begin());
  if (gi.single()) Jf_ = gi.J_single();
  else J_ = gi.J();
  for (int c = 0; c < added; ++c) {
    R_.col(c).head(c + 1) = gi.R().col(c).head(c + 1);
    added_ids_[c] = active.id(c);
  }
  R_inverse_.leftCols(added) = gi.R_inverse().leftCols(added);
  metric_ = metric;
  kept_ = true;
}

bool EqualityBlock::matches(const int* ids, int count, double dependency_tol) const {
  return kept_ && count == count_ && dependency_tol == dependency_tol_ && std::equal(ids, ids + count, candidates_.begin());
}

int EqualityBlock::restore(GIUpdates& gi, ActiveSet& active, Eigen::VectorXd& metric) const {
  const int p = added_;
  if (gi.single()) gi.J_single() = Jf_;
  else gi.J() = J_;
  for (int c = 0; c < p; ++c) {
    gi.R().col(c).head(c + 1) = R_.col(c).head(c + 1);
    active.place(c, added_ids_[c], 1, true, 0.0);
  }
  gi.R_inverse().leftCols(p) = R_inverse_.leftCols(p);
  metric = metric_;
  gi.mark_materialized();
  gi.count_changes(p);
  active.set_size(p);
  return p;
}

}  // namespace frugal::qp

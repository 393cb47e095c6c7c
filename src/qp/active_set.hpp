#pragma once
// The active set of the dual method and the problem's bounds that its constraints read.
//
// Constraint ids: 0..m-1 are the rows of C, m..m+n-1 the bounds of x_0..x_{n-1}. Each active
// constraint k has an id, an orientation sign (+1: normal +c, the lower side; −1: normal −c, the
// upper side), so that it reads  sign·cᵀx ≥ rhs  (or = rhs for an equality), and a multiplier
// (≥ 0 for an inequality at a dual feasible point).
#include "qp/solver_types.hpp"

#include <algorithm>

#include <Eigen/Core>
#include <vector>

namespace frugal::qp {

// The bound vectors of the current solve (l ≤ Cx ≤ u, xl ≤ x ≤ xu), addressed by constraint id.
struct ProblemBounds {
  int m = 0;
  Eigen::VectorXd l, u, xl, xu;
  void setup(int n, int rows) {
    m = rows;
    l.setZero(rows), u.setZero(rows), xl.setZero(n), xu.setZero(n);
  }
  double lower(int id) const { return id < m ? l[id] : xl[id - m]; }
  double upper(int id) const { return id < m ? u[id] : xu[id - m]; }
  // The right-hand side of  sign·cᵀx ≥ rhs  (equalities read the lower bound, sign +1).
  double rhs(int id, int sign, bool eq) const {
    const double lo = lower(id), hi = upper(id);
    if (eq) return sign > 0 ? lo : -lo;
    return sign > 0 ? lo : -hi;
  }
};

class ActiveSet {
 public:
  void setup(int n, int m) {
    m_ = m;
    q_ = 0;
    id_.assign(n, -1);
    sign_.assign(n, 0);
    eq_.assign(n, 0);
    mult_.setZero(n);
    pos_.assign(n + m, -1);
  }
  int size() const { return q_; }
  int id(int k) const { return id_[k]; }
  int sign(int k) const { return sign_[k]; }
  bool is_equality(int k) const { return eq_[k] != 0; }
  bool is_bound(int k) const { return id_[k] >= m_; }
  double multiplier(int k) const { return mult_[k]; }
  Eigen::VectorXd& multipliers() { return mult_; }  // the first size() entries are the active ones
  const Eigen::VectorXd& multipliers() const { return mult_; }
  // Position of constraint id in the set, or −1.
  int position(int id) const { return pos_[id]; }
  bool contains(int id) const { return pos_[id] >= 0; }

  // Constraint id at position pos (pos ≤ size(); grow() counts it in).
  void place(int pos, int id, int sign, bool eq, double multiplier) {
    id_[pos] = id;
    sign_[pos] = static_cast<signed char>(sign);
    eq_[pos] = eq ? 1 : 0;
    mult_[pos] = multiplier;
    pos_[id] = pos;
  }
  void append(int id, int sign, bool eq, double multiplier) { place(q_++, id, sign, eq, multiplier); }
  void set_size(int q) { q_ = q; }  // after place()s at positions 0..q-1 (a block add)
  // Removes position k, the later ones move down by one (as R's columns do).
  void erase(int k) {
    pos_[id_[k]] = -1;
    for (int j = k; j + 1 < q_; ++j) {
      id_[j] = id_[j + 1];
      sign_[j] = sign_[j + 1];
      eq_[j] = eq_[j + 1];
      mult_[j] = mult_[j + 1];
      pos_[id_[j]] = j;
    }
    --q_;
  }
  void clear() {
    for (int k = 0; k < q_; ++k) pos_[id_[k]] = -1;
    q_ = 0;
  }
  // Inequality multipliers below zero (rounding) set to zero.
  void clamp_inequality_multipliers() {
    for (int k = 0; k < q_; ++k)
      if (!eq_[k]) mult_[k] = std::max(mult_[k], 0.0);
  }
  // The set in the public form (ActiveConstraint), into out (cleared; its capacity reserved by the caller).
  void export_to(std::vector<ActiveConstraint>& out) const {
    out.clear();
    for (int k = 0; k < q_; ++k) {
      const int id = id_[k];
      ActiveConstraint c;
      c.kind = id < m_ ? ActiveConstraint::Kind::Row : ActiveConstraint::Kind::Bound;
      c.index = id < m_ ? id : id - m_;
      if (eq_[k]) {
        c.side = ActiveConstraint::Side::Equal;
        c.multiplier = sign_[k] * mult_[k];
      } else {
        c.side = sign_[k] > 0 ? ActiveConstraint::Side::Lower : ActiveConstraint::Side::Upper;
        c.multiplier = mult_[k];
      }
      out.push_back(c);
    }
  }

 private:
  int m_ = 0, q_ = 0;
  std::vector<int> id_;
  std::vector<signed char> sign_, eq_;
  Eigen::VectorXd mult_;
  std::vector<int> pos_;  // m+n: position in the set or −1
};

}  // namespace frugal::qp

#pragma once
// The kept equality block: the state (J, R, R⁻¹, the active equalities, the selection metric) that
// adding a cold start's equalities as one block left under the current factorization. It depends on
// G, C and which constraints are equalities only, so under frozen matrices the next cold solves copy
// it instead of adding the block again.
#include "qp/active_set.hpp"
#include "qp/gi_updates.hpp"

#include <Eigen/Core>
#include <vector>

namespace frugal::qp {

class EqualityBlock {
 public:
  void setup(int n, int m);
  void allocate(int padded_n, bool single = false);  // the copies of J (in float when single), R, R⁻¹
  void release();
  // Forget it (the matrices changed).
  void invalidate() {
    blocks_seen_ = 0;
    kept_ = false;
  }
  // Counts a block of equalities added under this factorization; true from the second on, when
  // keeping it pays (a cold solve after every factorize never pays for the copy).
  bool worth_keeping() { return ++blocks_seen_ >= 2; }
  // Keeps the state after a block add of the candidates ids[0..count) that added `added` of them.
  void keep(const int* ids, int count, int added, double dependency_tol, GIUpdates& gi, const ActiveSet& active,
            const Eigen::VectorXd& metric);
  // Whether the kept block is the one that adding ids[0..count) with this tolerance would produce.
  bool matches(const int* ids, int count, double dependency_tol) const;
  // Writes the kept state back (as the block add would); returns how many constraints it holds.
  int restore(GIUpdates& gi, ActiveSet& active, Eigen::VectorXd& metric) const;

 private:
  Eigen::MatrixXd J_, R_, R_inverse_;
  Eigen::MatrixXf Jf_;               // J instead of J_ when GIUpdates keeps J in float
  Eigen::VectorXd metric_;           // the selection metric of that state (m+n)
  std::vector<int> candidates_;      // the ids the block add was given
  std::vector<int> added_ids_;       // the ones it added, in order
  int count_ = 0, added_ = 0;
  double dependency_tol_ = 0;
  int blocks_seen_ = 0;
  bool kept_ = false;
};

}  // namespace frugal::qp

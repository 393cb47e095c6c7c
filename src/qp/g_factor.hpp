#pragma once
// The factor of the Hessian G (n×n, symmetric positive definite, or G + εI in proximal mode):
// G = LLᵀ with J0 = L⁻ᵀ and L⁻¹ kept explicitly, so that the solver's products with them are plain
// panel products. G's trailing variables whose rows are diagonal (in a whole-body controller the
// contact forces with their ε‖f‖² cost) are decoupled: L is diagonal there and only the leading
// dense block of size dense() costs O(k³). The dense blocks are stored padded to whole kernel blocks
// (cholesky.hpp); their pad rows and columns are the identity's.
#include <Eigen/Core>

namespace frugal::qp {

class GFactor {
 public:
  // Sizes the O(n) parts (G's diagonal); allocate() the n×n ones.
  void setup(int n);
  void allocate();  // the n×n storage of the factor (padded)
  void release();
  bool allocated() const { return allocated_; }
  // Bytes that allocate() takes for n variables.
  static double bytes(int n);

  // Finds G's decoupled trailing variables and keeps G's diagonal (always needed, also on the
  // solver's transformed path, which factorizes elsewhere).
  void split(const Eigen::Ref<const Eigen::MatrixXd>& G);
  // Keeps G's leading dense block (for G·x) without factorizing it (the transformed path).
  void keep_dense_block(const Eigen::Ref<const Eigen::MatrixXd>& G);
  // Factorizes G + εI (after split). False when it is not positive definite to working precision.
  bool factorize(const Eigen::Ref<const Eigen::MatrixXd>& G, double epsilon);

  int n() const { return n_; }
  int dense() const { return dense_; }     // G's trailing n − dense() variables are decoupled
  double epsilon() const { return eps_; }  // the ε added to G's diagonal by the last factorize
  const Eigen::VectorXd& diagonal() const { return diag_; }  // of the user's G (without ε)
  double max_diagonal() const { return max_diag_; }          // max |G_jj|, which bounds every |G_jk|
  // J0 = L⁻ᵀ, upper triangular, in the leading n×n block (padded storage).
  const Eigen::MatrixXd& inverse_transpose() const { return J0_; }
  // out = G·x with the user's G (no ε): the dense block, then the diagonal.
  void times(const Eigen::VectorXd& x, Eigen::VectorXd& out) const;
  // The user's G again, dense (allocates: for the solver's transformed path only).
  Eigen::MatrixXd matrix() const;
  // out = J0ᵀ·M and out = J0·M (M with n rows; for J0·M, M lower trapezoidal as Householder vectors).
  void inverse_transpose_t_times(const Eigen::Ref<const Eigen::MatrixXd>& M, Eigen::Ref<Eigen::MatrixXd> out) const;
  void inverse_transpose_times(const Eigen::Ref<const Eigen::MatrixXd>& M, Eigen::Ref<Eigen::MatrixXd> out) const;

 private:
  int n_ = 0;
  bool allocated_ = false;
  Eigen::VectorXd diag_;
  double max_diag_ = 0;
  int dense_ = 0;
  int cleared_for_dense_ = -1;  // dense_ when J0_ was last cleared (its zeros outside the blocks are kept)
  double eps_ = 0;
  Eigen::MatrixXd L_;           // the Cholesky factor of the dense block (+εI) in its lower triangle, padded
  Eigen::MatrixXd dense_G_;     // G's leading dense block as given (without ε), for G·x
  Eigen::MatrixXd J0_;          // L⁻ᵀ (upper triangular), padded like L_; diagonal past the dense block
  Eigen::MatrixXd L_inverse_;   // L⁻¹ of the dense block (lower triangular, = J0ᵀ there), padded like L_
};

}  // namespace frugal::qp

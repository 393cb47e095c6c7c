#pragma once
// The solver's O(k³) kernel: the Cholesky factor of a symmetric positive definite matrix and the
// transpose of its inverse, computed together by 8×8 blocks. Eight doubles are one AVX-512 register,
// so a block column is one register and every block product is 64 fused multiply–adds on
// registers; at k = 48 this is several times faster than Eigen's LLT followed by a triangular
// inverse (docs/benchmarks.md), whose generic kernels spend most of their time on dispatch and
// packing at these sizes.
#include <Eigen/Core>

namespace frugal::qp {

constexpr int kCholeskyBlock = 8;
// The size a k×k matrix is padded to for cholesky_with_inverse (a multiple of the block).
constexpr int cholesky_padded(int k) { return (k + kCholeskyBlock - 1) / kCholeskyBlock * kCholeskyBlock; }

// A (k×k, k a multiple of kCholeskyBlock) holds a symmetric positive definite matrix in its lower
// triangle (the strict upper triangle is read within diagonal blocks only and must be finite).
// On return A's lower triangle holds L with A = LLᵀ (its strict upper triangle is left undefined)
// and U's upper triangle holds L⁻ᵀ. U's strictly lower blocks are not written: they keep whatever
// they held (the solver zeroes them once). Returns false, with A and U partly overwritten, when a
// pivot is not positive (A is not positive definite to working precision). Pad a smaller matrix
// with an identity block: the factor and the inverse of [M 0; 0 I] are [L 0; 0 I] and [L⁻ᵀ 0; 0 I],
// with exact zeros off the diagonal of the pad.
// With a non-empty X (of A's size), X's lower triangle also receives L⁻¹ = Uᵀ (its strictly upper
// blocks are not written, like U's strictly lower ones).
// size (default: k) is the size of M when A is [M 0; 0 I] padded to k = cholesky_padded(size): the
// kernel then does the work of M only (the last block row and column by their real rows and
// columns) and returns the same [L 0; 0 I] and [L⁻ᵀ 0; 0 I]. Of the pad it reads only A's pad rows
// in M's columns, which must be zero.
bool cholesky_with_inverse(Eigen::Ref<Eigen::MatrixXd> A, Eigen::Ref<Eigen::MatrixXd> U, Eigen::Ref<Eigen::MatrixXd> X,
                           int size = -1);

}  // namespace frugal::qp

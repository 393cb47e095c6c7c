#pragma once
// Small dense products by panels of 8-row register blocks: out.col(c) = init.col(c) + sign·A·b_c for
// a column-major A of up to 96 rows (whole 8-row blocks and a tail of fewer rows) and coefficients
// b_c read through two strides, so that B and Bᵀ serve alike. One output column is one set of
// accumulator registers, with no packing and no dispatch. At the solver's sizes Eigen's general product spends much of its
// time packing, so J = J0 − W Vᵀ (72×18 times 18×72, J0 copied in) is faster here than with Eigen
// (docs/benchmarks.md). Trapezoidal B (Householder vectors) skips its structural zeros.
#include <Eigen/Core>

namespace frugal::qp {

constexpr int kMaxPanelRows = 96;

// Which k of column c of B can be nonzero.
enum class KRange {
  All,       // 0 ≤ k < depth
  UpTo,      // k ≤ c (B upper trapezoidal: B = Vᵀ for V lower trapezoidal)
  From,      // k ≥ c (B lower trapezoidal: B = V)
};

struct PanelOperand {
  const double* data;
  Eigen::Index stride_k;  // B(k, c) = data[k·stride_k + c·stride_c]
  Eigen::Index stride_c;
};

// out(0:rows, c) = init(0:rows, c) + sign·Σ_k A(0:rows, k)·B(k, c) for c in [0, cols); init may be
// nullptr (zero) and may equal out. 1 ≤ rows ≤ kMaxPanelRows; only those rows of A, init and out
// are read or written.
void panel_product(int rows, int depth, int cols, const double* A, Eigen::Index lda, PanelOperand B, KRange range,
                   double sign, const double* init, Eigen::Index ldi, double* out, Eigen::Index ldo);

}  // namespace frugal::qp

#pragma once
// The solver's copies of the constraint matrix C (m×n): its transpose, whose column i is row i of C
// contiguous (for the normals of the dual method), and its nonzero tiles of kTile rows × 1 column,
// for C·x. A whole-body controller's C has about half of its tiles zero (friction rows touch the
// forces only, foot rows the base and one leg), so the product from the tiles reads half as much
// memory as the dense one. Also the row norms, from the same tiles.
#include <Eigen/Core>
#include <vector>

namespace frugal::qp {

class TiledRows {
 public:
  static constexpr int kTile = 8;
  using Tile = Eigen::Matrix<double, kTile, 1>;
  enum class Blocks { All, Live, Dead };  // which row blocks a product covers (see times)

  // Allocates for an m×n C (the transpose with rows padded to padded_n, a multiple of 8, so that
  // its columns start on whole 8-double blocks as the solver's J does).
  void setup(int n, int m, int padded_n);
  // Copies C (tiles and transpose) and computes the row norms; rows with a norm ≤ zero_row_tol
  // get norm 0 (the solver skips them as all-zero).
  void assign(const Eigen::Ref<const Eigen::MatrixXd>& C, double zero_row_tol);

  int rows() const { return m_; }
  int cols() const { return n_; }
  int row_blocks() const { return (m_ + kTile - 1) / kTile; }
  // out = C·x over all row blocks, or only those whose live[b] is nonzero (Live) or zero (Dead).
  void times(const double* x, double* out, Blocks which = Blocks::All, const unsigned char* live = nullptr) const;
  // out += s·(column j of C), from the transpose (strided).
  void add_column(int j, double s, double* out) const {
    const double* p = transposed_.data() + j;
    const Eigen::Index ld = transposed_.outerStride();
    for (int i = 0; i < m_; ++i) out[i] += s * p[i * ld];
  }
  // out[i] = Σ_j C(i, j)² w_j (w_j = 1 when w is nullptr), eight rows at a time.
  void row_squares(const double* w, double* out) const;
  // Row i of C, contiguous (n entries; the padding rows after them are zero).
  const double* row(int i) const { return transposed_.col(i).data(); }
  Eigen::Map<const Eigen::VectorXd> row_vector(int i) const { return {row(i), n_}; }
  Eigen::Index row_stride() const { return transposed_.outerStride(); }
  const Eigen::MatrixXd& transposed() const { return transposed_; }  // padded_n × m, rows past n zero
  // ‖row i‖₂ (0 for a row skipped as all-zero).
  const Eigen::VectorXd& row_norms() const { return row_norm_; }
  double row_norm(int i) const { return row_norm_[i]; }
  // Whether column j of C has a nonzero tile (in the last pattern: a tile that became zero since keeps
  // its column marked).
  bool column_used(int j) const { return column_used_[j] != 0; }

 private:
  void pack(const Eigen::Ref<const Eigen::MatrixXd>& C);
  void norms(double zero_row_tol);

  int n_ = 0, m_ = 0;
  Eigen::MatrixXd transposed_;  // Cᵀ (zeros kept: only the listed tiles are rewritten, see pack)
  // Tiles tile_start_[b]..tile_start_[b+1] belong to row block b, tile t is column tile_col_[t] with
  // its kTile values at kTile·t in tile_values_; the zero tiles likewise in zero_start_, zero_col_,
  // to check that the pattern still holds.
  std::vector<int> tile_start_, tile_col_, zero_start_, zero_col_;
  Eigen::VectorXd tile_values_;
  bool packed_ = false;
  std::vector<unsigned char> column_used_;
  Eigen::VectorXd row_norm_;
};

}  // namespace frugal::qp

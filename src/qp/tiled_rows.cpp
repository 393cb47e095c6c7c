#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"  // (GCC 12's false positives in Eigen's AVX-512 code)
#include "qp/tiled_rows.hpp"

#include <algorithm>
#include <cmath>

namespace frugal::qp {

void TiledRows::setup(int n, int m, int padded_n) {
  n_ = n;
  m_ = m;
  transposed_.setZero(padded_n, m);
  tile_start_.assign(row_blocks() + 1, 0);
  zero_start_.assign(row_blocks() + 1, 0);
  tile_col_.assign(static_cast<std::size_t>(row_blocks()) * n, 0);
  zero_col_.assign(static_cast<std::size_t>(row_blocks()) * n, 0);
  column_used_.assign(n, 1);
  packed_ = false;
  tile_values_.setZero(static_cast<Eigen::Index>(row_blocks()) * n * kTile);
  row_norm_.setZero(m);
}

void TiledRows::assign(const Eigen::Ref<const Eigen::MatrixXd>& C, double zero_row_tol) {
  pack(C);
  norms(zero_row_tol);
}

void TiledRows::norms(double zero_row_tol) {
  row_squares(nullptr, row_norm_.data());
  // A sum of squares beyond 2^±1000 may have overflowed (a row of 1e155 would get an infinite norm
  // and be ignored) or underflowed (a row of 1e-170 would look empty): those rows, and the empty
  // ones, get their norm again scaled by their largest entry.
  constexpr double kSquaresLow = 0x1p-1000, kSquaresHigh = 0x1p1000;
  const bool redo = m_ > 0 && !(row_norm_.minCoeff() >= kSquaresLow && row_norm_.maxCoeff() <= kSquaresHigh);
  const double* val = tile_values_.data();
  for (int i = 0; i < m_; ++i) {
    double nrm = std::sqrt(row_norm_[i]);
    if (redo && !(row_norm_[i] >= kSquaresLow && row_norm_[i] <= kSquaresHigh)) {
      const int b = i / kTile, r = i % kTile;
      double most = 0.0, sum = 0.0;
      for (int t = tile_start_[b]; t < tile_start_[b + 1]; ++t) most = std::max(most, std::abs(val[kTile * t + r]));
      if (most > 0)
        for (int t = tile_start_[b]; t < tile_start_[b + 1]; ++t) {
          const double v = val[kTile * t + r] / most;
          sum += v * v;
        }
      nrm = most * std::sqrt(sum);  // (inf only when the norm itself exceeds the double range)
    }
    row_norm_[i] = nrm > zero_row_tol ? nrm : 0.0;
  }
}

void TiledRows::row_squares(const double* w, double* out) const {
  const double* val = tile_values_.data();
  for (int b = 0; b < row_blocks(); ++b) {
    Tile sum = Tile::Zero();
    for (int t = tile_start_[b]; t < tile_start_[b + 1]; ++t) {
      const Tile sq = Eigen::Map<const Tile>(val + kTile * t).cwiseAbs2();
      sum += w ? Tile(sq * w[tile_col_[t]]) : sq;
    }
    const int r0 = kTile * b, h = std::min(kTile, m_ - r0);
    Eigen::Map<Eigen::VectorXd>(out + r0, h) = sum.head(h);
  }
}

// C's zero pattern rarely changes from one factorization to the next (a controller's structure is
// fixed), so the pattern of the last packing is reused when C's tiles outside it are still zero:
// then only the listed tiles are copied, into the packing and into Cᵀ (whose other entries stay
// zero from the last rebuild, which writes all of it: a whole strided transpose costs far more).
// Otherwise the pattern is rebuilt. (A listed tile that has become zero is harmless.) The loops
// are branch-free over the tiles: branches on an irregular pattern mispredict, and a write
// position that depends on the previous test chains them all.
void TiledRows::pack(const Eigen::Ref<const Eigen::MatrixXd>& C) {
  const int blocks = row_blocks(), full = m_ / kTile;
  const double* c = C.data();
  const Eigen::Index ld = C.outerStride();
  // Tile (b, j) as a vector; the rows past m of a last partial block read as zero. (Raw maps: the
  // same through Ref::segment with a runtime branch was several times slower.)
  auto tile = [&](int b, int j) -> Tile {
    const double* p = c + j * ld + kTile * b;
    if (b < full) return Eigen::Map<const Tile>(p);
    Tile v = Tile::Zero();
    for (int i = 0; i < m_ - kTile * b; ++i) v[i] = p[i];
    return v;
  };
  if (packed_) {
    Tile outside = Tile::Zero();
    for (int b = 0; b < blocks; ++b)
      for (int z = zero_start_[b]; z < zero_start_[b + 1]; ++z) outside = outside.cwiseMax(tile(b, zero_col_[z]).cwiseAbs());
    if (outside.maxCoeff() == 0.0) {
      // Cᵀ too, from the listed tiles only: its other entries are zeros written at the last rebuild.
      double* val = tile_values_.data();
      double* ct = transposed_.data();
      const Eigen::Index n = transposed_.outerStride();
      for (int b = 0; b < full; ++b)
        for (int t = tile_start_[b]; t < tile_start_[b + 1]; ++t) {
          const int j = tile_col_[t];
          const Tile v = Eigen::Map<const Tile>(c + j * ld + kTile * b);
          Eigen::Map<Tile>(val + kTile * t) = v;
          for (int r = 0; r < kTile; ++r) ct[j + (kTile * b + r) * n] = v[r];
        }
      for (int b = full; b < blocks; ++b)
        for (int t = tile_start_[b]; t < tile_start_[b + 1]; ++t) {
          const int j = tile_col_[t];
          const Tile v = tile(b, j);
          Eigen::Map<Tile>(val + kTile * t) = v;
          for (int r = 0; r < m_ - kTile * b; ++r) ct[j + (kTile * b + r) * n] = v[r];
        }
      return;
    }
  }
  int t = 0, z = 0;
  for (int b = 0; b < blocks; ++b) {
    tile_start_[b] = t;
    zero_start_[b] = z;
    for (int j = 0; j < n_; ++j) {
      const Tile v = tile(b, j);
      const bool nonzero = v.cwiseAbs().maxCoeff() > 0.0;
      tile_values_.segment<kTile>(kTile * t) = v;  // kept when nonzero, else overwritten by the next
      tile_col_[t] = j;
      zero_col_[z] = j;
      t += nonzero;
      z += !nonzero;
    }
  }
  tile_start_[blocks] = t;
  zero_start_[blocks] = z;
  packed_ = true;
  std::fill(column_used_.begin(), column_used_.end(), 0);
  for (int k = 0; k < t; ++k) column_used_[tile_col_[k]] = 1;
  transposed_.topRows(n_) = C.transpose();
}

// Four accumulators per block of rows break the FMA dependency chain.
void TiledRows::times(const double* x, double* out, Blocks which, const unsigned char* live) const {
  const double* val = tile_values_.data();
  const int* col = tile_col_.data();
  for (int b = 0; b < row_blocks(); ++b) {
    if (which != Blocks::All && (live[b] != 0) != (which == Blocks::Live)) continue;
    Tile a0 = Tile::Zero(), a1 = Tile::Zero(), a2 = Tile::Zero(), a3 = Tile::Zero();
    int t = tile_start_[b];
    const int end = tile_start_[b + 1];
    for (; t + 4 <= end; t += 4) {
      a0 += Eigen::Map<const Tile>(val + kTile * t) * x[col[t]];
      a1 += Eigen::Map<const Tile>(val + kTile * (t + 1)) * x[col[t + 1]];
      a2 += Eigen::Map<const Tile>(val + kTile * (t + 2)) * x[col[t + 2]];
      a3 += Eigen::Map<const Tile>(val + kTile * (t + 3)) * x[col[t + 3]];
    }
    for (; t < end; ++t) a0 += Eigen::Map<const Tile>(val + kTile * t) * x[col[t]];
    const Tile sum = (a0 + a1) + (a2 + a3);
    const int r0 = kTile * b, h = std::min(kTile, m_ - r0);
    if (h == kTile) Eigen::Map<Tile>(out + r0) = sum;
    else Eigen::Map<Eigen::VectorXd>(out + r0, h) = sum.head(h);
  }
}

}  // namespace frugal::qp

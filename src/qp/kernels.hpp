#pragma once
// The solver's vector kernels on raw column-major storage: fixed-size 8-double chunks (one AVX-512
// register) instead of Eigen's dynamic segments, whose set-up cost dominates at the solver's lengths
// (tens of entries). Inline: they sit inside the dual loop's innermost work.
#include <Eigen/Core>

namespace frugal::qp::kernels {

using Chunk = Eigen::Matrix<double, 8, 1>;

// Σᵢ a[i]b[i] over rows [r0, n), by whole 8-row chunks from r0 rounded down to a multiple of 8:
// a must be zero in the rows between (a Householder vector is zero above its row).
inline double dot_tail(const double* a, const double* b, int r0, int n) {
  int i = r0 & ~7;
  Chunk acc = Chunk::Zero();
  for (; i + 8 <= n; i += 8) acc += Eigen::Map<const Chunk>(a + i).cwiseProduct(Eigen::Map<const Chunk>(b + i));
  double sum = acc.sum();
  for (; i < n; ++i) sum += a[i] * b[i];
  return sum;
}

// b += s·a over rows [r0, n), chunked as dot_tail (a zero in the rows between).
inline void axpy_tail(double s, const double* a, double* b, int r0, int n) {
  int i = r0 & ~7;
  for (; i + 8 <= n; i += 8) Eigen::Map<Chunk>(b + i) += s * Eigen::Map<const Chunk>(a + i);
  for (; i < n; ++i) b[i] += s * a[i];
}

// b += s·a over rows [0, rows), by whole chunks up to rows rounded up (at most n): a must be zero
// in the rows between.
inline void axpy_head(double s, const double* a, double* b, int rows, int n) {
  const int end = std::min((rows + 7) & ~7, n);
  int i = 0;
  for (; i + 8 <= end; i += 8) Eigen::Map<Chunk>(b + i) += s * Eigen::Map<const Chunk>(a + i);
  for (; i < end; ++i) b[i] += s * a[i];
}

// out[j] = vᵀ(column first + j of the matrix at base, leading dimension ld) over rows [r0, n) for
// j < count, v zero in the rows between r0 rounded down and r0 as for dot_tail. Four columns at a
// time: one dot product alone is a chain of dependent FMAs, four interleave.
inline void dots_tail(const double* v, const double* base, Eigen::Index ld, int first, int count, int r0, int n,
                      double* out) {
  const int i0 = r0 & ~7, n8 = i0 + (n - i0) / 8 * 8;
  int j = 0;
  for (; j + 4 <= count; j += 4) {
    const double* a = base + (first + j) * ld;
    const double* b = a + ld;
    const double* c = b + ld;
    const double* d = c + ld;
    Chunk sa = Chunk::Zero(), sb = Chunk::Zero(), sc = Chunk::Zero(), sd = Chunk::Zero();
    for (int i = i0; i < n8; i += 8) {
      const Chunk vi = Eigen::Map<const Chunk>(v + i);
      sa += vi.cwiseProduct(Eigen::Map<const Chunk>(a + i));
      sb += vi.cwiseProduct(Eigen::Map<const Chunk>(b + i));
      sc += vi.cwiseProduct(Eigen::Map<const Chunk>(c + i));
      sd += vi.cwiseProduct(Eigen::Map<const Chunk>(d + i));
    }
    double ra = sa.sum(), rb = sb.sum(), rc = sc.sum(), rd = sd.sum();
    for (int i = n8; i < n; ++i) ra += v[i] * a[i], rb += v[i] * b[i], rc += v[i] * c[i], rd += v[i] * d[i];
    out[j] = ra, out[j + 1] = rb, out[j + 2] = rc, out[j + 3] = rd;
  }
  for (; j < count; ++j) out[j] = dot_tail(v, base + (first + j) * ld, r0, n);
}

// out[0, q) = U·v for the leading q×q block of U, upper triangular with exact zeros below its
// diagonal: by 8-row chunks, each summing only the columns from its first row on (half the flops of
// the dense product, none of the set-up cost of Eigen's), with two accumulators to halve the chain
// of dependent adds. Whole chunks are written: out's entries from q to the end of the chunk that
// holds q − 1 (when that chunk fits in U's rows) get 0.
inline void upper_times(const Eigen::MatrixXd& U, int q, const double* v, double* out) {
  const int n = static_cast<int>(U.rows());
  const Eigen::Index ld = U.outerStride();
  const double* u = U.data();
  int i0 = 0;
  for (; i0 < q && i0 + 8 <= n; i0 += 8) {
    Chunk a0 = Chunk::Zero(), a1 = Chunk::Zero();
    int j = i0;
    for (; j + 2 <= q; j += 2) {
      a0 += v[j] * Eigen::Map<const Chunk>(u + j * ld + i0);
      a1 += v[j + 1] * Eigen::Map<const Chunk>(u + (j + 1) * ld + i0);
    }
    if (j < q) a0 += v[j] * Eigen::Map<const Chunk>(u + j * ld + i0);
    Eigen::Map<Chunk>(out + i0) = a0 + a1;
  }
  for (int i = i0; i < q; ++i) {  // rows past the last whole chunk
    double sum = 0.0;
    for (int j = i; j < q; ++j) sum += u[j * ld + i] * v[j];
    out[i] = sum;
  }
}

// Whether every entry is finite: x − x is 0 for a finite x and NaN for ±∞ or NaN, and NaN survives
// the sums. Four independent sums, so that loads rather than the latency of dependent adds bound it.
inline bool all_finite(const double* p, Eigen::Index len) {
  Chunk s0 = Chunk::Zero(), s1 = Chunk::Zero(), s2 = Chunk::Zero(), s3 = Chunk::Zero();
  Eigen::Index i = 0;
  for (; i + 32 <= len; i += 32) {
    const Chunk c0 = Eigen::Map<const Chunk>(p + i), c1 = Eigen::Map<const Chunk>(p + i + 8);
    const Chunk c2 = Eigen::Map<const Chunk>(p + i + 16), c3 = Eigen::Map<const Chunk>(p + i + 24);
    s0 += c0 - c0, s1 += c1 - c1, s2 += c2 - c2, s3 += c3 - c3;
  }
  for (; i + 8 <= len; i += 8) {
    const Chunk c0 = Eigen::Map<const Chunk>(p + i);
    s1 += c0 - c0;
  }
  double tail = 0.0;
  for (; i < len; ++i) tail += p[i] - p[i];
  return ((s0 + s1) + (s2 + s3)).sum() + tail == 0.0;
}
// A matrix without gaps between its columns is scanned as one array.
inline bool all_finite(const Eigen::Ref<const Eigen::MatrixXd>& M) {
  if (M.outerStride() == M.rows()) return all_finite(M.data(), M.size());
  for (Eigen::Index j = 0; j < M.cols(); ++j)
    if (!all_finite(M.col(j).data(), M.rows())) return false;
  return true;
}

}  // namespace frugal::qp::kernels

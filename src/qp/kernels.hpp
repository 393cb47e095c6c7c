#pragma once
// The solver's vector kernels on raw column-major storage: fixed-size 8-double chunks (one AVX-512
// register) instead of Eigen's dynamic segments, whose set-up cost dominates at the solver's lengths
// (tens of entries). Inline: they sit inside the dual loop's innermost work. The matrix operand of
// dots_tail and combine may be stored in float (Settings::factor_precision): its chunks are
// converted to double on load and every sum is accumulated in double.
#include <Eigen/Core>

namespace frugal::qp::kernels {

using Chunk = Eigen::Matrix<double, 8, 1>;
using FloatChunk = Eigen::Matrix<float, 8, 1>;

// 8 entries from p as doubles (a float chunk converted on load), and back (rounded to float).
inline Chunk load(const double* p) { return Eigen::Map<const Chunk>(p); }
inline Chunk load(const float* p) { return Eigen::Map<const FloatChunk>(p).cast<double>(); }
inline void store(double* p, const Chunk& c) { Eigen::Map<Chunk>{p} = c; }
inline void store(float* p, const Chunk& c) { Eigen::Map<FloatChunk>{p} = c.cast<float>(); }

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
template <class T>
inline void dots_tail(const double* v, const T* base, Eigen::Index ld, int first, int count, int r0, int n,
                      double* out) {
  const int i0 = r0 & ~7, n8 = i0 + (n - i0) / 8 * 8;
  int j = 0;
  for (; j + 4 <= count; j += 4) {
    const T* a = base + (first + j) * ld;
    const T* b = a + ld;
    const T* c = b + ld;
    const T* d = c + ld;
    Chunk sa = Chunk::Zero(), sb = Chunk::Zero(), sc = Chunk::Zero(), sd = Chunk::Zero();
    for (int i = i0; i < n8; i += 8) {
      const Chunk vi = Eigen::Map<const Chunk>(v + i);
      sa += vi.cwiseProduct(load(a + i));
      sb += vi.cwiseProduct(load(b + i));
      sc += vi.cwiseProduct(load(c + i));
      sd += vi.cwiseProduct(load(d + i));
    }
    double ra = sa.sum(), rb = sb.sum(), rc = sc.sum(), rd = sd.sum();
    for (int i = n8; i < n; ++i) {
      const double vi = v[i];
      ra += vi * double(a[i]), rb += vi * double(b[i]), rc += vi * double(c[i]), rd += vi * double(d[i]);
    }
    out[j] = ra, out[j + 1] = rb, out[j + 2] = rc, out[j + 3] = rd;
  }
  for (; j < count; ++j) {
    const T* a = base + (first + j) * ld;
    Chunk acc = Chunk::Zero();
    for (int i = i0; i < n8; i += 8) acc += Eigen::Map<const Chunk>(v + i).cwiseProduct(load(a + i));
    double sum = acc.sum();
    for (int i = n8; i < n; ++i) sum += v[i] * double(a[i]);
    out[j] = sum;
  }
}

// out[0, rows) = Σ_{j<cols} v[j]·(column j of the matrix at base, leading dimension ld): by 8-row
// chunks with two accumulators, then the rows past the last whole chunk one by one.
template <class T>
inline void combine(const T* base, Eigen::Index ld, int rows, int cols, const double* v, double* out) {
  int i0 = 0;
  for (; i0 + 8 <= rows; i0 += 8) {
    Chunk a0 = Chunk::Zero(), a1 = Chunk::Zero();
    int j = 0;
    for (; j + 2 <= cols; j += 2) {
      a0 += v[j] * load(base + j * ld + i0);
      a1 += v[j + 1] * load(base + (j + 1) * ld + i0);
    }
    if (j < cols) a0 += v[j] * load(base + j * ld + i0);
    Eigen::Map<Chunk>(out + i0) = a0 + a1;
  }
  for (int i = i0; i < rows; ++i) {
    double sum = 0.0;
    for (int j = 0; j < cols; ++j) sum += double(base[j * ld + i]) * v[j];
    out[i] = sum;
  }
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

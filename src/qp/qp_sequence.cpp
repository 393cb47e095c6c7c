#include "qp/qp_sequence.hpp"

#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <string_view>
#include <utility>

namespace frugal::qp {

static_assert(std::endian::native == std::endian::little, "the .qps format is little-endian");

namespace {

constexpr char kMagic[8] = {'F', 'R', 'Q', 'P', 'S', 'E', 'Q', '1'};
using Pattern = std::vector<std::pair<std::uint16_t, std::uint16_t>>;

template <class T>
void put(std::string& out, T x) {
  char b[sizeof(T)];
  std::memcpy(b, &x, sizeof(T));
  out.append(b, sizeof(T));
}

void put_vector(std::string& out, const Eigen::VectorXd& v) {
  for (Eigen::Index i = 0; i < v.size(); ++i) put(out, v[i]);
}

// The nonzeros of G's upper triangle (upper) or of all of C, row-major.
Pattern pattern_of(const Eigen::MatrixXd& M, bool upper) {
  Pattern p;
  for (Eigen::Index i = 0; i < M.rows(); ++i)
    for (Eigen::Index j = upper ? i : 0; j < M.cols(); ++j)
      if (M(i, j) != 0) p.emplace_back(static_cast<std::uint16_t>(i), static_cast<std::uint16_t>(j));
  return p;
}

void put_matrix(std::string& out, const Eigen::MatrixXd& M, const Pattern& p, bool new_pattern) {
  if (new_pattern) {
    put(out, static_cast<std::uint32_t>(p.size()));
    for (const auto& [i, j] : p) {
      put(out, i);
      put(out, j);
    }
  }
  for (const auto& [i, j] : p) put(out, M(i, j));
}

class Reader {
 public:
  Reader(std::string_view bytes, std::string file) : b_(bytes), file_(std::move(file)) {}
  template <class T>
  T get() {
    if (b_.size() - pos_ < sizeof(T)) fail("truncated");
    T x;
    std::memcpy(&x, b_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return x;
  }
  double number(bool inf_allowed, const char* what) {
    const double x = get<double>();
    if (std::isnan(x) || (!inf_allowed && !std::isfinite(x))) fail(std::string("non-finite value in ") + what);
    return x;
  }
  void vector(Eigen::VectorXd& v, Eigen::Index n, bool inf_allowed, const char* what) {
    v.resize(n);
    for (Eigen::Index i = 0; i < n; ++i) v[i] = number(inf_allowed, what);
  }
  [[noreturn]] void fail(const std::string& what) const {
    throw ParseError(problem_ < 0 ? file_ + ": " + what : file_ + ": problem " + std::to_string(problem_) + ": " + what);
  }
  bool done() const { return pos_ == b_.size(); }
  int problem_ = -1;

 private:
  std::string_view b_;
  std::string file_;
  std::size_t pos_ = 0;
};

void read_matrix(Reader& r, Eigen::MatrixXd& M, int rows, int cols, bool upper, bool same, Pattern& p,
                 const char* what) {
  if (!same) {
    const std::uint32_t nnz = r.get<std::uint32_t>();
    if (static_cast<double>(nnz) > static_cast<double>(rows) * cols) r.fail(std::string("too many entries in ") + what);
    p.resize(nnz);
    for (auto& [i, j] : p) {
      i = r.get<std::uint16_t>();
      j = r.get<std::uint16_t>();
      if (i >= rows || j >= cols || (upper && j < i)) r.fail(std::string("index out of range in ") + what);
    }
  }
  M.setZero(rows, cols);
  for (const auto& [i, j] : p) {
    M(i, j) = r.number(false, what);
    if (upper) M(j, i) = M(i, j);
  }
}

}  // namespace

void write_qp_sequence(const std::string& path, const std::vector<Problem>& problems) {
  if (problems.empty()) throw std::invalid_argument("write_qp_sequence: no problem");
  const int n = problems.front().n(), m = problems.front().m();
  if (n < 1 || n > 65535 || m > 65535) throw std::invalid_argument("write_qp_sequence: n, m must be in 1..65535");
  std::string out(kMagic, sizeof kMagic);
  put(out, static_cast<std::int32_t>(n));
  put(out, static_cast<std::int32_t>(m));
  put(out, static_cast<std::int32_t>(problems.size()));
  Pattern last_g, last_c;
  for (std::size_t k = 0; k < problems.size(); ++k) {
    const Problem& p = problems[k];
    const std::string who = "write_qp_sequence: problem " + std::to_string(k) + " (" + p.name + ")";
    if (p.n() != n || p.m() != m || p.G.rows() != n || p.G.cols() != n || p.C.rows() != m || p.C.cols() != n ||
        p.u.size() != m || p.xl.size() != n || p.xu.size() != n)
      throw std::invalid_argument(who + ": sizes differ from the first problem's");
    if (!p.G.allFinite() || !p.C.allFinite() || !p.a.allFinite() || !std::isfinite(p.c0))
      throw std::invalid_argument(who + ": G, C, a and c0 must be finite");
    if (p.l.hasNaN() || p.u.hasNaN() || p.xl.hasNaN() || p.xu.hasNaN())
      throw std::invalid_argument(who + ": NaN in a bound");
    if (p.G != p.G.transpose()) throw std::invalid_argument(who + ": G is not symmetric");
    const Pattern g = pattern_of(p.G, true), c = pattern_of(p.C, false);
    const bool same_g = k > 0 && g == last_g, same_c = k > 0 && c == last_c;
    put(out, static_cast<std::uint8_t>((same_g ? 1 : 0) | (same_c ? 2 : 0)));
    put_matrix(out, p.G, g, !same_g);
    put_matrix(out, p.C, c, !same_c);
    for (const Eigen::VectorXd* v : {&p.a, &p.l, &p.u, &p.xl, &p.xu}) put_vector(out, *v);
    put(out, p.c0);
    last_g = g;
    last_c = c;
  }
  write_file_atomic(path, out);
}

std::vector<Problem> read_qp_sequence(const std::string& path) {
  const std::string bytes = read_text_file(path);
  Reader r(bytes, path);
  char magic[8];
  for (char& ch : magic) ch = r.get<char>();
  if (std::memcmp(magic, kMagic, sizeof kMagic) != 0) r.fail("not a .qps file (expected the magic FRQPSEQ1)");
  const int n = r.get<std::int32_t>(), m = r.get<std::int32_t>(), count = r.get<std::int32_t>();
  if (n < 1 || n > kQpMaxDim || m < 0 || m > kQpMaxDim || count < 1)
    r.fail("expected n in 1.." + std::to_string(kQpMaxDim) + ", m in 0.." + std::to_string(kQpMaxDim) +
           " and at least one problem, found n = " + std::to_string(n) + ", m = " + std::to_string(m) +
           ", count = " + std::to_string(count));
  if (8.0 * (static_cast<double>(n) * n + static_cast<double>(m) * n) > static_cast<double>(kQpMaxDenseBytes))
    r.fail("dense G and C beyond the reader's limit");
  // Each problem holds at least its flags and its vectors: a count beyond that is a corrupt header.
  if (static_cast<double>(count) * (1 + 8.0 * (3.0 * n + 2.0 * m + 1)) > static_cast<double>(bytes.size()))
    r.fail("truncated (the header's count needs more bytes than the file has)");
  std::vector<Problem> out(static_cast<std::size_t>(count));
  Pattern g, c;
  for (int k = 0; k < count; ++k) {
    r.problem_ = k;
    Problem& p = out[static_cast<std::size_t>(k)];
    char name[16];
    std::snprintf(name, sizeof name, "%06d", k);
    p.name = name;
    const std::uint8_t flags = r.get<std::uint8_t>();
    if (flags > 3) r.fail("unknown flags");
    if (k == 0 && flags != 0) r.fail("a pattern reused before one was given");
    read_matrix(r, p.G, n, n, true, flags & 1, g, "G");
    read_matrix(r, p.C, m, n, false, flags & 2, c, "C");
    r.vector(p.a, n, false, "a");
    r.vector(p.l, m, true, "l");
    r.vector(p.u, m, true, "u");
    r.vector(p.xl, n, true, "xl");
    r.vector(p.xu, n, true, "xu");
    p.c0 = r.number(false, "c0");
  }
  r.problem_ = -1;
  if (!r.done()) r.fail("trailing bytes after the last problem");
  return out;
}

}  // namespace frugal::qp

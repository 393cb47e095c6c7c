// Reader and writer of the `.qp` text format (see qp_file.hpp).
//
// The reader slurps the whole file and walks it with a hand-written tokenizer (std::from_chars for
// numbers: locale-independent, exact, and it accepts "inf"/"-inf"), so the 24k-line PRIMAL3 parses
// in a few milliseconds. It enforces the layout of the format — one record per line, sections in
// order, counts that agree with the header, indices in range, triplets unique and row-major, G
// exactly symmetric, no NaN, ±inf only in bounds — and reports the first violation as
// "FILE:LINE: expected <what>, found '<token>'".
#include "qp/qp_file.hpp"

#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <limits>
#include <stdexcept>
#include <string_view>
#include <system_error>
#include <vector>

namespace frugal::qp {
namespace {

std::string read_whole_file(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) throw std::runtime_error("cannot open '" + path + "': " + std::strerror(errno));
  std::string buf;
  char chunk[1 << 16];
  std::size_t got;
  while ((got = std::fread(chunk, 1, sizeof chunk, f)) > 0) buf.append(chunk, got);
  const bool failed = std::ferror(f) != 0;
  std::fclose(f);
  if (failed) throw std::runtime_error("cannot read '" + path + "'");
  return buf;
}

struct Token {
  std::string_view text;  // empty at end of file
  int line = 0;           // 1-based line of the token (of the last line at end of file)
  bool eof() const { return text.empty(); }
};

// Whitespace tokenizer that knows line numbers and the "one record per line" layout.
class Reader {
 public:
  Reader(std::string file, std::string_view buf) : file_(std::move(file)), buf_(buf) {
    // End of file is reported on the last line that exists.
    for (char c : buf_) eof_line_ += c == '\n';
    if (!buf_.empty() && buf_.back() != '\n') ++eof_line_;
    if (eof_line_ == 0) eof_line_ = 1;
    skip_header_comments();
  }

  [[noreturn]] void fail(int line, std::string_view expected, const Token& found) const {
    if (found.eof()) fail_found(line, expected, "end of file");
    constexpr std::size_t kMaxShown = 40;  // a garbage line should not flood the message
    std::string shown(found.text.substr(0, kMaxShown));
    if (found.text.size() > kMaxShown) shown += "...";
    fail_found(line, expected, "'" + shown + "'");
  }
  [[noreturn]] void fail_found(int line, std::string_view expected, const std::string& found) const {
    throw ParseError(file_ + ":" + std::to_string(line) + ": expected " + std::string(expected) + ", found " + found);
  }
  [[noreturn]] void fail(std::string_view expected, const Token& found) const { fail(found.line, expected, found); }

  // Next token, which must start a new record (be on a later line than the previous token).
  Token record_start(std::string_view what) {
    Token t = next();
    if (!t.eof() && t.line == prev_line_ && prev_line_ != 0) fail("end of line before " + std::string(what), t);
    prev_line_ = t.line;
    return t;
  }
  // Next token, which must continue the current record on the same line.
  Token same_line(std::string_view what) {
    const int record_line = prev_line_;
    Token t = next();
    if (t.eof() || t.line != record_line) {
      // The record was cut short: blame its own line, and say so.
      fail_found(record_line, what, t.eof() ? "end of file" : "end of line");
    }
    prev_line_ = t.line;
    return t;
  }

  void keyword(std::string_view kw) {
    Token t = record_start("keyword '" + std::string(kw) + "'");
    if (t.text != kw) fail("keyword '" + std::string(kw) + "'", t);
  }
  // "<kw> <count>" with the count fixed by the header.
  void keyword_count(std::string_view kw, long expected) {
    keyword(kw);
    Token t = same_line("count " + std::to_string(expected) + " after '" + std::string(kw) + "'");
    long v;
    if (!to_long(t.text, v) || v != expected)
      fail("count " + std::to_string(expected) + " after '" + std::string(kw) + "'", t);
  }
  // "<kw> <count>" with 0 <= count <= max_count; returns the count.
  long keyword_free_count(std::string_view kw, long max_count) {
    keyword(kw);
    Token t = same_line("entry count after '" + std::string(kw) + "'");
    long v;
    if (!to_long(t.text, v) || v < 0 || v > max_count)
      fail("entry count 0.." + std::to_string(max_count) + " after '" + std::string(kw) + "'", t);
    return v;
  }

  long index(const Token& t, long limit, std::string_view what) const {
    long v;
    if (!to_long(t.text, v) || v < 0 || v >= limit)
      fail(std::string(what) + " in 0.." + std::to_string(limit - 1), t);
    return v;
  }
  // A finite number (G, a, C, c0) or one that may be infinite with the given sign (bounds).
  enum class Inf { None, Minus, Plus };
  double number(const Token& t, std::string_view what, Inf allowed) const {
    double v;
    if (!to_double(t.text, v) || std::isnan(v)) fail(std::string(what), t);
    if (std::isinf(v)) {
      const bool ok = (allowed == Inf::Minus && v < 0) || (allowed == Inf::Plus && v > 0);
      if (!ok) {
        const char* which = allowed == Inf::None ? "finite " : allowed == Inf::Minus ? "finite or -inf " : "finite or inf ";
        fail(std::string(which) + std::string(what), t);
      }
    }
    return v;
  }

  Token next_any() { return next(); }

 private:
  static bool to_long(std::string_view s, long& v) {
    const char* b = s.data();
    const char* e = b + s.size();
    auto [p, ec] = std::from_chars(b, e, v);
    return ec == std::errc() && p == e;
  }
  static bool to_double(std::string_view s, double& v) {
    const char* b = s.data();
    const char* e = b + s.size();
    if (b != e && *b == '+') ++b;  // from_chars rejects a leading '+'; strtod (the documented reader) accepts it
    if (b == e || *b == '+') return false;
    auto [p, ec] = std::from_chars(b, e, v);
    return ec == std::errc() && p == e;
  }
  static bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\f' || c == '\v'; }

  void skip_header_comments() {
    // Comment lines are allowed only at the top; blank lines between them are tolerated.
    for (;;) {
      std::size_t p = pos_;
      while (p < buf_.size() && (buf_[p] == ' ' || buf_[p] == '\t' || buf_[p] == '\r')) ++p;
      if (p < buf_.size() && buf_[p] == '\n') {
        pos_ = p + 1;
        ++line_;
        continue;
      }
      if (p >= buf_.size() || buf_[p] != '#') return;
      while (p < buf_.size() && buf_[p] != '\n') ++p;
      pos_ = p;
    }
  }

  Token next() {
    while (pos_ < buf_.size() && is_space(buf_[pos_])) {
      if (buf_[pos_] == '\n') ++line_;
      ++pos_;
    }
    if (pos_ == buf_.size()) return Token{{}, eof_line_};
    const std::size_t start = pos_;
    while (pos_ < buf_.size() && !is_space(buf_[pos_])) ++pos_;
    return Token{buf_.substr(start, pos_ - start), line_};
  }

  std::string file_;
  std::string_view buf_;
  std::size_t pos_ = 0;
  int line_ = 1;
  int prev_line_ = 0;
  int eof_line_ = 0;
};

// Appends the shortest decimal that round-trips v; integral values get ".0" as in the test set
// (Python repr), so that a written file looks like the Maros–Meszaros ones.
void append_number(std::string& out, double v) {
  char buf[64];
  auto [p, ec] = std::to_chars(buf, buf + sizeof buf, v);
  (void)ec;  // 64 characters always suffice for a double
  std::string_view s(buf, static_cast<std::size_t>(p - buf));
  out += s;
  if (std::isfinite(v) && s.find_first_of(".eE") == std::string_view::npos) out += ".0";
}

void check_vector(const Eigen::VectorXd& v, Eigen::Index size, const char* name, bool allow_minus_inf,
                  bool allow_plus_inf) {
  if (v.size() != size)
    throw std::invalid_argument(std::string("write_qp_file: ") + name + " has size " + std::to_string(v.size()) +
                                ", expected " + std::to_string(size));
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    const double x = v[i];
    if (std::isnan(x) || (std::isinf(x) && !((x < 0 && allow_minus_inf) || (x > 0 && allow_plus_inf))))
      throw std::invalid_argument(std::string("write_qp_file: ") + name + "[" + std::to_string(i) + "] = " +
                                  std::to_string(x) + " is not allowed");
  }
}

}  // namespace

Problem read_qp_file(const std::string& path) { return parse_qp(read_whole_file(path), path); }

Problem parse_qp(std::string_view buf, const std::string& path) {
  Reader r(path, buf);
  Problem p;
  p.name = std::filesystem::path(path).stem().string();

  // Header "<n> <m>". Dimensions are capped so that a corrupt header cannot ask for terabytes.
  constexpr long kMaxDim = 10000;  // the matrices are dense: 10000² doubles are already 800 MB
  Token tn = r.record_start("dimensions 'n m'");
  const long n = r.index(tn, kMaxDim + 1, "number of variables n");
  if (n == 0) r.fail("number of variables n >= 1", tn);
  Token tm = r.same_line("number of rows m");
  const long m = r.index(tm, kMaxDim + 1, "number of rows m");

  // G: triplets, unique and row-major, then checked for exact symmetry.
  const long nnz_g = r.keyword_free_count("G", n * n);
  p.G.setZero(n, n);
  struct Entry {
    int i, j, line;
    std::string_view value_text;
  };
  std::vector<Entry> off_diagonal;
  off_diagonal.reserve(static_cast<std::size_t>(nnz_g));
  long prev_key = -1;
  for (long k = 0; k < nnz_g; ++k) {
    Token ti = r.record_start("G entry 'i j value'");
    const long i = r.index(ti, n, "row index of G");
    const long j = r.index(r.same_line("column index of G"), n, "column index of G");
    Token tv = r.same_line("value of G(" + std::to_string(i) + "," + std::to_string(j) + ")");
    const double v = r.number(tv, "number", Reader::Inf::None);
    const long key = i * n + j;
    if (key <= prev_key)
      r.fail("G entries unique and in row-major order (after the previous entry)", ti);
    prev_key = key;
    p.G(i, j) = v;
    if (i != j) off_diagonal.push_back({int(i), int(j), ti.line, tv.text});
  }
  auto read_values = [&](std::string_view kw, long size, Eigen::VectorXd& v, Reader::Inf inf) {
    v.resize(size);
    const std::string what = "value of " + std::string(kw);
    for (long k = 0; k < size; ++k) v[k] = r.number(r.record_start(what), "number (" + what + ")", inf);
  };
  auto read_vector = [&](std::string_view kw, long size, Eigen::VectorXd& v, Reader::Inf inf) {
    r.keyword_count(kw, size);
    read_values(kw, size, v, inf);
  };

  // The symmetry check waits for the 'a' record: a wrong G count is then reported as such.
  r.keyword_count("a", n);
  for (const Entry& e : off_diagonal) {
    if (p.G(e.i, e.j) != p.G(e.j, e.i)) {
      char mirror[64];
      auto [q, ec] = std::to_chars(mirror, mirror + sizeof mirror, p.G(e.j, e.i));
      (void)ec;
      r.fail(e.line,
             "G(" + std::to_string(e.i) + "," + std::to_string(e.j) + ") equal to G(" + std::to_string(e.j) + "," +
                 std::to_string(e.i) + ") = " + std::string(mirror, q) + " (G is stored in full and symmetric)",
             Token{e.value_text, e.line});
    }
  }

  read_values("a", n, p.a, Reader::Inf::None);

  const long nnz_c = r.keyword_free_count("C", m * n);
  p.C.setZero(m, n);
  prev_key = -1;
  for (long k = 0; k < nnz_c; ++k) {
    Token ti = r.record_start("C entry 'i j value'");
    const long i = r.index(ti, m, "row index of C");
    const long j = r.index(r.same_line("column index of C"), n, "column index of C");
    Token tv = r.same_line("value of C(" + std::to_string(i) + "," + std::to_string(j) + ")");
    const double v = r.number(tv, "number", Reader::Inf::None);
    const long key = i * n + j;
    if (key <= prev_key) r.fail("C entries unique and in row-major order (after the previous entry)", ti);
    prev_key = key;
    p.C(i, j) = v;
  }

  read_vector("l", m, p.l, Reader::Inf::Minus);
  read_vector("u", m, p.u, Reader::Inf::Plus);
  read_vector("lb", n, p.xl, Reader::Inf::Minus);
  read_vector("ub", n, p.xu, Reader::Inf::Plus);

  r.keyword("c0");
  p.c0 = r.number(r.same_line("value of c0"), "finite number (value of c0)", Reader::Inf::None);
  r.keyword("end");
  Token trailing = r.next_any();
  if (!trailing.eof()) r.fail("end of file after 'end'", trailing);
  return p;
}

void write_qp_file(const std::string& path, const Problem& p, const std::string& comment) {
  const Eigen::Index n = p.a.size();
  const Eigen::Index m = p.l.size();
  if (n < 1) throw std::invalid_argument("write_qp_file: the problem has no variables");
  if (p.G.rows() != n || p.G.cols() != n)
    throw std::invalid_argument("write_qp_file: G is " + std::to_string(p.G.rows()) + "x" +
                                std::to_string(p.G.cols()) + ", expected " + std::to_string(n) + "x" +
                                std::to_string(n));
  if (p.C.rows() != m || p.C.cols() != n)
    throw std::invalid_argument("write_qp_file: C is " + std::to_string(p.C.rows()) + "x" +
                                std::to_string(p.C.cols()) + ", expected " + std::to_string(m) + "x" +
                                std::to_string(n));
  if (!p.G.allFinite() || !p.C.allFinite() || !p.a.allFinite() || !std::isfinite(p.c0))
    throw std::invalid_argument("write_qp_file: G, C, a and c0 must be finite");
  if (p.G != p.G.transpose()) throw std::invalid_argument("write_qp_file: G is not exactly symmetric");
  check_vector(p.u, m, "u", false, true);
  check_vector(p.xl, n, "xl", true, false);
  check_vector(p.xu, n, "xu", false, true);
  check_vector(p.l, m, "l", true, false);

  std::string out;
  const auto nnz_g = (p.G.array() != 0.0).count(), nnz_c = (p.C.array() != 0.0).count();
  out.reserve(static_cast<std::size_t>(40 * (nnz_g + nnz_c) + 25 * (2 * n + 2 * m)) + comment.size() + 256);
  if (!comment.empty()) {
    std::size_t start = 0;
    while (start <= comment.size()) {
      std::size_t end = comment.find('\n', start);
      if (end == std::string::npos) end = comment.size();
      out += "# ";
      out.append(comment, start, end - start);
      out += '\n';
      start = end + 1;
    }
  }
  out += std::to_string(n) + " " + std::to_string(m) + "\n";

  auto write_triplets = [&](const char* kw, const Eigen::MatrixXd& M) {
    long nnz = 0;
    for (Eigen::Index i = 0; i < M.rows(); ++i)
      for (Eigen::Index j = 0; j < M.cols(); ++j) nnz += M(i, j) != 0.0;
    out += kw;
    out += ' ';
    out += std::to_string(nnz);
    out += '\n';
    for (Eigen::Index i = 0; i < M.rows(); ++i)
      for (Eigen::Index j = 0; j < M.cols(); ++j) {
        if (M(i, j) == 0.0) continue;  // -0.0 too: it reads back as the zero the matrix starts from
        out += std::to_string(i);
        out += ' ';
        out += std::to_string(j);
        out += ' ';
        append_number(out, M(i, j));
        out += '\n';
      }
  };
  auto write_vector = [&](const char* kw, const Eigen::VectorXd& v) {
    out += kw;
    out += ' ';
    out += std::to_string(v.size());
    out += '\n';
    for (Eigen::Index k = 0; k < v.size(); ++k) {
      append_number(out, v[k]);
      out += '\n';
    }
  };
  write_triplets("G", p.G);
  write_vector("a", p.a);
  write_triplets("C", p.C);
  write_vector("l", p.l);
  write_vector("u", p.u);
  write_vector("lb", p.xl);
  write_vector("ub", p.xu);
  out += "c0 ";
  append_number(out, p.c0);
  out += "\nend\n";

  // Atomic: a reader (or a crash) never sees a half-written file.
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (!f) throw std::runtime_error("cannot create '" + tmp + "': " + std::strerror(errno));
  const bool wrote = std::fwrite(out.data(), 1, out.size(), f) == out.size();
  const bool closed = std::fclose(f) == 0;
  if (!wrote || !closed) {
    const int err = errno;
    std::remove(tmp.c_str());
    throw std::runtime_error("cannot write '" + tmp + "': " + std::strerror(err));
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const int err = errno;
    std::remove(tmp.c_str());
    throw std::runtime_error("cannot rename '" + tmp + "' to '" + path + "': " + std::strerror(err));
  }
}

}  // namespace frugal::qp

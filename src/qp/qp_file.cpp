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

#include <algorithm>
#include <cctype>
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
  // Counts and indices: decimal digits only (from_chars would also take a '-').
  static bool to_long(std::string_view s, long& v) {
    if (s.empty() || s.size() > 18 || s.find_first_not_of("0123456789") != std::string_view::npos) return false;
    auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    return ec == std::errc() && p == s.data() + s.size();
  }
  // A number is [+-] followed by a decimal (digits with an optional '.' and fraction, at least one
  // digit, then an optional exponent e[+-]digits) or by inf / infinity (any case), and must lie
  // in the double range. The grammar is checked by hand because neither converter alone enforces
  // it: from_chars rejects '+' (which strtod, the format's documented reader, takes) but accepts
  // "nan" and a '-' after a sign skipped by the caller ("+-1.0" read as -1); strtod also takes hex
  // ("0x1p3"), leading blanks and "nan(...)", and returns 0 or ±HUGE_VAL out of range.
  static bool to_double(std::string_view s, double& v) {
    std::size_t i = 0;
    const bool minus = !s.empty() && s[0] == '-';
    if (!s.empty() && (s[0] == '+' || s[0] == '-')) ++i;
    const std::string_view body = s.substr(i);
    auto lower_equals = [&](std::string_view word) {
      if (body.size() != word.size()) return false;
      for (std::size_t k = 0; k < word.size(); ++k)
        if (std::tolower(static_cast<unsigned char>(body[k])) != word[k]) return false;
      return true;
    };
    if (lower_equals("inf") || lower_equals("infinity")) {
      v = minus ? -std::numeric_limits<double>::infinity() : std::numeric_limits<double>::infinity();
      return true;
    }
    auto digits = [&](std::size_t& k) {
      const std::size_t start = k;
      while (k < s.size() && s[k] >= '0' && s[k] <= '9') ++k;
      return k - start;
    };
    std::size_t k = i;
    std::size_t mantissa = digits(k);
    if (k < s.size() && s[k] == '.') {
      ++k;
      mantissa += digits(k);
    }
    if (mantissa == 0) return false;
    if (k < s.size() && (s[k] == 'e' || s[k] == 'E')) {
      ++k;
      if (k < s.size() && (s[k] == '+' || s[k] == '-')) ++k;
      if (digits(k) == 0) return false;
    }
    if (k != s.size()) return false;
    // from_chars takes the sign '-' but not '+'; it reports result_out_of_range both for overflow
    // and for a value that rounds to zero, which a written double never needs.
    const char* b = s.data() + (s[0] == '+' ? 1 : 0);
    auto [p, ec] = std::from_chars(b, s.data() + s.size(), v);
    return ec == std::errc() && p == s.data() + s.size();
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

std::string read_text_file(const std::string& path) {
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

Problem read_qp_file(const std::string& path) { return parse_qp(read_text_file(path), path); }

namespace {

// The header "<n> <m>", validated (ranges and the dense-storage budget) before anything is stored.
QpDims read_header(Reader& r) {
  Token tn = r.record_start("dimensions 'n m'");
  const long n = r.index(tn, kQpMaxDim + 1, "number of variables n");
  if (n == 0) r.fail("number of variables n >= 1", tn);
  Token tm = r.same_line("number of rows m");
  const long m = r.index(tm, kQpMaxDim + 1, "number of rows m");
  const long doubles = n * (n + m);
  if (doubles > kQpMaxDenseBytes / 8)
    r.fail_found(tn.line,
                 "n and m whose dense G (n×n) and C (m×n) fit in " + std::to_string(kQpMaxDenseBytes >> 20) +
                     " MiB (n·(n + m) ≤ " + std::to_string(kQpMaxDenseBytes / 8) + ")",
                 "n = " + std::to_string(n) + ", m = " + std::to_string(m) + " (" +
                     std::to_string(doubles * 8 >> 20) + " MiB)");
  return {static_cast<int>(n), static_cast<int>(m), tn.line};
}

}  // namespace

QpDims parse_qp_dims(std::string_view buf, const std::string& path) {
  Reader r(path, buf);
  return read_header(r);
}

Problem parse_qp(std::string_view buf, const std::string& path) {
  Reader r(path, buf);
  Problem p;
  p.name = std::filesystem::path(path).stem().string();
  const QpDims dims = read_header(r);
  const long n = dims.n, m = dims.m;

  // Every section is read and checked into storage that grows with the input (triplets, values)
  // before the dense matrices are allocated: a file that ends early or breaks a rule costs no
  // more than its own size, whatever its header announces.
  struct Entry {
    int i, j, line;
    double value;
    std::string_view value_text;
  };
  // A count cannot exceed what the rest of the file could hold (a record is at least 2 bytes), so
  // the reservations below are bounded by the input too.
  const auto capped = [&](long count) { return static_cast<std::size_t>(std::min<long>(count, long(buf.size() / 2))); };
  auto read_triplets = [&](const char* kw, long rows, std::vector<Entry>& out) {
    const long nnz = r.keyword_free_count(kw, rows * n);
    out.reserve(capped(nnz));
    const std::string name(kw);
    long prev_key = -1;
    for (long k = 0; k < nnz; ++k) {
      Token ti = r.record_start(name + " entry 'i j value'");
      const long i = r.index(ti, rows, "row index of " + name);
      const long j = r.index(r.same_line("column index of " + name), n, "column index of " + name);
      Token tv = r.same_line("value of " + name + "(" + std::to_string(i) + "," + std::to_string(j) + ")");
      const double v = r.number(tv, "number", Reader::Inf::None);
      const long key = i * n + j;
      if (key <= prev_key) r.fail(name + " entries unique and in row-major order (after the previous entry)", ti);
      prev_key = key;
      out.push_back({int(i), int(j), ti.line, v, tv.text});
    }
  };
  auto read_values = [&](std::string_view kw, long size, std::vector<double>& v, Reader::Inf inf) {
    v.reserve(capped(size));
    const std::string what = "value of " + std::string(kw);
    for (long k = 0; k < size; ++k) v.push_back(r.number(r.record_start(what), "number (" + what + ")", inf));
  };
  auto read_vector = [&](std::string_view kw, long size, std::vector<double>& v, Reader::Inf inf) {
    r.keyword_count(kw, size);
    read_values(kw, size, v, inf);
  };

  // G: triplets, unique and row-major (so sorted by key), then checked for exact symmetry.
  std::vector<Entry> g_entries, c_entries;
  read_triplets("G", n, g_entries);
  // The symmetry check waits for the 'a' record: a wrong G count is then reported as such.
  r.keyword_count("a", n);
  for (const Entry& e : g_entries) {
    if (e.i == e.j) continue;
    const long key = long(e.j) * n + e.i;
    const auto it = std::lower_bound(g_entries.begin(), g_entries.end(), key,
                                     [n](const Entry& x, long k) { return long(x.i) * n + x.j < k; });
    const double mirror_value = it != g_entries.end() && long(it->i) * n + it->j == key ? it->value : 0.0;
    if (e.value != mirror_value) {
      char mirror[64];
      auto [q, ec] = std::to_chars(mirror, mirror + sizeof mirror, mirror_value);
      (void)ec;
      r.fail(e.line,
             "G(" + std::to_string(e.i) + "," + std::to_string(e.j) + ") equal to G(" + std::to_string(e.j) + "," +
                 std::to_string(e.i) + ") = " + std::string(mirror, q) + " (G is stored in full and symmetric)",
             Token{e.value_text, e.line});
    }
  }
  std::vector<double> a, l, u, xl, xu;
  read_values("a", n, a, Reader::Inf::None);
  read_triplets("C", m, c_entries);
  read_vector("l", m, l, Reader::Inf::Minus);
  read_vector("u", m, u, Reader::Inf::Plus);
  read_vector("lb", n, xl, Reader::Inf::Minus);
  read_vector("ub", n, xu, Reader::Inf::Plus);

  r.keyword("c0");
  p.c0 = r.number(r.same_line("value of c0"), "finite number (value of c0)", Reader::Inf::None);
  r.keyword("end");
  Token trailing = r.next_any();
  if (!trailing.eof()) r.fail("end of file after 'end'", trailing);

  // Valid: now the dense storage (within kQpMaxDenseBytes, checked with the header).
  p.G.setZero(n, n);
  for (const Entry& e : g_entries) p.G(e.i, e.j) = e.value;
  p.C.setZero(m, n);
  for (const Entry& e : c_entries) p.C(e.i, e.j) = e.value;
  const auto to_eigen = [](const std::vector<double>& v) {
    return Eigen::VectorXd(Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size())));
  };
  p.a = to_eigen(a);
  p.l = to_eigen(l);
  p.u = to_eigen(u);
  p.xl = to_eigen(xl);
  p.xu = to_eigen(xu);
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
  write_file_atomic(path, out);
}

void write_file_atomic(const std::string& path, std::string_view out) {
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

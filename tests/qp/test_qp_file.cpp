// The `.qp` reader and writer: exact round trips, the whole Maros–Meszaros subset against the
// dimensions and counts in reference.csv, and the file:line messages for malformed files.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "peak_memory.hpp"
#include "qp/qp_file.hpp"

namespace fs = std::filesystem;
using frugal::qp::ParseError;
using frugal::qp::Problem;
using frugal::qp::read_qp_file;
using frugal::qp::write_qp_file;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

fs::path testdata_dir() {
  if (const char* env = std::getenv("FRUGAL_TESTDATA")) return env;
  return FRUGAL_TESTDATA_DIR;
}

// A fresh directory under the system temp dir, removed at the end of the test.
struct TempDir {
  fs::path path;
  TempDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path = fs::temp_directory_path() /
           ("frugal_qp_file_" + std::string(info->name()) + "_" + std::to_string(::getpid()));
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
  std::string file(const std::string& name) const { return (path / name).string(); }
};

void write_text(const std::string& path, const std::string& text) {
  std::ofstream f(path, std::ios::binary);
  f << text;
}

// Bitwise equality, so that -0.0 vs 0.0 and the last ulp count (NaN never occurs).
bool same_bits(double x, double y) { return std::memcmp(&x, &y, sizeof x) == 0 || (x == 0 && y == 0); }
template <class M>
void expect_identical(const M& a, const M& b, const char* what) {
  ASSERT_EQ(a.rows(), b.rows()) << what;
  ASSERT_EQ(a.cols(), b.cols()) << what;
  for (Eigen::Index i = 0; i < a.rows(); ++i)
    for (Eigen::Index j = 0; j < a.cols(); ++j)
      ASSERT_TRUE(same_bits(a(i, j), b(i, j))) << what << "(" << i << "," << j << "): " << a(i, j) << " vs " << b(i, j);
}
void expect_identical(const Problem& a, const Problem& b) {
  expect_identical(a.G, b.G, "G");
  expect_identical(a.a, b.a, "a");
  expect_identical(a.C, b.C, "C");
  expect_identical(a.l, b.l, "l");
  expect_identical(a.u, b.u, "u");
  expect_identical(a.xl, b.xl, "xl");
  expect_identical(a.xu, b.xu, "xu");
  EXPECT_TRUE(same_bits(a.c0, b.c0));
}

// Values that stress the shortest round-trip formatting: extremes, subnormals, long mantissas.
double awkward_value(std::mt19937_64& rng) {
  std::uniform_int_distribution<int> kind(0, 7);
  std::uniform_real_distribution<double> unit(-1, 1);
  switch (kind(rng)) {
    case 0: return unit(rng);
    case 1: return unit(rng) * 1e300;
    case 2: return unit(rng) * 1e-300;
    case 3: return std::numeric_limits<double>::denorm_min() * (1 + (rng() % 1000));
    case 4: return std::nextafter(1.0, 2.0) * (rng() % 2 ? 1 : -1);
    case 5: return double(int(rng() % 2001) - 1000);  // integral: written with ".0"
    case 6: return 0.1 * double(rng() % 100);
    default: return std::ldexp(unit(rng), int(rng() % 100) - 50);
  }
}

Problem random_problem(std::mt19937_64& rng, int n, int m) {
  Problem p;
  p.G.setZero(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = i; j < n; ++j)
      if (i == j || rng() % 3 == 0) p.G(i, j) = p.G(j, i) = awkward_value(rng);
  p.a.resize(n);
  for (int j = 0; j < n; ++j) p.a[j] = awkward_value(rng);
  p.C.setZero(m, n);
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < n; ++j)
      if (rng() % 2 == 0) p.C(i, j) = awkward_value(rng);
  p.l.resize(m);
  p.u.resize(m);
  for (int i = 0; i < m; ++i) {
    p.l[i] = rng() % 4 == 0 ? -kInf : awkward_value(rng);
    p.u[i] = rng() % 4 == 0 ? kInf : (rng() % 5 == 0 && std::isfinite(p.l[i]) ? p.l[i] : awkward_value(rng));
  }
  p.xl.resize(n);
  p.xu.resize(n);
  for (int j = 0; j < n; ++j) {
    p.xl[j] = rng() % 3 == 0 ? -kInf : awkward_value(rng);
    p.xu[j] = rng() % 3 == 0 ? kInf : awkward_value(rng);
  }
  p.c0 = awkward_value(rng);
  return p;
}

// A valid small file (HS21-like) as lines, to corrupt one line at a time.
std::vector<std::string> base_lines() {
  return {"# a comment",   // 1
          "# another",     // 2
          "2 1",           // 3
          "G 3",           // 4
          "0 0 0.02",      // 5
          "0 1 0.5",       // 6
          "1 0 0.5",       // 7
          "a 2",           // 8
          "1.5",           // 9
          "-2.0",          // 10
          "C 2",           // 11
          "0 0 10.0",      // 12
          "0 1 -1.0",      // 13
          "l 1",           // 14
          "10.0",          // 15
          "u 1",           // 16
          "inf",           // 17
          "lb 2",          // 18
          "2.0",           // 19
          "-inf",          // 20
          "ub 2",          // 21
          "50.0",          // 22
          "inf",           // 23
          "c0 -100.0",     // 24
          "end"};          // 25
}
std::string join(const std::vector<std::string>& lines) {
  std::string s;
  for (const auto& l : lines) s += l + "\n";
  return s;
}

}  // namespace

TEST(QpFile, ReadsTheBaseFile) {
  TempDir dir;
  const std::string path = dir.file("base.qp");
  write_text(path, join(base_lines()));
  const Problem p = read_qp_file(path);
  EXPECT_EQ(p.name, "base");
  ASSERT_EQ(p.n(), 2);
  ASSERT_EQ(p.m(), 1);
  EXPECT_EQ(p.G(0, 0), 0.02);
  EXPECT_EQ(p.G(0, 1), 0.5);
  EXPECT_EQ(p.G(1, 0), 0.5);
  EXPECT_EQ(p.G(1, 1), 0.0);
  EXPECT_EQ(p.a[0], 1.5);
  EXPECT_EQ(p.a[1], -2.0);
  EXPECT_EQ(p.C(0, 0), 10.0);
  EXPECT_EQ(p.C(0, 1), -1.0);
  EXPECT_EQ(p.l[0], 10.0);
  EXPECT_EQ(p.u[0], kInf);
  EXPECT_EQ(p.xl[0], 2.0);
  EXPECT_EQ(p.xl[1], -kInf);
  EXPECT_EQ(p.xu[0], 50.0);
  EXPECT_EQ(p.xu[1], kInf);
  EXPECT_EQ(p.c0, -100.0);
}

TEST(QpFile, RoundTripIsBitExact) {
  TempDir dir;
  std::mt19937_64 rng(20240611);
  for (int trial = 0; trial < 30; ++trial) {
    const int n = 1 + int(rng() % 12);
    const int m = int(rng() % 9);  // m = 0 included
    const Problem p = random_problem(rng, n, m);
    const std::string path = dir.file("p" + std::to_string(trial) + ".qp");
    write_qp_file(path, p, trial % 2 ? "random problem\nsecond comment line" : "");
    const Problem q = read_qp_file(path);
    ASSERT_EQ(q.n(), n);
    ASSERT_EQ(q.m(), m);
    expect_identical(p, q);
    // Writing what was read gives the same bytes: the format is canonical.
    const std::string path2 = dir.file("q" + std::to_string(trial) + ".qp");
    write_qp_file(path2, q, trial % 2 ? "random problem\nsecond comment line" : "");
    std::ifstream f1(path), f2(path2);
    std::stringstream s1, s2;
    s1 << f1.rdbuf();
    s2 << f2.rdbuf();
    EXPECT_EQ(s1.str(), s2.str());
  }
  // No temporary files left behind by the atomic writes.
  for (const auto& e : fs::directory_iterator(dir.path)) EXPECT_EQ(e.path().extension(), ".qp") << e.path();
}

TEST(QpFile, WriterOutputFollowsTheFormat) {
  TempDir dir;
  Problem p;
  p.G = Eigen::Matrix2d{{4.0, -0.0}, {0.0, 1e-5}};
  p.a = Eigen::Vector2d{0.1, 100000.0};
  p.C = Eigen::Matrix<double, 1, 2>{{0.0, -3.0}};
  p.l = Eigen::VectorXd::Constant(1, -kInf);
  p.u = Eigen::VectorXd::Constant(1, 2.5);
  p.xl = Eigen::Vector2d{-kInf, 1.0};
  p.xu = Eigen::Vector2d{kInf, 1.0};
  p.c0 = 7.0;
  const std::string path = dir.file("w.qp");
  write_qp_file(path, p, "hello");
  std::ifstream f(path);
  std::stringstream s;
  s << f.rdbuf();
  // Zeros (also -0.0) are not written; integral values keep a ".0" as in the test set.
  EXPECT_EQ(s.str(),
            "# hello\n2 1\nG 2\n0 0 4.0\n1 1 1e-05\na 2\n0.1\n1e+05\nC 1\n0 1 -3.0\nl 1\n-inf\nu 1\n2.5\n"
            "lb 2\n-inf\n1.0\nub 2\ninf\n1.0\nc0 7.0\nend\n");
}

TEST(QpFile, WriterRejectsWhatTheReaderWouldReject) {
  TempDir dir;
  Problem p;
  p.G = Eigen::Matrix2d{{1, 2}, {2.5, 1}};
  p.a = Eigen::Vector2d::Zero();
  p.C.resize(0, 2);
  p.l.resize(0);
  p.u.resize(0);
  p.xl = Eigen::Vector2d::Constant(-kInf);
  p.xu = Eigen::Vector2d::Constant(kInf);
  const std::string path = dir.file("bad.qp");
  EXPECT_THROW(write_qp_file(path, p), std::invalid_argument);  // asymmetric G
  p.G = Eigen::Matrix2d::Identity();
  p.a[1] = std::nan("");
  EXPECT_THROW(write_qp_file(path, p), std::invalid_argument);  // NaN
  p.a[1] = 0;
  p.xl[0] = kInf;
  EXPECT_THROW(write_qp_file(path, p), std::invalid_argument);  // lower bound +inf
  p.xl[0] = 0;
  p.xu.resize(3);
  EXPECT_THROW(write_qp_file(path, p), std::invalid_argument);  // size
  EXPECT_FALSE(fs::exists(path));
  p.xu = Eigen::Vector2d::Constant(kInf);
  EXPECT_THROW(write_qp_file((dir.path / "no_such_dir" / "x.qp").string(), p), std::runtime_error);
  write_qp_file(path, p);
  EXPECT_NO_THROW(read_qp_file(path));
}

TEST(QpFile, MissingFileIsAClearError) {
  const std::string path = "/nonexistent/frugal/none.qp";
  try {
    read_qp_file(path);
    FAIL() << "no exception";
  } catch (const ParseError&) {
    FAIL() << "a missing file is not a parse error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("No such file"), std::string::npos) << e.what();
  }
}

// Each case replaces (or removes, or truncates after) one line of the base file and names the
// exact message expected.
TEST(QpFile, MalformedFilesGiveFileLineAndWhatWasExpected) {
  struct Case {
    const char* label;
    int line;                 // 1-based line of base_lines() to edit
    const char* replacement;  // nullptr: delete the line
    bool truncate_after = false;
    const char* message;      // expected what() after "FILE:"
  };
  const Case cases[] = {
      {"bad dimension", 3, "2 x", false, "3: expected number of rows m in 0..10000, found 'x'"},
      {"negative n", 3, "-2 1", false, "3: expected number of variables n in 0..10000, found '-2'"},
      {"missing m", 3, "2", false, "3: expected number of rows m, found end of line"},
      {"wrong keyword", 4, "H 3", false, "4: expected keyword 'G', found 'H'"},
      {"G count too big", 4, "G 5", false, "4: expected entry count 0..4 after 'G', found '5'"},
      {"G count short", 4, "G 2", false, "7: expected keyword 'a', found '1'"},
      {"bad number", 5, "0 0 0.0.2", false, "5: expected number, found '0.0.2'"},
      {"nan in G", 5, "0 0 nan", false, "5: expected number, found 'nan'"},
      {"inf in G", 5, "0 0 inf", false, "5: expected finite number, found 'inf'"},
      {"row index out of range", 6, "2 1 0.5", false, "6: expected row index of G in 0..1, found '2'"},
      {"column index out of range", 6, "0 7 0.5", false, "6: expected column index of G in 0..1, found '7'"},
      {"triplet cut short", 6, "0 1", false, "6: expected value of G(0,1), found end of line"},
      {"extra token", 6, "0 1 0.5 9", false, "6: expected end of line before G entry 'i j value', found '9'"},
      {"duplicate triplet", 6, "0 0 0.5", false,
       "6: expected G entries unique and in row-major order (after the previous entry), found '0'"},
      {"asymmetric G", 7, "1 0 0.25", false,
       "6: expected G(0,1) equal to G(1,0) = 0.25 (G is stored in full and symmetric), found '0.5'"},
      {"wrong a count", 8, "a 3", false, "8: expected count 2 after 'a', found '3'"},
      {"a value missing", 10, nullptr, false, "10: expected number (value of a), found 'C'"},
      {"nan in a", 9, "NaN", false, "9: expected number (value of a), found 'NaN'"},
      {"C column out of range", 13, "0 2 -1.0", false, "13: expected column index of C in 0..1, found '2'"},
      {"C row out of range", 13, "1 1 -1.0", false, "13: expected row index of C in 0..0, found '1'"},
      {"C count too big", 11, "C 3", false, "11: expected entry count 0..2 after 'C', found '3'"},
      {"C count short", 11, "C 1", false, "13: expected keyword 'l', found '0'"},
      {"wrong u keyword", 16, "U 1", false, "16: expected keyword 'u', found 'U'"},
      {"-inf upper bound", 17, "-inf", false, "17: expected finite or inf number (value of u), found '-inf'"},
      {"inf lower bound", 19, "inf", false, "19: expected finite or -inf number (value of lb), found 'inf'"},
      {"comment in the body", 12, "# comment", false, "12: expected row index of C in 0..0, found '#'"},
      {"missing c0", 24, nullptr, false, "24: expected keyword 'c0', found 'end'"},
      {"c0 without value", 24, "c0", false, "24: expected value of c0, found end of line"},
      {"missing end", 25, nullptr, false, "24: expected keyword 'end', found end of file"},
      {"trailing garbage", 25, "end more", false, "25: expected end of file after 'end', found 'more'"},
      {"truncated in G", 6, "0 1", true, "6: expected value of G(0,1), found end of file"},
      {"truncated in a", 9, "1.5", true, "9: expected number (value of a), found end of file"},
  };
  TempDir dir;
  for (const Case& c : cases) {
    std::vector<std::string> lines = base_lines();
    if (c.replacement) {
      lines[c.line - 1] = c.replacement;
    } else {
      lines.erase(lines.begin() + (c.line - 1));
    }
    if (c.truncate_after) lines.resize(c.line);
    const std::string path = dir.file("bad.qp");
    write_text(path, join(lines));
    try {
      read_qp_file(path);
      ADD_FAILURE() << c.label << ": no exception";
    } catch (const ParseError& e) {
      EXPECT_EQ(std::string(e.what()), path + ":" + c.message) << c.label;
    }
  }
}

TEST(QpFile, EmptyAndCommentOnlyFiles) {
  TempDir dir;
  const std::string path = dir.file("empty.qp");
  write_text(path, "");
  try {
    read_qp_file(path);
    FAIL();
  } catch (const ParseError& e) {
    EXPECT_EQ(std::string(e.what()), path + ":1: expected number of variables n in 0..10000, found end of file");
  }
  write_text(path, "# only\n# comments\n");
  try {
    read_qp_file(path);
    FAIL();
  } catch (const ParseError& e) {
    EXPECT_EQ(std::string(e.what()), path + ":2: expected number of variables n in 0..10000, found end of file");
  }
}

// Every file of the Maros–Meszaros subset parses and agrees with reference.csv (n, m, stored
// nonzeros of G and C, c0), and G is symmetric.
TEST(QpFile, MarosMeszarosFilesMatchReferenceCsv) {
  const fs::path dir = testdata_dir() / "maros_meszaros";
  ASSERT_TRUE(fs::exists(dir / "reference.csv")) << "Maros-Meszaros test data not found in " << dir
                                                 << " (set FRUGAL_TESTDATA)";
  std::ifstream csv(dir / "reference.csv");
  std::string line;
  std::getline(csv, line);
  std::vector<std::string> header;
  {
    std::stringstream ss(line);
    std::string f;
    while (std::getline(ss, f, ',')) header.push_back(f);
  }
  auto col = [&](const char* name) {
    for (std::size_t i = 0; i < header.size(); ++i)
      if (header[i] == name) return i;
    ADD_FAILURE() << "no column " << name;
    return std::size_t(0);
  };
  const std::size_t c_name = col("name"), c_n = col("n"), c_m = col("m"), c_nnzg = col("nnz_G"),
                    c_nnzc = col("nnz_C"), c_c0 = col("c0");
  int files = 0;
  double slowest_ms = 0;
  while (std::getline(csv, line)) {
    if (line.empty()) continue;
    std::vector<std::string> f;
    std::stringstream ss(line);
    std::string x;
    while (std::getline(ss, x, ',')) f.push_back(x);
    const std::string name = f[c_name];
    const auto t0 = std::chrono::steady_clock::now();
    const Problem p = read_qp_file((dir / (name + ".qp")).string());
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    slowest_ms = std::max(slowest_ms, ms);
    EXPECT_EQ(p.name, name);
    EXPECT_EQ(p.n(), std::stoi(f[c_n])) << name;
    EXPECT_EQ(p.m(), std::stoi(f[c_m])) << name;
    EXPECT_EQ((p.G.array() != 0).count(), std::stol(f[c_nnzg])) << name;
    EXPECT_EQ((p.C.array() != 0).count(), std::stol(f[c_nnzc])) << name;
    EXPECT_EQ(p.c0, std::stod(f[c_c0])) << name;
    EXPECT_TRUE(p.G == p.G.transpose()) << name;
    EXPECT_TRUE((p.l.array() <= p.u.array()).all()) << name;
    ++files;
  }
  EXPECT_EQ(files, 72);
  std::printf("parsed %d Maros-Meszaros files; slowest %.1f ms\n", files, slowest_ms);
}

TEST(QpFile, MarosMeszarosRoundTrip) {
  const fs::path dir = testdata_dir() / "maros_meszaros";
  ASSERT_TRUE(fs::exists(dir / "PRIMAL3.qp")) << "Maros-Meszaros test data not found in " << dir;
  TempDir tmp;
  for (const char* name : {"PRIMAL3", "QPCBOEI1", "HS21", "GOULDQP3", "QFORPLAN"}) {
    const Problem p = read_qp_file((dir / (std::string(name) + ".qp")).string());
    const std::string out = tmp.file(std::string(name) + ".qp");
    write_qp_file(out, p, name);
    expect_identical(p, read_qp_file(out));
  }
}

// Random corruptions (byte flips, insertions, deletions, truncation) of a valid file: the reader
// either accepts the file or throws ParseError naming the file and a line — nothing else happens.
TEST(QpFile, CorruptedFilesNeverCrash) {
  const std::string base = join(base_lines());
  const std::string path = "fuzz.qp";
  std::mt19937_64 rng(99);
  const std::string alphabet = "0123456789 \n\t.-+eEinfaGCluxbc#";
  int accepted = 0, rejected = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    std::string s = base;
    const int edits = 1 + int(rng() % 3);
    for (int e = 0; e < edits && !s.empty(); ++e) {
      const std::size_t pos = rng() % s.size();
      switch (rng() % 4) {
        case 0: s[pos] = alphabet[rng() % alphabet.size()]; break;
        case 1: s.insert(pos, 1, alphabet[rng() % alphabet.size()]); break;
        case 2: s.erase(pos, 1 + rng() % 4); break;
        default: s.resize(pos); break;
      }
    }
    try {
      const Problem p = frugal::qp::parse_qp(s, path);
      EXPECT_EQ(p.G, p.G.transpose());
      EXPECT_TRUE(p.G.allFinite() && p.C.allFinite() && p.a.allFinite());
      ++accepted;
    } catch (const ParseError& e) {
      EXPECT_EQ(std::string(e.what()).rfind(path + ":", 0), 0u) << e.what();
      ++rejected;
    }
  }
  EXPECT_GT(rejected, 2000);
  std::printf("corrupted files: %d accepted (harmless edits), %d rejected\n", accepted, rejected);
}

// Numbers follow one grammar: [+-] then digits with an optional fraction and exponent, or inf /
// infinity. What from_chars or strtod would also take (a second sign, hex, nan, blanks inside,
// values out of the double range) is an error at its line.
TEST(QpFile, NumbersFollowTheGrammar) {
  const std::pair<const char*, double> valid[] = {
      {"1.5", 1.5},     {"+1.5", 1.5},   {"-1.5", -1.5}, {".5", 0.5},        {"5.", 5.0},
      {"1e3", 1e3},     {"1E+3", 1e3},   {"2e-3", 2e-3}, {"+0.0", 0.0},      {"4.9e-324", 4.9e-324},
      {"1.7976931348623157e308", 1.7976931348623157e308}};
  const char* invalid[] = {"+-1.0", "-+1.0", "++1", "--1", "+", "-", ".", "1e", "1e+", "e5", "0x1p3", "0x10",
                           "nan", "-nan", "nan(1)", "1e400", "-1e400", "1e-400", "1,5", "1_0", "1.0f", "inf5",
                           "+-inf", "in"};
  TempDir dir;
  const std::string path = dir.file("num.qp");
  for (const auto& [token, value] : valid) {
    std::vector<std::string> lines = base_lines();
    lines[8] = token;  // line 9: a[0]
    write_text(path, join(lines));
    const Problem p = read_qp_file(path);
    EXPECT_EQ(p.a[0], value) << token;
  }
  for (const char* token : invalid) {
    std::vector<std::string> lines = base_lines();
    lines[8] = token;
    write_text(path, join(lines));
    try {
      read_qp_file(path);
      ADD_FAILURE() << token << ": accepted";
    } catch (const ParseError& e) {
      EXPECT_EQ(std::string(e.what()), path + ":9: expected number (value of a), found '" + token + "'") << token;
    }
  }
  // Infinities (any case, with a sign) in the bounds.
  for (const char* token : {"inf", "+inf", "INF", "Infinity", "+INFINITY"}) {
    std::vector<std::string> lines = base_lines();
    lines[16] = token;  // line 17: u[0]
    write_text(path, join(lines));
    EXPECT_EQ(read_qp_file(path).u[0], kInf) << token;
  }
}

// The fuzz finding: "+-1.0" was read as -1.0 (a '+' skipped, then from_chars read "-1.0").
TEST(QpFile, FuzzFindingPlusMinusIsAnError) {
  const std::string path = (testdata_dir() / "fuzz_findings" / "parser_accepts_plusminus.qp").string();
  ASSERT_TRUE(fs::exists(path)) << path;
  try {
    read_qp_file(path);
    FAIL() << "accepted";
  } catch (const ParseError& e) {
    EXPECT_EQ(std::string(e.what()), path + ":3: expected number, found '+-1.0'");
  }
}

// A header whose dense G and C would not fit the reader's budget is rejected at once, before
// anything is stored: the fuzz findings' 24-byte headers and the n = 10000 file.
TEST(QpFile, DimensionsBeyondTheBudgetAreRejectedAtTheHeader) {
  for (const char* name : {"slow_header_only_10000.qp", "slow_header_only_10000_m10000.qp", "hang_diag_n10000.qp"}) {
    const std::string path = (testdata_dir() / "fuzz_findings" / name).string();
    ASSERT_TRUE(fs::exists(path)) << path;
    const auto cost = frugal::testing::run_in_child([&] {
      try {
        read_qp_file(path);
      } catch (const ParseError& e) {
        return std::string(e.what()).rfind(path + ":1: expected n and m whose dense G (n×n) and C (m×n) fit in 256 MiB", 0) == 0;
      }
      return false;
    });
    EXPECT_TRUE(cost.ok) << name << " " << cost.error;
    EXPECT_LT(cost.extra_peak_kb, 8 * 1024) << name;
  }
  TempDir dir;
  const std::string path = dir.file("big.qp");
  write_text(path, "5792 0\n");  // the largest n at m = 0: the header passes (then the file ends)
  try {
    read_qp_file(path);
    FAIL();
  } catch (const ParseError& e) {
    EXPECT_EQ(std::string(e.what()), path + ":1: expected keyword 'G', found end of file");
  }
  write_text(path, "5793 0\n");
  try {
    read_qp_file(path);
    FAIL();
  } catch (const ParseError& e) {
    EXPECT_EQ(std::string(e.what()),
              path + ":1: expected n and m whose dense G (n×n) and C (m×n) fit in 256 MiB (n·(n + m) ≤ 33554432), "
                     "found n = 5793, m = 0 (256 MiB)");
  }
}

// Within the budget, a file that announces a large problem but ends early (or breaks a rule late)
// costs about its own size: every section is checked before the dense matrices are allocated.
TEST(QpFile, AMalformedFileCostsNoMoreThanItsSize) {
  TempDir dir;
  const std::string header_only = dir.file("header_only.qp");
  write_text(header_only, "2000 2000\nG 0\na 2000\n");  // 2000·4000 doubles = 61 MiB if stored
  std::string late = "2000 2000\nG 2000\n";  // a diagonal G, then a bad count for a
  for (int j = 0; j < 2000; ++j) late += std::to_string(j) + " " + std::to_string(j) + " 1.0\n";
  late += "a 1999\n";
  const std::string late_error = dir.file("late.qp");
  write_text(late_error, late);
  for (const std::string& path : {header_only, late_error}) {
    const auto cost = frugal::testing::run_in_child([&] {
      try {
        read_qp_file(path);
      } catch (const ParseError&) {
        return true;
      }
      return false;
    });
    EXPECT_TRUE(cost.ok) << path << " " << cost.error;
    EXPECT_LT(cost.extra_peak_kb, 8 * 1024) << path;
  }
}

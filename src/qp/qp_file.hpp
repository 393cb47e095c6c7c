#pragma once
// The `.qp` text format (see tests/qp/data/maros_meszaros/README.md): one problem in frugal's
// canonical form plus a constant c0. Used for the Maros–Meszaros test set and for recording the
// controller's QPs so that `frugal qp replay` (and other solvers) can replay them.
#include <Eigen/Core>
#include <stdexcept>
#include <string>
#include <string_view>

namespace frugal::qp {

struct Problem {
  std::string name;            // file stem, for messages
  Eigen::MatrixXd G;           // n×n, symmetric, stored in full
  Eigen::VectorXd a;           // n
  Eigen::MatrixXd C;           // m×n
  Eigen::VectorXd l, u;        // m (may hold ±inf)
  Eigen::VectorXd xl, xu;      // n (may hold ±inf)
  double c0 = 0;               // constant term of the objective
  int n() const { return static_cast<int>(a.size()); }
  int m() const { return static_cast<int>(l.size()); }
};

// Limits of the reader, checked on the header before anything is stored: n in 1..kQpMaxDim,
// m in 0..kQpMaxDim, and the dense G (n×n) and C (m×n) within kQpMaxDenseBytes (256 MiB: e.g.
// n ≤ 5792 at m = 0, n = m ≤ 4096). Below those, every section is validated before the dense
// matrices are allocated, so that a malformed file costs no more than its own size.
inline constexpr long kQpMaxDim = 10000;
inline constexpr long kQpMaxDenseBytes = 256L << 20;

struct QpDims {
  int n = 0, m = 0;
  int line = 0;  // the header's line in the file
};

// Thrown for a malformed file; what() reads "FILE:LINE: expected …, found …".
struct ParseError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Throws ParseError for a malformed file (the first problem found: dimensions beyond the limits,
// truncation, wrong keyword or count, bad or NaN number or one out of the double range, ±inf
// outside the bounds, index out of range, duplicate or unsorted triplet, asymmetric G, trailing
// tokens) and std::runtime_error when the file cannot be read. A number is [+-]digits[.digits]
// [e[+-]digits] or [+-]inf / [+-]infinity; hex, nan and a second sign ("+-1.0") are rejected.
// Comment lines ('#') are allowed at the top only; every record sits on its own line.
Problem read_qp_file(const std::string& path);
// The same for text already in memory; file_name is used in messages (and its stem as the name).
Problem parse_qp(std::string_view text, const std::string& file_name);
// Only the header's dimensions (validated as by parse_qp), e.g. to compare a file with others
// before reading it.
QpDims parse_qp_dims(std::string_view text, const std::string& file_name);
// The whole file's text (std::runtime_error when it cannot be read).
std::string read_text_file(const std::string& path);
// Writes exactly (shortest round-trip decimals), atomically (temporary file + rename): only the
// nonzero entries of G and C, row-major; each line of comment becomes a '#' line at the top.
// Throws std::invalid_argument for inconsistent sizes, NaN, non-finite G/C/a/c0 or an asymmetric G
// (so that whatever it writes reads back), std::runtime_error when the file cannot be written.
void write_qp_file(const std::string& path, const Problem& p, const std::string& comment = "");
// Writes bytes to path through a temporary file and a rename (std::runtime_error naming the file).
void write_file_atomic(const std::string& path, std::string_view bytes);

}  // namespace frugal::qp

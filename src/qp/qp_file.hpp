#pragma once
// The `.qp` text format (see ../shared/testdata/maros_meszaros/README.md): one problem in frugal's
// canonical form plus a constant c0. Used for the Maros–Meszaros test set and for recording the
// controller's QPs so that `frugal qp replay` (and other solvers) can replay them.
#include <Eigen/Core>
#include <stdexcept>
#include <string>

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

// Thrown for a malformed file; what() reads "FILE:LINE: expected …, found …".
struct ParseError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

Problem read_qp_file(const std::string& path);
// Writes exactly (shortest round-trip decimals), atomically (temporary file + rename).
void write_qp_file(const std::string& path, const Problem& p, const std::string& comment = "");

}  // namespace frugal::qp

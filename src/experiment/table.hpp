#pragma once
// frugal::experiment — tabular output of the studies: one Table renders as CSV (for users and tests),
// as a whitespace .dat file (for gnuplot; empty cells become NaN, which gnuplot skips) and as a
// Markdown table (for report.md). Plus the CSV reader.
#include <map>
#include <string>
#include <vector>

namespace frugal::experiment {

// Shortest text that round-trips to the same double within 1e-12 relative (%.12g); NaN -> "nan".
std::string format_number(double x);

class Table {
 public:
  explicit Table(std::vector<std::string> columns);
  Table& row();                                  // starts a new row; cells are then added in column order
  Table& add(const std::string& cell);
  Table& add(const char* cell) { return add(std::string(cell)); }
  Table& add(double x);
  Table& add(int x);
  Table& add(bool x);                            // "true"/"false" (CSV, Markdown), 1/0 (.dat)
  Table& add_empty();                            // missing value: "" in CSV, NaN in .dat, "–" in Markdown
  std::string csv() const;                       // throws std::logic_error when a row is incomplete
  std::string dat() const;
  std::string markdown() const;                  // numbers shown with 4 significant digits
  const std::vector<std::string>& columns() const { return columns_; }
  std::size_t size() const { return rows_.size(); }

 private:
  struct Cell {
    std::string text;
    bool is_bool = false, value = false, empty = false, is_number = false;
    double number = 0;
  };
  void check() const;
  std::vector<std::string> columns_;
  std::vector<std::vector<Cell>> rows_;
};

// Reads a CSV file written by Table::csv (no quoted commas): one map column -> cell per row.
// Throws std::runtime_error naming the file for a row with the wrong number of cells.
std::vector<std::map<std::string, std::string>> read_csv(const std::string& path);

}  // namespace frugal::experiment

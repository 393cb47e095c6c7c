#include "experiment/table.hpp"

#include <fmt/format.h>

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "experiment/io.hpp"

namespace frugal::experiment {

std::string format_number(double x) {
  if (std::isnan(x)) return "nan";
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  return fmt::format("{:.12g}", x);
}

Table::Table(std::vector<std::string> columns) : columns_(std::move(columns)) {
  if (columns_.empty()) throw std::invalid_argument("Table: no columns");
}

Table& Table::row() {
  if (!rows_.empty() && rows_.back().size() != columns_.size())
    throw std::logic_error(fmt::format("Table: row {} has {} cells, expected {}", rows_.size(), rows_.back().size(),
                                       columns_.size()));
  rows_.emplace_back();
  return *this;
}

Table& Table::add(const std::string& cell) {
  if (rows_.empty()) throw std::logic_error("Table: add() before row()");
  if (rows_.back().size() >= columns_.size()) throw std::logic_error("Table: too many cells in a row");
  if (cell.find_first_of(",\n") != std::string::npos)
    throw std::invalid_argument("Table: cell '" + cell + "' contains a comma or newline");
  rows_.back().push_back(Cell{cell});
  return *this;
}

Table& Table::add(double x) {
  add(format_number(x));
  rows_.back().back().is_number = std::isfinite(x);
  rows_.back().back().number = x;
  return *this;
}
Table& Table::add(int x) { return add(std::to_string(x)); }
Table& Table::add(bool x) {
  add(std::string(x ? "true" : "false"));
  rows_.back().back().is_bool = true;
  rows_.back().back().value = x;
  return *this;
}
Table& Table::add_empty() {
  add(std::string());
  rows_.back().back().empty = true;
  return *this;
}

void Table::check() const {
  for (std::size_t i = 0; i < rows_.size(); ++i)
    if (rows_[i].size() != columns_.size())
      throw std::logic_error(fmt::format("Table: row {} has {} cells, expected {}", i, rows_[i].size(), columns_.size()));
}

std::string Table::csv() const {
  check();
  std::string s;
  for (std::size_t c = 0; c < columns_.size(); ++c) s += (c ? "," : "") + columns_[c];
  s += "\n";
  for (const auto& r : rows_) {
    for (std::size_t c = 0; c < r.size(); ++c) s += (c ? "," : "") + r[c].text;
    s += "\n";
  }
  return s;
}

std::string Table::dat() const {
  check();
  std::string s = "#";
  for (std::size_t c = 0; c < columns_.size(); ++c) s += fmt::format(" {}:{}", c + 1, columns_[c]);
  s += "\n";
  for (const auto& r : rows_) {
    for (std::size_t c = 0; c < r.size(); ++c) {
      std::string t = r[c].empty ? "NaN" : r[c].is_bool ? (r[c].value ? "1" : "0") : r[c].text;
      if (t == "nan" || t == "inf" || t == "-inf") t = "NaN";
      // gnuplot splits on whitespace: keep labels one token.
      for (auto& ch : t)
        if (ch == ' ') ch = '_';
      s += (c ? " " : "") + t;
    }
    s += "\n";
  }
  return s;
}

std::string Table::markdown() const {
  check();
  std::string s = "|";
  for (const auto& c : columns_) s += " " + c + " |";
  s += "\n|";
  for (std::size_t c = 0; c < columns_.size(); ++c) s += "---|";
  s += "\n";
  for (const auto& r : rows_) {
    s += "|";
    for (const auto& cell : r)
      s += " " + (cell.empty ? std::string("–") : cell.is_number ? fmt::format("{:.4g}", cell.number) : cell.text) + " |";
    s += "\n";
  }
  return s;
}

std::vector<std::map<std::string, std::string>> read_csv(const std::string& path) {
  std::istringstream in(read_file(path));
  auto split = [](const std::string& line) {
    std::vector<std::string> cells;
    std::string cell;
    std::istringstream ls(line);
    while (std::getline(ls, cell, ',')) cells.push_back(cell);
    if (!line.empty() && line.back() == ',') cells.emplace_back();
    return cells;
  };
  std::string line;
  if (!std::getline(in, line)) throw std::runtime_error("'" + path + "' is empty (expected a CSV header)");
  const std::vector<std::string> header = split(line);
  std::vector<std::map<std::string, std::string>> rows;
  int line_no = 1;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty()) continue;
    const auto cells = split(line);
    if (cells.size() != header.size())
      throw std::runtime_error(fmt::format("{}:{}: {} cells, the header has {}", path, line_no, cells.size(), header.size()));
    std::map<std::string, std::string> row;
    for (std::size_t c = 0; c < header.size(); ++c) row[header[c]] = cells[c];
    rows.push_back(std::move(row));
  }
  return rows;
}

}  // namespace frugal::experiment

#include "io/csv_table.hpp"

#include <charconv>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>

#include "core/error.hpp"

namespace intrude {

namespace {

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> cells;
  std::string cell;
  std::istringstream in(line);
  while (std::getline(in, cell, ',')) {
    const auto b = cell.find_first_not_of(" \t\r"), e = cell.find_last_not_of(" \t\r");
    cells.push_back(b == std::string::npos ? std::string() : cell.substr(b, e - b + 1));
  }
  if (!line.empty() && line.back() == ',') cells.emplace_back();
  return cells;
}

bool parse_number(const std::string& cell, double& value) {
  if (cell == "nan" || cell == "NaN" || cell == "-nan") {
    value = std::numeric_limits<double>::quiet_NaN();
    return true;
  }
  const char* end = cell.data() + cell.size();
  const auto [ptr, ec] = std::from_chars(cell.data(), end, value);
  return ec == std::errc() && ptr == end && !cell.empty();
}

}  // namespace

CsvTable CsvTable::read(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "(missing)", "the file must exist and be readable");
  std::ostringstream text;
  text << in.rdbuf();
  return parse(text.str(), path);
}

CsvTable CsvTable::parse(const std::string& text, const std::string& path) {
  CsvTable t;
  t.path_ = path;
  std::istringstream in(text);
  std::string line;
  std::size_t line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    if (t.names_.empty()) {
      t.names_ = split(line);
      t.columns_.resize(t.names_.size());
      continue;
    }
    const std::vector<std::string> cells = split(line);
    if (cells.size() != t.names_.size()) {
      throw InputError(path, "line " + std::to_string(line_no),
                       "has " + std::to_string(cells.size()) + " fields; the header has " + std::to_string(t.names_.size()));
    }
    for (std::size_t c = 0; c < cells.size(); ++c) {
      double v = 0.0;
      if (!parse_number(cells[c], v)) {
        throw InputError(path, "line " + std::to_string(line_no) + " column " + t.names_[c] + " '" + cells[c] + "'",
                         "must be a number (or nan)");
      }
      t.columns_[c].push_back(v);
    }
    ++t.rows_;
  }
  if (t.names_.empty()) throw InputError(path, "(empty)", "must start with a header line of column names");
  return t;
}

bool CsvTable::has(const std::string& column) const {
  for (const auto& n : names_) {
    if (n == column) return true;
  }
  return false;
}

const std::vector<double>& CsvTable::column(const std::string& name) const {
  for (std::size_t c = 0; c < names_.size(); ++c) {
    if (names_[c] == name) return columns_[c];
  }
  throw InputError(path_, "(no column " + name + ")", "must have a column named " + name);
}

}  // namespace intrude

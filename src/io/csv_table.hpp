#pragma once
// A numeric CSV file with a header line, read into named columns. Errors name the file and
// the line (InputError, key = the file's path).
#include <string>
#include <vector>

namespace intrude {

class CsvTable {
 public:
  static CsvTable read(const std::string& path);
  static CsvTable parse(const std::string& text, const std::string& path);

  bool has(const std::string& column) const;
  // Throws InputError naming the file when the column is absent.
  const std::vector<double>& column(const std::string& name) const;
  std::size_t rows() const { return rows_; }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  std::vector<std::string> names_;
  std::vector<std::vector<double>> columns_;
  std::size_t rows_ = 0;
};

}  // namespace intrude

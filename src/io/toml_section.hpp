#pragma once
// Strict reading of one TOML table: every key read is recorded, finish() rejects the rest
// (suggesting the nearest known key), and each getter names the full dotted key in its error.
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include <toml++/toml.h>

#include "core/vec3.hpp"

namespace intrude {

class TomlSection {
 public:
  TomlSection(const toml::table& table, std::string path);

  std::string path_of(std::string_view key) const;
  bool has(std::string_view key) const;

  std::optional<double> optional_number(std::string_view key);
  double number(std::string_view key);
  double number_or(std::string_view key, double fallback);
  std::optional<bool> optional_boolean(std::string_view key);
  bool boolean_or(std::string_view key, bool fallback);
  std::optional<std::string> optional_string(std::string_view key);
  std::string string_or(std::string_view key, std::string fallback);
  std::optional<std::vector<double>> optional_numbers(std::string_view key);
  // An array of arrays of numbers (a table's rows), e.g. [[0.0, 1.0], [0.5, 2.0]].
  std::optional<std::vector<std::vector<double>>> optional_rows(std::string_view key);
  std::optional<Vec3> optional_vec3(std::string_view key);
  Vec3 vec3(std::string_view key);
  Vec3 vec3_or(std::string_view key, const Vec3& fallback);
  std::optional<TomlSection> optional_table(std::string_view key);
  std::vector<TomlSection> array_of_tables(std::string_view key);

  // Throws InputError for the first key that no getter asked for.
  void finish() const;

 private:
  const toml::node* lookup(std::string_view key);

  const toml::table* table_;
  std::string path_;
  std::set<std::string, std::less<>> known_;
};

// Range checks that throw InputError naming the key.
double require_positive(const std::string& key, double value, std::string_view unit);
double require_non_negative(const std::string& key, double value, std::string_view unit);
double require_in_range(const std::string& key, double value, double lo, double hi, std::string_view what);

// The candidate closest to `word` by edit distance, if it is close enough to be a likely typo.
std::optional<std::string> nearest_key(std::string_view word, const std::vector<std::string>& candidates);

// Parses a TOML file; a syntax error becomes an InputError naming the file and line.
toml::table parse_toml_file(const std::string& path);

// A scenario's own files (intruder.trajectory_file, intruder.mesh_file), where relative, made
// relative to the scenario file's folder (CONTRACTS.md), as every command that reads a scenario
// must see them.
void resolve_scenario_files(toml::table& scenario, const std::string& scenario_path);

}  // namespace intrude

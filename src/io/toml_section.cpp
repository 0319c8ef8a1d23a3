#include "io/toml_section.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/error.hpp"

namespace intrude {

namespace {

std::string describe(const toml::node& node) {
  std::ostringstream out;
  if (node.is_string()) out << '"' << node.as_string()->get() << '"';
  else if (node.is_table()) out << "(a table)";
  else if (node.is_array_of_tables()) out << "(an array of tables)";
  else node.visit([&out](const auto& value) { out << value; });
  // toml++ prints long arrays over several lines; a message is one line.
  std::string s;
  for (char c : out.str()) {
    const bool space = c == ' ' || c == '\n' || c == '\r' || c == '\t';
    if (space && (s.empty() || s.back() == ' ' || s.back() == '[')) continue;
    if (c == ']' && !s.empty() && s.back() == ' ') s.pop_back();
    s += space ? ' ' : c;
  }
  if (s.size() > 60) s = s.substr(0, 57) + "...";
  return s;
}

std::string format_number(double v) { return fmt::format("{:g}", v); }

}  // namespace

TomlSection::TomlSection(const toml::table& table, std::string path) : table_(&table), path_(std::move(path)) {}

std::string TomlSection::path_of(std::string_view key) const {
  return path_.empty() ? std::string(key) : path_ + "." + std::string(key);
}

bool TomlSection::has(std::string_view key) const { return table_->contains(key); }

const toml::node* TomlSection::lookup(std::string_view key) {
  known_.emplace(key);
  return table_->get(key);
}

std::optional<double> TomlSection::optional_number(std::string_view key) {
  const toml::node* node = lookup(key);
  if (!node) return std::nullopt;
  double value = 0.0;
  if (auto i = node->as_integer()) value = static_cast<double>(i->get());
  else if (auto f = node->as_floating_point()) value = f->get();
  else throw InputError(path_of(key), describe(*node), "must be a number");
  if (!std::isfinite(value)) throw InputError(path_of(key), describe(*node), "must be a finite number");
  return value;
}

double TomlSection::number(std::string_view key) {
  auto v = optional_number(key);
  if (!v) throw InputError(path_of(key), "(missing)", "is required: a number");
  return *v;
}

double TomlSection::number_or(std::string_view key, double fallback) { return optional_number(key).value_or(fallback); }

std::optional<bool> TomlSection::optional_boolean(std::string_view key) {
  const toml::node* node = lookup(key);
  if (!node) return std::nullopt;
  if (auto b = node->as_boolean()) return b->get();
  throw InputError(path_of(key), describe(*node), "must be true or false");
}

bool TomlSection::boolean_or(std::string_view key, bool fallback) { return optional_boolean(key).value_or(fallback); }

std::optional<std::string> TomlSection::optional_string(std::string_view key) {
  const toml::node* node = lookup(key);
  if (!node) return std::nullopt;
  if (auto s = node->as_string()) return s->get();
  throw InputError(path_of(key), describe(*node), "must be a string");
}

std::string TomlSection::string_or(std::string_view key, std::string fallback) {
  return optional_string(key).value_or(std::move(fallback));
}

std::optional<std::vector<double>> TomlSection::optional_numbers(std::string_view key) {
  const toml::node* node = lookup(key);
  if (!node) return std::nullopt;
  const toml::array* array = node->as_array();
  if (!array) throw InputError(path_of(key), describe(*node), "must be an array of numbers, e.g. [0.5, 1.0]");
  std::vector<double> out;
  for (const toml::node& e : *array) {
    if (auto i = e.as_integer()) out.push_back(static_cast<double>(i->get()));
    else if (auto f = e.as_floating_point()) out.push_back(f->get());
    else throw InputError(path_of(key), describe(*node), "must be an array of numbers, e.g. [0.5, 1.0]");
    if (!std::isfinite(out.back())) throw InputError(path_of(key), describe(*node), "must hold finite numbers");
  }
  return out;
}

std::optional<std::vector<std::vector<double>>> TomlSection::optional_rows(std::string_view key) {
  const toml::node* node = lookup(key);
  if (!node) return std::nullopt;
  const char* allowed = "must be an array of rows of numbers, e.g. [[0.0, 0.0, 0.0, -0.1], [0.5, 0.1, 0.0, 0.0]]";
  const toml::array* array = node->as_array();
  if (!array) throw InputError(path_of(key), describe(*node), allowed);
  std::vector<std::vector<double>> rows;
  for (const toml::node& row : *array) {
    const toml::array* cells = row.as_array();
    if (!cells) throw InputError(path_of(key), fmt::format("row {}: {}", rows.size() + 1, describe(row)), allowed);
    std::vector<double>& out = rows.emplace_back();
    for (const toml::node& e : *cells) {
      if (auto i = e.as_integer()) out.push_back(static_cast<double>(i->get()));
      else if (auto f = e.as_floating_point()) out.push_back(f->get());
      else throw InputError(path_of(key), fmt::format("row {}: {}", rows.size(), describe(row)), allowed);
    }
  }
  return rows;
}

std::optional<Vec3> TomlSection::optional_vec3(std::string_view key) {
  const toml::node* node = lookup(key);
  if (!node) return std::nullopt;
  const toml::array* array = node->as_array();
  if (!array || array->size() != 3) throw InputError(path_of(key), describe(*node), "must be an array of 3 numbers");
  double c[3];
  for (std::size_t k = 0; k < 3; ++k) {
    const toml::node& e = *array->get(k);
    if (auto i = e.as_integer()) c[k] = static_cast<double>(i->get());
    else if (auto f = e.as_floating_point()) c[k] = f->get();
    else throw InputError(path_of(key), describe(*node), "must be an array of 3 numbers");
    if (!std::isfinite(c[k])) throw InputError(path_of(key), describe(*node), "must hold finite numbers");
  }
  return Vec3{c[0], c[1], c[2]};
}

Vec3 TomlSection::vec3(std::string_view key) {
  auto v = optional_vec3(key);
  if (!v) throw InputError(path_of(key), "(missing)", "is required: an array of 3 numbers");
  return *v;
}

Vec3 TomlSection::vec3_or(std::string_view key, const Vec3& fallback) { return optional_vec3(key).value_or(fallback); }

std::optional<TomlSection> TomlSection::optional_table(std::string_view key) {
  const toml::node* node = lookup(key);
  if (!node) return std::nullopt;
  if (auto t = node->as_table()) return TomlSection(*t, path_of(key));
  throw InputError(path_of(key), describe(*node), "must be a table ([" + path_of(key) + "])");
}

std::vector<TomlSection> TomlSection::array_of_tables(std::string_view key) {
  const toml::node* node = lookup(key);
  std::vector<TomlSection> out;
  if (!node) return out;
  const toml::array* array = node->as_array();
  if (!array || !array->is_array_of_tables()) {
    throw InputError(path_of(key), describe(*node), "must be an array of tables ([[" + path_of(key) + "]])");
  }
  for (std::size_t k = 0; k < array->size(); ++k) {
    out.emplace_back(*array->get(k)->as_table(), path_of(key) + "[" + std::to_string(k) + "]");
  }
  return out;
}

void TomlSection::finish() const {
  std::vector<std::string> candidates(known_.begin(), known_.end());
  for (const auto& [key, node] : *table_) {
    if (known_.count(key.str())) continue;
    std::string allowed = "unknown key";
    if (auto near = nearest_key(key.str(), candidates)) allowed += "; did you mean '" + path_of(*near) + "'?";
    else {
      allowed += "; allowed here:";
      for (const auto& c : candidates) allowed += " " + c;
    }
    throw InputError(path_of(key.str()), describe(node), allowed);
  }
}

double require_positive(const std::string& key, double value, std::string_view unit) {
  if (!(value > 0.0)) throw InputError(key, format_number(value), fmt::format("must be > 0 ({})", unit));
  return value;
}

double require_non_negative(const std::string& key, double value, std::string_view unit) {
  if (!(value >= 0.0)) throw InputError(key, format_number(value), fmt::format("must be >= 0 ({})", unit));
  return value;
}

double require_in_range(const std::string& key, double value, double lo, double hi, std::string_view what) {
  if (!(value >= lo && value <= hi)) {
    throw InputError(key, format_number(value), fmt::format("must be in [{:g}, {:g}] ({})", lo, hi, what));
  }
  return value;
}

std::optional<std::string> nearest_key(std::string_view word, const std::vector<std::string>& candidates) {
  auto distance = [](std::string_view a, std::string_view b) {
    std::vector<std::size_t> row(b.size() + 1);
    for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
    for (std::size_t i = 1; i <= a.size(); ++i) {
      std::size_t diagonal = row[0];
      row[0] = i;
      for (std::size_t j = 1; j <= b.size(); ++j) {
        const std::size_t above = row[j];
        row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
        diagonal = above;
      }
    }
    return row[b.size()];
  };
  std::optional<std::string> best;
  std::size_t best_distance = std::max<std::size_t>(2, word.size() / 3) + 1;
  for (const auto& c : candidates) {
    const std::size_t d = distance(word, c);
    if (d < best_distance) { best_distance = d; best = c; }
  }
  return best;
}

toml::table parse_toml_file(const std::string& path) {
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (!std::filesystem::exists(status)) {
    throw InputError(path, "(missing)", "cannot be read: " + (ec ? ec.message() : std::string("no such file")));
  }
  if (std::filesystem::is_directory(status)) throw InputError(path, "(a folder)", "must be a TOML file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "(unreadable)", std::string("cannot be read: ") + std::strerror(errno));
  const std::string text((std::istreambuf_iterator<char>(in)), {});
  try {
    return toml::parse(text, path);
  } catch (const toml::parse_error& e) {
    const auto& where = e.source().begin;
    throw InputError(path, fmt::format("line {}, column {}", where.line, where.column),
                     std::string("is not valid TOML: ") + std::string(e.description()));
  }
}

void resolve_scenario_files(toml::table& scenario, const std::string& scenario_path) {
  auto* intruder = scenario["intruder"].as_table();
  if (!intruder) return;
  for (const char* key : {"trajectory_file", "mesh_file"}) {
    if (auto* file = intruder->get_as<std::string>(key)) {
      const std::filesystem::path given(file->get());
      if (given.is_relative()) *file = (std::filesystem::path(scenario_path).parent_path() / given).lexically_normal().string();
    }
  }
}

}  // namespace intrude

// libFuzzer target: bytes as TOML text through the scenario and impact-spec parsers with all
// their validation, and the first line as a --set override. Bad input may only end in a TOML
// syntax error or an InputError; any other exception, crash or sanitizer report is a bug.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include <toml++/toml.h>

#include "core/error.hpp"
#include "io/impact_spec.hpp"
#include "io/scenario.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  toml::table table;
  try {
    table = toml::parse(text);
  } catch (const toml::parse_error&) {
    return 0;
  }
  try {
    (void)intrude::parse_scenario(table);
  } catch (const intrude::InputError&) {
  }
  try {
    (void)intrude::parse_impact_spec(table);
  } catch (const intrude::InputError&) {
  }
  // The first line as `--set KEY=VALUE` (a comment line such as "#x=1" leaves the table alone).
  const std::string first_line(text.substr(0, text.find('\n')));
  try {
    intrude::apply_override(table, first_line);
    (void)intrude::parse_scenario(table);
  } catch (const intrude::InputError&) {
  }
  return 0;
}

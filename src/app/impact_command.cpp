#include "app/impact_command.hpp"

#include "app/impact_json.hpp"
#include "io/impact_spec.hpp"
#include "io/toml_section.hpp"
#include "protocol/impact.hpp"

namespace intrude {

nlohmann::json run_impact_file(const std::string& spec_path) {
  const toml::table table = parse_toml_file(spec_path);
  return impact_result_json(run_impact(parse_impact_spec(table)));
}

}  // namespace intrude

#pragma once
// Use case: read an impact spec file, run the experiment, return the JSON result.
#include <string>

#include <nlohmann/json.hpp>

namespace intrude {

// Throws InputError for a bad file or spec.
nlohmann::json run_impact_file(const std::string& spec_path);

}  // namespace intrude

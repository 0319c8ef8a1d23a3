#pragma once
// The impact experiment's result as the JSON object of CONTRACTS.md.
#include <nlohmann/json.hpp>

#include "protocol/impact.hpp"

namespace intrude {

nlohmann::json impact_result_json(const ImpactResult& result);

}  // namespace intrude

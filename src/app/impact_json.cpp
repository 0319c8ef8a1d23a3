#include "app/impact_json.hpp"

namespace intrude {

namespace {
nlohmann::json vec(const Vec3& v) { return nlohmann::json::array({v.x, v.y, v.z}); }
nlohmann::json optional_number(const std::optional<double>& v) { return v ? nlohmann::json(*v) : nlohmann::json(nullptr); }
}  // namespace

nlohmann::json impact_result_json(const ImpactResult& r) {
  nlohmann::json spheres = nlohmann::json::array();
  for (const auto& s : r.spheres) spheres.push_back({{"velocity", vec(s.velocity)}, {"angular_velocity", vec(s.angular_velocity)}});
  return {{"contact_duration_s", r.contact_duration_s},
          {"max_overlap_m", r.max_overlap_m},
          {"max_normal_force_N", r.max_normal_force_N},
          {"normal_restitution", optional_number(r.normal_restitution)},
          {"tangential_restitution", optional_number(r.tangential_restitution)},
          {"spheres", spheres},
          {"timestep_s", r.timestep_s},
          {"contact_time_estimate_s", r.contact_time_estimate_s},
          {"steps", r.steps}};
}

}  // namespace intrude

#include "app/model_json.hpp"

#include <cmath>
#include <fstream>
#include <limits>

#include "core/build_info.hpp"
#include "core/error.hpp"

namespace intrude {

namespace {

using nlohmann::json;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

json number_or_null(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }
json estimate_json(const Estimate& e) { return {{"value", number_or_null(e.value)}, {"uncertainty", number_or_null(e.uncertainty)}}; }

// The model file's reader: every key named with its path when it is missing or wrong.
struct ModelReader {
  std::string file;
  const json& at(const json& parent, const std::string& section, const char* key) const {
    if (!parent.is_object() || !parent.contains(key)) throw InputError(file + " " + section + key, "(missing)", "must be a model written by intrude fit");
    return parent[key];
  }
  double number(const json& parent, const std::string& section, const char* key, bool positive) const {
    const json& v = at(parent, section, key);
    if (!v.is_number() || !std::isfinite(v.get<double>()) || (positive && !(v.get<double>() > 0.0))) {
      throw InputError(file + " " + section + key, v.dump(), positive ? "must be a number > 0" : "must be a number");
    }
    return v.get<double>();
  }
  Estimate estimate(const json& constants, const char* key, bool positive) const {
    const json& e = at(constants, "constants.", key);
    const std::string section = std::string("constants.") + key + ".";
    Estimate out{number(e, section, "value", positive), kNaN};
    const json& u = at(e, section, "uncertainty");
    if (u.is_null()) return out;
    if (!u.is_number() || !(u.get<double>() >= 0.0)) throw InputError(file + " " + section + "uncertainty", u.dump(), "must be a number >= 0 or null");
    out.uncertainty = u.get<double>();
    return out;
  }
};

}  // namespace

json model_to_json(const IntrusionModel& m, const std::vector<ModelSource>& sources) {
  const ModelConstants& c = m.constants;
  json src = json::array();
  for (const ModelSource& s : sources) src.push_back({{"dir", s.dir}, {"fingerprint", s.fingerprint}, {"commit", s.commit}});
  const BuildInfo& build = build_info();
  return {
      {"model", "rod: F_z max(1, (t~_c / t~)^m) + impact transient; sphere, cone: RFT with zeta from alpha"},
      {"version", build.version},
      {"commit", build.commit},
      {"grains", {{"friction", m.grains.friction}, {"density_kg_m3", m.grains.density_kg_m3}, {"diameter_m", m.grains.diameter_m}}},
      {"constants",
       {{"alpha", estimate_json(c.alpha)},
        {"crossover_t_tilde", estimate_json(c.crossover_t_tilde)},
        {"collapse_exponent", estimate_json(c.collapse_exponent)},
        {"peak_prefactor", estimate_json(c.peak_prefactor)},
        {"peak_exponent", estimate_json(c.peak_exponent)},
        {"peak_exponent_assumed", c.peak_exponent_assumed},
        {"peak_depth_m", estimate_json(c.peak_depth_m)},
        {"decay_length_m", estimate_json(c.decay_length_m)}}},
      {"valid_range",
       {{"speed_m_s", {m.range.speed_min_m_s, m.range.speed_max_m_s}},
        {"diameter_m", {m.range.diameter_min_m, m.range.diameter_max_m}},
        {"gravity_m_s2", {m.range.gravity_min_m_s2, m.range.gravity_max_m_s2}},
        {"max_depth_m", m.range.max_depth_m},
        {"shapes_fitted", {"rod"}}}},
      {"sources", src},
  };
}

IntrusionModel read_model(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw InputError("MODEL.json", path.string(), "must be a readable model file written by intrude fit");
  json j;
  try {
    j = json::parse(in);
  } catch (const json::parse_error&) {
    throw InputError("MODEL.json", path.string(), "is not valid JSON (write it with intrude fit)");
  }
  const ModelReader r{path.string()};
  IntrusionModel m;
  const json& g = r.at(j, "", "grains");
  m.grains = {r.number(g, "grains.", "friction", true), r.number(g, "grains.", "density_kg_m3", true),
              r.number(g, "grains.", "diameter_m", true)};
  const json& c = r.at(j, "", "constants");
  ModelConstants& k = m.constants;
  k.alpha = r.estimate(c, "alpha", true);
  k.crossover_t_tilde = r.estimate(c, "crossover_t_tilde", true);
  k.collapse_exponent = r.estimate(c, "collapse_exponent", false);
  k.peak_prefactor = r.estimate(c, "peak_prefactor", false);
  k.peak_exponent = r.estimate(c, "peak_exponent", false);
  k.peak_depth_m = r.estimate(c, "peak_depth_m", true);
  k.decay_length_m = r.estimate(c, "decay_length_m", true);
  const json& assumed = r.at(c, "constants.", "peak_exponent_assumed");
  if (!assumed.is_boolean()) throw InputError(path.string() + " constants.peak_exponent_assumed", assumed.dump(), "must be true or false");
  k.peak_exponent_assumed = assumed.get<bool>();
  const json& v = r.at(j, "", "valid_range");
  auto pair = [&](const char* key, double& lo, double& hi) {
    const json& p = r.at(v, "valid_range.", key);
    if (!p.is_array() || p.size() != 2 || !p[0].is_number() || !p[1].is_number() || !(p[0].get<double>() <= p[1].get<double>())) {
      throw InputError(path.string() + " valid_range." + key, p.dump(), "must be [low, high] with low <= high");
    }
    lo = p[0].get<double>(), hi = p[1].get<double>();
  };
  pair("speed_m_s", m.range.speed_min_m_s, m.range.speed_max_m_s);
  pair("diameter_m", m.range.diameter_min_m, m.range.diameter_max_m);
  pair("gravity_m_s2", m.range.gravity_min_m_s2, m.range.gravity_max_m_s2);
  m.range.max_depth_m = r.number(v, "valid_range.", "max_depth_m", true);
  return m;
}

}  // namespace intrude

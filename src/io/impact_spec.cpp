#include "io/impact_spec.hpp"

#include "core/error.hpp"
#include "io/toml_section.hpp"

namespace intrude {

namespace {

std::optional<Material> read_material(TomlSection& s) {
  const auto e = s.optional_number("young_modulus");
  const auto nu = s.optional_number("poisson_ratio");
  if (!e && !nu) return std::nullopt;
  if (!e) throw InputError(s.path_of("young_modulus"), "(missing)", "is required when poisson_ratio is given (Pa)");
  if (!nu) throw InputError(s.path_of("poisson_ratio"), "(missing)", "is required when young_modulus is given");
  require_positive(s.path_of("young_modulus"), *e, "Pa");
  require_in_range(s.path_of("poisson_ratio"), *nu, -0.999, 0.5, "Poisson's ratio");
  return Material{*e, *nu};
}

ImpactContactSpec read_contact(TomlSection& s) {
  ImpactContactSpec c;
  const std::string law = s.string_or("law", "hertz-mindlin");
  if (law == "hertz-mindlin") c.law = ContactLawKind::hertz_mindlin;
  else if (law == "hertz-history") c.law = ContactLawKind::hertz_history;
  else throw InputError(s.path_of("law"), '"' + law + '"', "must be \"hertz-mindlin\" or \"hertz-history\"");
  c.friction = require_non_negative(s.path_of("friction"), s.number_or("friction", 0.0), "Coulomb coefficient");
  c.no_attraction = s.boolean_or("no_attraction", false);
  if (c.law == ContactLawKind::hertz_mindlin) {
    c.restitution = s.number_or("restitution", 1.0);
    if (!(c.restitution > 0.0 && c.restitution <= 1.0)) {
      throw InputError(s.path_of("restitution"), std::to_string(c.restitution), "must be in (0, 1]");
    }
    c.tangential_damping_ratio = require_non_negative(s.path_of("tangential_damping_ratio"),
                                                      s.number_or("tangential_damping_ratio", 0.5), "eta_t / eta_n");
  } else {
    c.kn = require_positive(s.path_of("kn"), s.number("kn"), "Pa");
    c.kt = require_non_negative(s.path_of("kt"), s.number_or("kt", 2.0 / 7.0 * c.kn), "Pa");
    c.gamma_n = require_non_negative(s.path_of("gamma_n"), s.number_or("gamma_n", 0.0), "1/(s m)");
    c.gamma_t = require_non_negative(s.path_of("gamma_t"), s.number_or("gamma_t", 0.5 * c.gamma_n), "1/(s m)");
  }
  s.finish();
  return c;
}

}  // namespace

ImpactSpec parse_impact_spec(const toml::table& table) {
  TomlSection root(table, "");
  ImpactSpec spec;
  spec.timestep_s = root.optional_number("timestep");
  if (spec.timestep_s) require_positive("timestep", *spec.timestep_s, "s");
  spec.duration_s = root.optional_number("duration");
  if (spec.duration_s) require_positive("duration", *spec.duration_s, "s");

  auto contact = root.optional_table("contact");
  if (!contact) throw InputError("contact", "(missing)", "a [contact] table is required");
  spec.contact = read_contact(*contact);

  for (auto& s : root.array_of_tables("sphere")) {
    ImpactSphereSpec sphere;
    sphere.radius = require_positive(s.path_of("radius"), s.number("radius"), "m");
    sphere.density = require_positive(s.path_of("density"), s.number("density"), "kg/m^3");
    sphere.material = read_material(s);
    if (spec.contact.law == ContactLawKind::hertz_mindlin && !sphere.material) {
      throw InputError(s.path_of("young_modulus"), "(missing)",
                       "hertz-mindlin needs young_modulus (Pa) and poisson_ratio for every sphere");
    }
    sphere.position = s.vec3("position");
    sphere.velocity = s.vec3_or("velocity", {});
    sphere.angular_velocity = s.vec3_or("angular_velocity", {});
    s.finish();
    spec.spheres.push_back(sphere);
  }
  if (spec.spheres.empty() || spec.spheres.size() > 2) {
    throw InputError("sphere", std::to_string(spec.spheres.size()) + " given", "one or two [[sphere]] tables are required");
  }

  if (auto p = root.optional_table("plane")) {
    ImpactPlaneSpec plane;
    plane.point = p->vec3_or("point", {});
    plane.normal = p->vec3_or("normal", {0.0, 0.0, 1.0});
    if (norm(plane.normal) == 0.0) throw InputError(p->path_of("normal"), "[0, 0, 0]", "must be a non-zero vector");
    plane.normal = plane.normal * (1.0 / norm(plane.normal));
    plane.material = read_material(*p);
    p->finish();
    for (std::size_t k = 0; k < spec.spheres.size(); ++k) {
      if (dot(spec.spheres[k].position - plane.point, plane.normal) <= 0.0) {
        throw InputError("sphere[" + std::to_string(k) + "].position", "behind the plane",
                         "every sphere centre must lie on the side the plane's normal points to");
      }
    }
    spec.plane = plane;
  }
  if (spec.spheres.size() == 1 && !spec.plane) {
    throw InputError("plane", "(missing)", "one sphere needs a [plane] to hit (or give two [[sphere]] tables)");
  }
  root.finish();
  return spec;
}

}  // namespace intrude

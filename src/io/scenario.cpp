#include "io/scenario.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <tuple>

#include "core/error.hpp"
#include "geometry/angles.hpp"
#include "io/path_table.hpp"
#include "io/stl_reader.hpp"
#include "io/toml_section.hpp"

namespace intrude {

namespace {

std::string g(double v) { return fmt::format("{:g}", v); }

GrainSpec read_grains(TomlSection s) {
  GrainSpec out;
  out.diameter_m = require_positive(s.path_of("diameter"), s.number_or("diameter", out.diameter_m), "m");
  out.polydispersity = require_in_range(s.path_of("polydispersity"), s.number_or("polydispersity", out.polydispersity),
                                        0.0, 1.0, "full relative width of the size spread; 1 gives a size ratio of 3");
  out.density_kg_m3 = require_positive(s.path_of("density"), s.number_or("density", out.density_kg_m3), "kg/m^3");
  s.finish();
  return out;
}

ContactSpec read_contact(TomlSection s) {
  ContactSpec c;
  const std::string law = s.string_or("law", "hertz-history");
  if (law == "hertz-history") c.law = ContactLawKind::hertz_history;
  else if (law == "hertz-mindlin") c.law = ContactLawKind::hertz_mindlin;
  else throw InputError(s.path_of("law"), '"' + law + '"', "must be \"hertz-history\" or \"hertz-mindlin\"");
  c.friction = require_non_negative(s.path_of("friction"), s.number_or("friction", c.friction), "Coulomb coefficient");
  c.wall_friction = require_non_negative(s.path_of("wall_friction"), s.number_or("wall_friction", c.friction),
                                         "Coulomb coefficient against floor, walls and intruder");
  c.no_attraction = s.boolean_or("no_attraction", false);
  if (c.law == ContactLawKind::hertz_history) {
    c.kn_pa = require_positive(s.path_of("kn"), s.number_or("kn", c.kn_pa), "Pa");
    c.kt_pa = require_non_negative(s.path_of("kt"), s.number_or("kt", 2.0 / 7.0 * c.kn_pa), "Pa");
    c.gamma_n = require_non_negative(s.path_of("gamma_n"), s.number_or("gamma_n", c.gamma_n), "1/(s m)");
    c.gamma_t = require_non_negative(s.path_of("gamma_t"), s.number_or("gamma_t", 0.5 * c.gamma_n), "1/(s m)");
  } else {
    c.young_modulus_pa = require_positive(s.path_of("young_modulus"), s.number("young_modulus"), "Pa");
    c.poisson_ratio = require_in_range(s.path_of("poisson_ratio"), s.number("poisson_ratio"), -0.999, 0.5, "Poisson's ratio");
    c.restitution = s.number_or("restitution", 0.8);
    if (!(c.restitution > 0.0 && c.restitution <= 1.0)) throw InputError(s.path_of("restitution"), g(c.restitution), "must be in (0, 1]");
    c.tangential_damping_ratio = require_non_negative(s.path_of("tangential_damping_ratio"),
                                                      s.number_or("tangential_damping_ratio", 0.5), "eta_t / eta_n");
  }
  s.finish();
  return c;
}

ContainerSpec read_container(TomlSection s) {
  ContainerSpec c;
  const std::string shape = s.string_or("shape", "box");
  if (shape == "box") c.shape = ContainerShape::box;
  else if (shape == "cylinder") c.shape = ContainerShape::cylinder;
  else throw InputError(s.path_of("shape"), '"' + shape + '"', "must be \"box\" or \"cylinder\"");
  if (c.shape == ContainerShape::box) {
    c.length_x_m = require_positive(s.path_of("length_x"), s.number_or("length_x", c.length_x_m), "m");
    c.length_y_m = require_positive(s.path_of("length_y"), s.number_or("length_y", c.length_x_m), "m");
    const std::string sides = s.string_or("sides", "periodic");
    if (sides != "periodic" && sides != "walls") {
      throw InputError(s.path_of("sides"), '"' + sides + '"', "must be \"periodic\" or \"walls\"");
    }
    c.periodic = sides == "periodic";
  } else {
    c.diameter_m = require_positive(s.path_of("diameter"), s.number_or("diameter", c.diameter_m), "m");
  }
  c.height_m = require_positive(s.path_of("height"), s.number_or("height", c.height_m), "m");
  s.finish();
  return c;
}

PreparationSpec read_preparation(TomlSection s) {
  PreparationSpec p;
  const std::string method = s.string_or("method", "rain");
  if (method == "rain") p.method = PreparationMethod::rain;
  else if (method == "lattice") p.method = PreparationMethod::lattice;
  else throw InputError(s.path_of("method"), '"' + method + '"', "must be \"rain\" or \"lattice\"");
  const bool rain = p.method == PreparationMethod::rain;
  // A key of the other method would be silently unused: refuse it.
  for (const char* key : {"rain_flux", "rain_fall_height", "rain_speed", "friction", "stiffness_factor", "timestep",
                          "stiffen_time", "quench_time", "relax_time"}) {
    if (!rain && s.has(key)) throw InputError(s.path_of(key), "(set)", "is used only with preparation.method = \"rain\"");
  }
  if (rain && s.has("insertion_packing")) {
    throw InputError(s.path_of("insertion_packing"), "(set)", "is used only with preparation.method = \"lattice\"");
  }
  p.bed_height_m = require_positive(s.path_of("bed_height"), s.number_or("bed_height", p.bed_height_m), "m");
  p.guess_packing = require_in_range(s.path_of("guess_packing"), s.number_or("guess_packing", p.guess_packing), 0.3, 0.74,
                                     "expected settled packing fraction");
  if (!rain) {
    p.insertion_packing = require_in_range(s.path_of("insertion_packing"), s.number_or("insertion_packing", p.insertion_packing),
                                           0.01, 0.45, "packing fraction of the loose fill the pour starts from");
  } else {
    p.rain_flux_m_s = require_in_range(s.path_of("rain_flux"), s.number_or("rain_flux", p.rain_flux_m_s), 1e-4, 1.0,
                                       "m/s: solid volume per bed area per time");
    p.rain_fall_height_m = require_in_range(s.path_of("rain_fall_height"), s.number_or("rain_fall_height", p.rain_fall_height_m),
                                            0.0, 1.0, "m: from the insertion layer's bottom to the growing surface");
    p.rain_speed_m_s = require_in_range(s.path_of("rain_speed"), s.number_or("rain_speed", p.rain_speed_m_s), 0.0, 10.0,
                                        "m/s downward at insertion");
    if (auto mu = s.optional_number("friction")) p.friction = require_non_negative(s.path_of("friction"), *mu, "Coulomb coefficient while raining");
    p.stiffness_factor = require_in_range(s.path_of("stiffness_factor"), s.number_or("stiffness_factor", p.stiffness_factor),
                                          1e-4, 1.0, "the contact stiffness while raining, as a fraction of the real one");
    if (auto dt = s.optional_number("timestep")) p.timestep_s = require_positive(s.path_of("timestep"), *dt, "s");
    p.stiffen_time_s = require_positive(s.path_of("stiffen_time"), s.number_or("stiffen_time", p.stiffen_time_s), "s");
    p.quench_time_s = require_non_negative(s.path_of("quench_time"), s.number_or("quench_time", p.quench_time_s), "s (0 = no quench)");
    if (auto t = s.optional_number("relax_time")) p.relax_time_s = require_positive(s.path_of("relax_time"), *t, "s");
    p.rest_speed_m_s = require_non_negative(s.path_of("rest_speed"), s.number_or("rest_speed", p.rest_speed_m_s),
                                            "m/s (0 = off; resting grains while the grains rain)");
    if (auto skin = s.optional_number("rain_skin")) {
      p.rain_skin_m = require_positive(s.path_of("rain_skin"), *skin, "m (the Verlet skin while the contacts are softened)");
    }
  }
  if (auto v = s.optional_number("settled_speed")) p.settled_speed_m_s = require_positive(s.path_of("settled_speed"), *v, "m/s (rms grain speed)");
  p.max_time_s = require_positive(s.path_of("max_time"), s.number_or("max_time", p.max_time_s), "s");
  p.bed_file = s.string_or("bed_file", "");
  if (auto copies = s.optional_numbers("replicate")) {
    const bool whole = copies->size() == 2 && std::all_of(copies->begin(), copies->end(), [](double c) {
      return c >= 1.0 && c <= 64.0 && c == std::floor(c);
    });
    if (!whole || p.bed_file.empty()) {
      throw InputError(s.path_of("replicate"), fmt::format("[{}]", fmt::join(*copies, ", ")),
                       p.bed_file.empty() ? "needs preparation.bed_file (it copies that bed)"
                                          : "must be [nx, ny], whole numbers in [1, 64]");
    }
    p.replicate_x = static_cast<int>((*copies)[0]);
    p.replicate_y = static_cast<int>((*copies)[1]);
  }
  s.finish();
  return p;
}

// How far the intruder reaches from its reference point (Body::origin) across the motion: a
// plate's half diagonal, a rod's or a sphere's radius.
double turning_reach_m(const IntruderSpec& in) {
  if (in.shape == IntruderShape::mesh) return in.mesh->reach_m();
  if (in.shape == IntruderShape::plate) {
    return 0.5 * std::sqrt(in.length_m * in.length_m + in.width_m * in.width_m + in.thickness_m * in.thickness_m);
  }
  return 0.5 * in.diameter_m;
}

// intruder.mode = "path": one of intruder.path (rows), intruder.trajectory_file (CSV) or
// intruder.velocity with intruder.duration (docs/motion.md).
void read_path(TomlSection& s, IntruderSpec& in) {
  for (const char* key : {"speeds", "max_depth", "max_depths", "timesteps", "realization_depth", "direction_deg", "mass", "density",
                          "forces", "guided", "max_time"}) {
    if (s.has(key)) throw InputError(s.path_of(key), "(set)", "is not read in path mode (the path gives the motion and its duration)");
  }
  if (in.shape == IntruderShape::cone) {
    throw InputError(s.path_of("mode"), "\"path\"", "moves a rod, a sphere or a plate (a cone, endless and widening upwards, has no footprint to keep inside the container)");
  }
  const int given = static_cast<int>(s.has("path")) + static_cast<int>(s.has("trajectory_file")) + static_cast<int>(s.has("velocity"));
  if (given != 1) {
    throw InputError(s.path_of("path"), given == 0 ? "(missing)" : "(more than one way)",
                     "path mode needs exactly one of intruder.path (rows [t, vx, vy, vz(, wx, wy, wz)]), intruder.trajectory_file (a CSV "
                     "file) or intruder.velocity with intruder.duration (constant)");
  }
  if (!s.has("velocity")) {
    for (const char* key : {"angular_velocity", "duration"}) {
      if (s.has(key)) throw InputError(s.path_of(key), "(set)", "goes with intruder.velocity (a path table gives its own)");
    }
  }
  if (auto rows = s.optional_rows("path")) {
    in.path = path_from_rows(*rows, s.path_of("path"));
  } else if (auto file = s.optional_string("trajectory_file")) {
    in.path = read_path_file(*file);
  } else {
    const Vec3 v = s.vec3("velocity");
    const Vec3 w = s.vec3_or("angular_velocity", {});
    if (!s.has("duration")) throw InputError(s.path_of("duration"), "(missing)", "a constant intruder.velocity needs intruder.duration (s)");
    const double duration = require_in_range(s.path_of("duration"), s.number("duration"), 0.0, kMaxPathDuration_s, "s");
    if (!(duration > 0.0)) throw InputError(s.path_of("duration"), g(duration), "must be > 0 s");
    in.path = {{0.0, v, w}, {duration, v, w}};
  }
  const std::string where = s.has("trajectory_file") ? s.string_or("trajectory_file", "") : s.path_of(s.has("path") ? "path" : "angular_velocity");
  for (std::size_t k = 0; k < in.path.size(); ++k) {
    const Vec3& w = in.path[k].angular_velocity_rad_s;
    if (in.shape == IntruderShape::rod && (w.x != 0.0 || w.y != 0.0 || (in.tilt_deg != 0.0 && w.z != 0.0))) {
      throw InputError(where, fmt::format("row {}: angular velocity [{:g}, {:g}, {:g}] rad/s", k + 1, w.x, w.y, w.z),
                       "a rod turns about its own axis (z) only: its x and y components must be 0");
    }
  }
  const BodyPath path(in.path);
  in.sample_interval_s = require_positive(s.path_of("sample_interval"), s.number_or("sample_interval", 1e-4), "s");
  if (in.sample_interval_s > path.duration_s()) {
    throw InputError(s.path_of("sample_interval"), g(in.sample_interval_s), fmt::format("must be at most the path's duration ({:g} s)", path.duration_s()));
  }
  const double nominal = path.peak_speed_m_s() + path.peak_angular_speed_rad_s() * turning_reach_m(in);
  if (!(nominal > 0.0)) throw InputError(where, "(no motion)", "the path must move the intruder somewhere: every velocity is 0");
  in.speeds_m_s = {nominal};
  // The deepest the lowest point goes below its start (a turning plate's corners dip by at most
  // its half diagonal times the angle turned): the floor and container checks read it as max_depth.
  const double turned_rad = path.peak_angular_speed_rad_s() * path.duration_s();
  const double dip = in.shape == IntruderShape::plate ? turning_reach_m(in) * std::min(1.0, turned_rad) : 0.0;
  in.max_depth_m = std::max(-path.extent().low.z + dip - in.start_gap_m, 0.0);
}

// intruder.mode and the keys of the two dynamic modes (docs/scenario.md).
void read_intruder_motion(TomlSection& s, IntruderSpec& in) {
  // A trajectory file replaces the speeds and the direction (CONTRACTS.md): it makes a path.
  const std::string mode = s.string_or("mode", s.has("trajectory_file") ? "path" : "constant-speed");
  if (mode == "constant-speed") in.mode = IntruderMode::constant_speed;
  else if (mode == "free-flight") in.mode = IntruderMode::free_flight;
  else if (mode == "constant-force") in.mode = IntruderMode::constant_force;
  else if (mode == "path") in.mode = IntruderMode::path;
  else throw InputError(s.path_of("mode"), '"' + mode + '"', "must be \"constant-speed\", \"free-flight\", \"constant-force\" or \"path\"");
  if (in.dynamic() && in.shape == IntruderShape::plate) {
    throw InputError(s.path_of("mode"), '"' + mode + '"', "a plate is driven at constant speed or along a path only (intruder.mode = \"constant-speed\" or \"path\")");
  }
  if (in.prescribed_path()) {
    read_path(s, in);
    return;
  }
  for (const char* key : {"path", "trajectory_file", "velocity", "duration"}) {
    if (s.has(key)) throw InputError(s.path_of(key), "(set)", "is for intruder.mode = \"path\" only");
  }
  const char* dynamic_keys[] = {"mass", "density", "forces", "guided", "max_time", "sample_interval"};
  if (!in.dynamic()) {
    for (const char* key : dynamic_keys) {
      if (s.has(key)) throw InputError(s.path_of(key), "(set)", "is for intruder.mode = \"free-flight\" or \"constant-force\" only");
    }
    // A constant spin while driven at each speed (CONTRACTS.md): a rod about its own axis.
    in.spin_rad_s = s.vec3_or("angular_velocity", {});
    const Vec3& w = in.spin_rad_s;
    if (!std::isfinite(w.x) || !std::isfinite(w.y) || !std::isfinite(w.z)) {
      throw InputError(s.path_of("angular_velocity"), fmt::format("[{:g}, {:g}, {:g}]", w.x, w.y, w.z), "must be finite (rad/s)");
    }
    if (in.tilt_deg != 0.0 && !(w == Vec3{})) {
      throw InputError(s.path_of("angular_velocity"), fmt::format("[{:g}, {:g}, {:g}]", w.x, w.y, w.z), "a tilted rod does not spin (yet): give [0, 0, 0]");
    }
    if ((in.shape == IntruderShape::rod || in.shape == IntruderShape::cone) && (w.x != 0.0 || w.y != 0.0)) {
      throw InputError(s.path_of("angular_velocity"), fmt::format("[{:g}, {:g}, {:g}]", w.x, w.y, w.z),
                       "a rod or a cone turns about its own axis (z) only: its x and y components must be 0 (rad/s)");
    }
    return;
  }
  if (s.has("angular_velocity")) {
    throw InputError(s.path_of("angular_velocity"), "(set)", "is for intruder.mode = \"constant-speed\" or \"path\" (the grains turn a free sphere)");
  }
  const std::optional<double> mass = s.optional_number("mass"), density = s.optional_number("density");
  if (mass && density) throw InputError(s.path_of("density"), g(*density), "give intruder.mass or intruder.density, not both");
  if (mass) {
    in.mass_kg = require_positive(s.path_of("mass"), *mass, "kg");
  } else if (density) {
    if (in.shape != IntruderShape::sphere) {
      throw InputError(s.path_of("density"), g(*density), "needs a solid of finite volume: for a rod or a cone (endless upwards) give intruder.mass");
    }
    in.mass_kg = require_positive(s.path_of("density"), *density, "kg/m^3") * M_PI / 6.0 * std::pow(in.diameter_m, 3);
  } else {
    throw InputError(s.path_of("mass"), "(missing)", "a free-flight or constant-force intruder needs intruder.mass (kg) or intruder.density (kg/m^3)");
  }
  in.guided = s.boolean_or("guided", true);
  if (!in.guided && in.shape != IntruderShape::sphere) {
    throw InputError(s.path_of("guided"), "false", "only a sphere can fly free (a rod or a cone has no orientation of its own here)");
  }
  in.max_time_s = require_positive(s.path_of("max_time"), s.number_or("max_time", in.max_time_s), "s");
  if (in.max_time_s > 100.0) throw InputError(s.path_of("max_time"), g(in.max_time_s), "must be at most 100 s");
  in.sample_interval_s = require_positive(s.path_of("sample_interval"), s.number_or("sample_interval", in.sample_interval_s), "s");
  if (in.sample_interval_s > in.max_time_s) {
    throw InputError(s.path_of("sample_interval"), g(in.sample_interval_s), fmt::format("must be at most intruder.max_time ({:g} s)", in.max_time_s));
  }
  if (in.mode == IntruderMode::constant_force) {
    const std::optional<std::vector<double>> forces = s.optional_numbers("forces");
    if (!forces || forces->empty()) throw InputError(s.path_of("forces"), "(missing)", "constant-force needs a list of at least one force (N)");
    for (double f : *forces) {
      if (!(f >= 0.0) || !std::isfinite(f)) throw InputError(s.path_of("forces"), g(f), "every force must be >= 0 (N, downward, besides the weight)");
    }
    in.forces_N = *forces;
    if (s.has("max_depths")) throw InputError(s.path_of("max_depths"), "(set)", "is not read in constant-force mode (its runs are intruder.forces)");
    if (s.has("timesteps")) throw InputError(s.path_of("timesteps"), "(set)", "is not read in constant-force mode (run.timestep is its step)");
  } else if (s.has("forces")) {
    throw InputError(s.path_of("forces"), "(set)", "is for intruder.mode = \"constant-force\" only (free-flight reads intruder.speeds as impact speeds)");
  }
}

// The plate's size, tilt and direction of motion (docs/plates.md).
void read_plate(TomlSection& s, IntruderSpec& in) {
  if (s.has("diameter")) throw InputError(s.path_of("diameter"), "(set)", "is not read for a plate (give intruder.length, width and thickness)");
  auto size = [&](const char* key) {
    if (!s.has(key)) throw InputError(s.path_of(key), "(missing)", "a plate needs intruder.length, intruder.width and intruder.thickness (m)");
    return require_positive(s.path_of(key), s.number(key), "m");
  };
  in.length_m = size("length");
  in.width_m = size("width");
  in.thickness_m = size("thickness");
  in.diameter_m = std::sqrt(4.0 * in.length_m * in.width_m / M_PI);
  in.attack_angle_deg = require_in_range(s.path_of("attack_angle_deg"), s.number_or("attack_angle_deg", in.attack_angle_deg),
                                         -90.0, 90.0, "degrees: the plate's tilt about its own y axis, 0 = flat");
  in.direction_deg = require_in_range(s.path_of("direction_deg"), s.number_or("direction_deg", in.direction_deg), -180.0, 180.0,
                                      "degrees in the x-z plane: -90 = straight down, 0 = +x");
  // Upward and sideways drags need the trajectory of a later slice: the run ends at a depth.
  if (!(std::sin(in.direction_deg * M_PI / 180.0) < -1e-3)) {
    throw InputError(s.path_of("direction_deg"), g(in.direction_deg),
                     "must point down (in (-180, 0)): a run ends at intruder.max_depth; upward and sideways drags are not supported yet");
  }
}

// A vertex turned about the world's x, then y, then z axis by `deg` (right-handed, degrees;
// exact at multiples of 90).
Vec3 turned_xyz(Vec3 v, const Vec3& deg) {
  const CosSin a = cos_sin_deg(deg.x), b = cos_sin_deg(deg.y), c = cos_sin_deg(deg.z);
  v = {v.x, a.cos * v.y - a.sin * v.z, a.sin * v.y + a.cos * v.z};
  v = {b.cos * v.x + b.sin * v.z, v.y, -b.sin * v.x + b.cos * v.z};
  return {c.cos * v.x - c.sin * v.y, c.sin * v.x + c.cos * v.y, v.z};
}

// A mesh intruder: its STL file, scaled, then turned (docs/meshes.md); the diameter the force
// analysis scales with defaults to the mesh's larger extent across x and y.
void read_mesh(TomlSection& s, IntruderSpec& in) {
  for (const char* key : {"length", "width", "thickness", "attack_angle_deg", "direction_deg"}) {
    if (s.has(key)) throw InputError(s.path_of(key), "(set)", "is not read for a mesh (the file gives its shape and orientation)");
  }
  if (!s.has("mesh_file")) throw InputError(s.path_of("mesh_file"), "(missing)", "a mesh intruder needs intruder.mesh_file (an STL file)");
  const std::string file = s.string_or("mesh_file", "");
  const double scale = require_positive(s.path_of("mesh_scale"), s.number_or("mesh_scale", 1.0), "m per file unit");
  const Vec3 turn = s.vec3_or("mesh_rotation_deg", {});
  for (const double deg : {turn.x, turn.y, turn.z}) {
    require_in_range(s.path_of("mesh_rotation_deg"), deg, -180.0, 180.0,
                     "degrees: the mesh turned about x, then y, then z (each in [-180, 180])");
  }
  StlMesh stl = read_stl(file, scale);
  if (!(turn == Vec3{})) {
    for (auto& facet : stl.facets) {
      for (Vec3& v : facet) v = turned_xyz(v, turn);
    }
  }
  in.mesh = std::make_shared<const TriangleMesh>(stl.facets);
  double lo_x = INFINITY, hi_x = -INFINITY, lo_y = INFINITY, hi_y = -INFINITY;
  for (const Vec3& v : in.mesh->vertices()) {
    lo_x = std::min(lo_x, v.x), hi_x = std::max(hi_x, v.x), lo_y = std::min(lo_y, v.y), hi_y = std::max(hi_y, v.y);
  }
  in.diameter_m = require_positive(s.path_of("diameter"), s.number_or("diameter", std::max(hi_x - lo_x, hi_y - lo_y)), "m");
}

IntruderSpec read_intruder(TomlSection s) {
  IntruderSpec in;
  const std::string shape = s.string_or("shape", "rod");
  if (shape == "rod") in.shape = IntruderShape::rod;
  else if (shape == "sphere") in.shape = IntruderShape::sphere;
  else if (shape == "cone") in.shape = IntruderShape::cone;
  else if (shape == "plate") in.shape = IntruderShape::plate;
  else if (shape == "mesh") in.shape = IntruderShape::mesh;
  else throw InputError(s.path_of("shape"), '"' + shape + '"', "must be \"rod\", \"sphere\", \"cone\", \"plate\" or \"mesh\"");
  if (in.shape != IntruderShape::mesh) {
    for (const char* key : {"mesh_file", "mesh_scale", "mesh_rotation_deg"}) {
      if (s.has(key)) throw InputError(s.path_of(key), "(set)", "is for intruder.shape = \"mesh\" only");
    }
  }
  if (in.shape == IntruderShape::plate) {
    read_plate(s, in);
  } else if (in.shape == IntruderShape::mesh) {
    read_mesh(s, in);
  } else {
    for (const char* key : {"length", "width", "thickness", "attack_angle_deg", "direction_deg"}) {
      if (s.has(key)) throw InputError(s.path_of(key), "(set)", "is for intruder.shape = \"plate\" only (the rod, sphere and cone move straight down)");
    }
    in.diameter_m = require_positive(s.path_of("diameter"), s.number_or("diameter", in.diameter_m), "m");
  }
  if (s.has("tilt_deg") && in.shape != IntruderShape::rod) {
    throw InputError(s.path_of("tilt_deg"), "(set)", "is for intruder.shape = \"rod\" only (a plate has attack_angle_deg)");
  }
  in.tilt_deg = require_in_range(s.path_of("tilt_deg"), s.number_or("tilt_deg", 0.0), -60.0, 60.0,
                                 "degrees: the rod's axis from the vertical, about y; > 0 leans its top towards +x");
  const double half_angle_deg = require_in_range(s.path_of("half_angle_deg"), s.number_or("half_angle_deg", 30.0), 1.0, 89.0,
                                                 "cone half-angle, degrees");
  in.half_angle_rad = half_angle_deg * M_PI / 180.0;
  if (auto speeds = s.optional_numbers("speeds")) {
    if (speeds->empty()) throw InputError(s.path_of("speeds"), "[]", "must list at least one speed (m/s)");
    for (double v : *speeds) {
      if (!(v > 0.0)) throw InputError(s.path_of("speeds"), g(v), "every speed must be > 0 (m/s)");
    }
    in.speeds_m_s = *speeds;
  }
  in.max_depth_m = require_positive(s.path_of("max_depth"), s.number_or("max_depth", in.max_depth_m), "m");
  in.start_gap_m = require_non_negative(s.path_of("start_gap"), s.number_or("start_gap", in.start_gap_m), "m");
  if (auto depths = s.optional_numbers("max_depths")) {
    if (depths->size() != in.speeds_m_s.size()) {
      throw InputError(s.path_of("max_depths"), fmt::format("[{}]", fmt::join(*depths, ", ")),
                       fmt::format("must list one depth per speed ({} speeds)", in.speeds_m_s.size()));
    }
    for (double d : *depths) {
      if (!(d > 0.0 && d <= in.max_depth_m)) {
        throw InputError(s.path_of("max_depths"), g(d), fmt::format("every depth must be in (0, intruder.max_depth = {:g}] m", in.max_depth_m));
      }
    }
    in.max_depths_m = *depths;
  }
  if (auto steps = s.optional_numbers("timesteps")) {
    if (steps->size() != in.speeds_m_s.size()) {
      throw InputError(s.path_of("timesteps"), fmt::format("[{}]", fmt::join(*steps, ", ")),
                       fmt::format("must list one time step per speed ({} speeds)", in.speeds_m_s.size()));
    }
    for (double dt : *steps) require_positive(s.path_of("timesteps"), dt, "s");
    in.timesteps_s = *steps;
  }
  const double realizations = s.number_or("realizations", 1.0);
  if (!(realizations >= 1.0 && realizations <= 64.0 && realizations == std::floor(realizations))) {
    throw InputError(s.path_of("realizations"), g(realizations), "must be a whole number in [1, 64]");
  }
  in.realizations = static_cast<int>(realizations);
  if (auto depth = s.optional_number("realization_depth")) {
    in.realization_depth_m = require_positive(s.path_of("realization_depth"), *depth, "m");
    if (*in.realization_depth_m > in.max_depth_m) {
      throw InputError(s.path_of("realization_depth"), g(*depth), fmt::format("must be at most intruder.max_depth ({:g} m)", in.max_depth_m));
    }
  }
  read_intruder_motion(s, in);
  s.finish();
  return in;
}

RunSpec read_run(TomlSection s) {
  RunSpec r;
  r.timestep_s = require_positive(s.path_of("timestep"), s.number_or("timestep", r.timestep_s), "s");
  r.skin_m = require_positive(s.path_of("skin"), s.number_or("skin", r.skin_m), "m");
  r.sample_depth_m = require_positive(s.path_of("sample_depth"), s.number_or("sample_depth", r.sample_depth_m), "m");
  if (auto depths = s.optional_numbers("snapshot_depths")) {
    for (double d : *depths) {
      if (!(d >= 0.0)) throw InputError(s.path_of("snapshot_depths"), g(d), "every depth must be >= 0 (m)");
    }
    r.snapshot_depths_m = *depths;
    std::sort(r.snapshot_depths_m.begin(), r.snapshot_depths_m.end());
  }
  r.checkpoint_interval_s = require_non_negative(s.path_of("checkpoint_interval"),
                                                 s.number_or("checkpoint_interval", r.checkpoint_interval_s), "s (0 = off)");
  r.checkpoint_wall_interval_s = require_non_negative(
      s.path_of("checkpoint_wall_interval"), s.number_or("checkpoint_wall_interval", r.checkpoint_wall_interval_s), "s (0 = off)");
  r.max_overlap = require_in_range(s.path_of("max_overlap"), s.number_or("max_overlap", r.max_overlap), 1e-6, 0.5,
                                   "a fraction of a grain diameter");
  r.allow_unsafe_timestep = s.boolean_or("allow_unsafe_timestep", r.allow_unsafe_timestep);
  const double nan_step = s.number_or("inject_nan_at_step", 0.0);
  if (!(nan_step >= 0.0 && nan_step <= 1e15 && nan_step == std::floor(nan_step))) {
    throw InputError(s.path_of("inject_nan_at_step"), g(nan_step), "must be a whole number of steps >= 0 (0 = off)");
  }
  r.inject_nan_at_step = static_cast<std::uint64_t>(nan_step);
  r.rest_speed_m_s = require_non_negative(s.path_of("rest_speed"), s.number_or("rest_speed", r.rest_speed_m_s), "m/s (0 = off)");
  if (auto buffer = s.optional_number("rest_buffer")) r.rest_buffer_m = require_positive(s.path_of("rest_buffer"), *buffer, "m");
  if (auto grid = s.optional_numbers("rank_grid")) {
    const auto whole = [](double v) { return v >= 1.0 && v <= 4096.0 && v == std::floor(v); };
    if (grid->size() != 2 || !whole((*grid)[0]) || !whole((*grid)[1])) {
      std::string shown = "[";
      for (std::size_t k = 0; k < grid->size(); ++k) shown += (k ? ", " : "") + g((*grid)[k]);
      throw InputError(s.path_of("rank_grid"), shown + "]", "must be [x parts, y parts], two whole numbers >= 1 (their product the rank count)");
    }
    r.rank_grid = std::array<int, 2>{static_cast<int>((*grid)[0]), static_cast<int>((*grid)[1])};
  }
  const std::string balance = s.string_or("rank_balance", "even");
  if (balance != "even" && balance != "load") {
    throw InputError(s.path_of("rank_balance"), balance, "must be \"even\" (equal shares of the box) or \"load\" (re-cut by grains and contacts at each list build)");
  }
  r.rank_balance_load = balance == "load";
  s.finish();
  return r;
}

AnalysisSpec read_analysis(TomlSection s) {
  AnalysisSpec a;
  a.sample_depth_m = require_positive(s.path_of("sample_depth"), s.number_or("sample_depth", a.sample_depth_m), "m");
  if (auto times = s.optional_numbers("field_t_tilde")) {
    for (double t : *times) {
      if (!(t > 0.0 && t < 1e3)) throw InputError(s.path_of("field_t_tilde"), g(t), "every value must be in (0, 1000)");
    }
    a.field_t_tilde = *times;
    std::sort(a.field_t_tilde.begin(), a.field_t_tilde.end());
  }
  auto positive = [&](const char* key, const char* unit) -> std::optional<double> {
    if (auto v = s.optional_number(key)) return require_positive(s.path_of(key), *v, unit);
    return std::nullopt;
  };
  a.kernel_width_m = positive("kernel_width", "m");
  a.cell_size_m = positive("cell_size", "m");
  a.field_radius_m = positive("field_radius", "m");
  a.smoothing_depth_m = positive("smoothing_depth", "m");
  a.alpha_min_t_tilde = require_non_negative(s.path_of("alpha_min_t_tilde"), s.number_or("alpha_min_t_tilde", a.alpha_min_t_tilde), "(dimensionless)");
  a.alpha_min_window_m = positive("alpha_min_window", "m");
  a.floor_clearance_m = positive("floor_clearance", "m");
  a.stress_patch_m = positive("stress_patch", "m");
  a.peak_fit_min_speed_m_s = positive("peak_fit_min_speed", "m/s");
  a.report = s.boolean_or("report", a.report);
  if (auto from = s.optional_string("alpha_from")) {
    if (from->empty()) throw InputError(s.path_of("alpha_from"), "\"\"", "must name a finished constant-speed study folder");
    a.alpha_from = std::filesystem::absolute(*from).lexically_normal().string();
  }
  s.finish();
  return a;
}

template <class Reader>
auto section(TomlSection& root, std::string_view key, Reader read) {
  auto t = root.optional_table(key);
  static const toml::table empty;
  return read(t ? *t : TomlSection(empty, std::string(key)));
}


// The plate touches no periodic image of the grains (the bodies have none): its footprint,
// with the sideways travel of an oblique run, stays a grain diameter inside the box.
void check_plate_in_container(const Scenario& sc, double min_width) {
  const IntruderSpec& in = sc.intruder;
  const double beta = in.attack_angle_deg * M_PI / 180.0, gamma = in.direction_deg * M_PI / 180.0;
  const bool spins = !(in.spin_rad_s == Vec3{});
  // A spinning plate's footprint may point any way: its half diagonal.
  const double half_x = spins ? turning_reach_m(in)
                              : 0.5 * (in.length_m * std::fabs(std::cos(beta)) + in.thickness_m * std::fabs(std::sin(beta)));
  // Vertical travel: from start_gap and a grain above the surface down to max_depth.
  const double drop = in.max_depth_m + in.start_gap_m + sc.grains.diameter_m +
                      (in.length_m * std::fabs(std::sin(beta)) + in.thickness_m * std::fabs(std::cos(beta)));
  const bool oblique = in.direction_deg != -90.0;
  const double sideways = oblique ? drop * std::fabs(std::cos(gamma) / std::sin(gamma)) : 0.0;
  const double room = 0.5 * min_width - sc.grains.diameter_m;
  if ((spins ? turning_reach_m(in) : 0.5 * in.width_m) >= room) {
    throw InputError("intruder.width", g(in.width_m), fmt::format("must leave a grain diameter to the container's sides: < {:g} m", 2.0 * room));
  }
  if (half_x + sideways >= room) {
    throw InputError(oblique ? "intruder.direction_deg" : "intruder.length", g(oblique ? in.direction_deg : in.length_m),
                     fmt::format("takes the plate to {:g} m from the axis (footprint and sideways travel); the container allows {:g} m",
                                 half_x + sideways, room));
  }
}

// How far a mesh reaches from its reference point along x and along y.
std::pair<double, double> mesh_half_extent(const TriangleMesh& mesh) {
  double x = 0.0, y = 0.0;
  for (const Vec3& v : mesh.vertices()) x = std::max(x, std::fabs(v.x)), y = std::max(y, std::fabs(v.y));
  return {x, y};
}

// A path's intruder touches no periodic image of the grains either: its footprint, carried by
// the path's sideways travel, stays a grain diameter inside the container.
void check_path_in_container(const Scenario& sc, double min_width) {
  const IntruderSpec& in = sc.intruder;
  const BodyPath path(in.path);
  const PathExtent e = path.extent();
  double half_x = 0.5 * in.diameter_m, half_y = half_x;
  if (in.shape == IntruderShape::mesh) {
    std::tie(half_x, half_y) = mesh_half_extent(*in.mesh);
    if (path.peak_angular_speed_rad_s() > 0.0) half_x = half_y = in.mesh->reach_m();
  }
  if (in.tilt_deg != 0.0) half_x += (in.max_depth_m + in.start_gap_m + 0.5 * in.diameter_m) * std::fabs(std::tan(in.tilt_deg * M_PI / 180.0));
  if (in.shape == IntruderShape::plate) {
    const double beta = in.attack_angle_deg * M_PI / 180.0;
    half_x = 0.5 * (in.length_m * std::fabs(std::cos(beta)) + in.thickness_m * std::fabs(std::sin(beta)));
    half_y = 0.5 * in.width_m;
    if (path.peak_angular_speed_rad_s() > 0.0) half_x = half_y = turning_reach_m(in);
  }
  const double travel_x = std::max(std::fabs(e.low.x), std::fabs(e.high.x));
  const double travel_y = std::max(std::fabs(e.low.y), std::fabs(e.high.y));
  const double room = 0.5 * min_width - sc.grains.diameter_m;
  const bool box = sc.container.shape == ContainerShape::box;
  const double reach_x = travel_x + half_x, reach_y = travel_y + half_y;
  const bool fits = box ? reach_x < room && reach_y < room : std::hypot(reach_x, reach_y) < room;
  if (!fits) {
    throw InputError("intruder.path", fmt::format("sideways travel [{:g}, {:g}] m", travel_x, travel_y),
                     fmt::format("takes the intruder to [{:g}, {:g}] m from the axis (footprint and travel); the container allows {:g} m "
                                 "(a grain diameter inside its side)", reach_x, reach_y, room));
  }
}

// Checks that need several sections at once.
void check_consistency(const Scenario& sc) {
  const double min_width = sc.container.shape == ContainerShape::box
                               ? std::min(sc.container.length_x_m, sc.container.length_y_m)
                               : sc.container.diameter_m;
  if (sc.intruder.shape == IntruderShape::mesh) {
    const auto [half_x, half_y] = mesh_half_extent(*sc.intruder.mesh);
    if (!(std::max(half_x, half_y) > sc.grains.diameter_m)) {
      throw InputError("intruder.mesh_file", fmt::format("{:g} m across", 2.0 * std::max(half_x, half_y)),
                       fmt::format("a mesh intruder must be larger than a grain ({:g} m): check intruder.mesh_scale", sc.grains.diameter_m));
    }
    const double room = 0.5 * min_width - sc.grains.diameter_m;
    if (!sc.intruder.prescribed_path() && !(half_x < room && half_y < room)) {
      throw InputError("intruder.mesh_file", fmt::format("reaches [{:g}, {:g}] m from the axis", half_x, half_y),
                       fmt::format("must leave a grain diameter to the container's sides: < {:g} m", room));
    }
  }
  if (sc.intruder.prescribed_path()) {
    check_path_in_container(sc, min_width);
  } else if (sc.intruder.shape == IntruderShape::mesh) {
  } else if (sc.intruder.shape == IntruderShape::plate) {
    check_plate_in_container(sc, min_width);
  } else if (sc.intruder.diameter_m >= min_width) {
    throw InputError("intruder.diameter", g(sc.intruder.diameter_m),
                     fmt::format("must be narrower than the container ({:g} m)", min_width));
  } else if (sc.intruder.tilt_deg != 0.0) {
    // A tilted rod leans across the bed: from its tip up to the surface its axis moves sideways.
    const IntruderSpec& in = sc.intruder;
    const double lean = (in.max_depth_m + in.start_gap_m + 0.5 * in.diameter_m) * std::fabs(std::tan(in.tilt_deg * M_PI / 180.0));
    const double room = 0.5 * min_width - sc.grains.diameter_m;
    if (0.5 * in.diameter_m + lean >= room) {
      throw InputError("intruder.tilt_deg", g(in.tilt_deg),
                       fmt::format("leans the rod {:g} m from the axis within the bed (radius and lean to max_depth); the container allows {:g} m",
                                   0.5 * in.diameter_m + lean, room));
    }
  }
  if (sc.preparation.bed_height_m >= sc.container.height_m) {
    throw InputError("preparation.bed_height", g(sc.preparation.bed_height_m),
                     fmt::format("must be below container.height ({:g} m)", sc.container.height_m));
  }
  if (sc.analysis.field_radius_m && *sc.analysis.field_radius_m > 0.5 * min_width) {
    throw InputError("analysis.field_radius", g(*sc.analysis.field_radius_m),
                     fmt::format("must be at most half the container width ({:g} m)", 0.5 * min_width));
  }
  if (sc.intruder.realizations > 1 && !(sc.container.shape == ContainerShape::box && sc.container.periodic)) {
    throw InputError("intruder.realizations", std::to_string(sc.intruder.realizations),
                     "more than 1 needs a periodic box (each realization shifts the bed sideways)");
  }
  // The tip must stay above the floor with a few grain diameters to spare.
  const double deepest = sc.preparation.bed_height_m - 3.0 * sc.grains.diameter_m;
  if (sc.intruder.max_depth_m >= deepest && sc.intruder.prescribed_path()) {
    throw InputError("intruder.path", fmt::format("{:g} m deep", sc.intruder.max_depth_m),
                     fmt::format("takes the intruder's lowest point too deep: it must leave 3 grain diameters above the floor, "
                                 "< {:g} m below the surface of a {:g} m bed", deepest, sc.preparation.bed_height_m));
  }
  if (sc.intruder.max_depth_m >= deepest) {
    throw InputError("intruder.max_depth", g(sc.intruder.max_depth_m),
                     fmt::format("must leave 3 grain diameters above the floor: < {:g} m for a {:g} m bed", deepest,
                                 sc.preparation.bed_height_m));
  }
  // A moving grain's partners must be awake: the buffer spans at least the largest grain.
  const double largest_grain_m = sc.grains.diameter_m * (1.0 + 0.5 * sc.grains.polydispersity);
  if (sc.run.rest_buffer_m && *sc.run.rest_buffer_m < largest_grain_m) {
    throw InputError("run.rest_buffer", g(*sc.run.rest_buffer_m),
                     fmt::format("must be at least the largest grain's diameter ({:g} m)", largest_grain_m));
  }
  const PreparationSpec& prep = sc.preparation;
  if (prep.method == PreparationMethod::lattice && prep.bed_file.empty()) {
    const double loose_height = prep.bed_height_m * prep.guess_packing / prep.insertion_packing;
    if (loose_height >= sc.container.height_m) {
      throw InputError("container.height", g(sc.container.height_m),
                       fmt::format("must hold the loose fill before it settles: > {:g} m", loose_height));
    }
  }
  // The pour holds every grain and lattice site in memory at once: refuse a count that would
  // exhaust it rather than fail deep inside the pour.
  const double area = sc.container.shape == ContainerShape::box ? sc.container.length_x_m * sc.container.length_y_m
                                                                : 0.25 * M_PI * sc.container.diameter_m * sc.container.diameter_m;
  const double grain_volume = M_PI / 6.0 * sc.grains.diameter_m * sc.grains.diameter_m * sc.grains.diameter_m;
  const double n_grains = sc.preparation.guess_packing * area * sc.preparation.bed_height_m / grain_volume;
  constexpr double kMaxGrains = 5e7;
  if (!(n_grains <= kMaxGrains)) {
    throw InputError("grains.diameter", g(sc.grains.diameter_m),
                     fmt::format("gives about {:.2g} grains in this bed; at most {:g} (the paper's bed has 2e5)", n_grains,
                                 kMaxGrains));
  }
}

}  // namespace

Scenario parse_scenario(const toml::table& table) {
  TomlSection root(table, "");
  Scenario sc;
  const double seed = root.number_or("seed", 1.0);
  if (!(seed >= 0.0 && seed == std::floor(seed) && seed < 9.0e15)) {
    throw InputError("seed", g(seed), "must be a whole number >= 0");
  }
  sc.seed = static_cast<std::uint64_t>(seed);
  sc.gravity_m_s2 = require_in_range("gravity", root.number_or("gravity", sc.gravity_m_s2), 1e-3, 1e3, "m/s^2, along -z");
  const double threads = root.number_or("threads", 0.0);
  if (!(threads >= 0.0 && threads == std::floor(threads) && threads <= 1024)) {
    throw InputError("threads", g(threads), "must be a whole number in [0, 1024]; 0 = all cores");
  }
  sc.threads = static_cast<int>(threads);
  sc.grains = section(root, "grains", read_grains);
  sc.contact = section(root, "contact", read_contact);
  sc.container = section(root, "container", read_container);
  sc.preparation = section(root, "preparation", read_preparation);
  sc.intruder = section(root, "intruder", read_intruder);
  sc.run = section(root, "run", read_run);
  sc.analysis = section(root, "analysis", read_analysis);
  root.finish();
  check_consistency(sc);
  return sc;
}


void apply_override(toml::table& table, const std::string& assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0) {
    throw InputError("--set", assignment, "must be KEY=VALUE, e.g. --set gravity=4.9");
  }
  const std::string key = assignment.substr(0, eq);
  const std::string value = assignment.substr(eq + 1);
  toml::table parsed;
  try {
    parsed = toml::parse("v = " + value);
  } catch (const toml::parse_error&) {
    throw InputError(key, value, "--set needs a TOML value (a number, true/false, \"text\" or [a, b])");
  }
  toml::table* at = &table;
  std::size_t start = 0;
  for (;;) {
    const auto dot = key.find('.', start);
    const std::string part = key.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
    if (part.empty()) throw InputError("--set", assignment, "the key has an empty part");
    if (dot == std::string::npos) {
      at->insert_or_assign(part, *parsed.get("v"));
      return;
    }
    toml::node* next = at->get(part);
    if (!next) {
      at->insert(part, toml::table{});
      next = at->get(part);
    }
    if (!next->is_table()) throw InputError(key, value, "'" + part + "' is not a table");
    at = next->as_table();
    start = dot + 1;
  }
}

}  // namespace intrude

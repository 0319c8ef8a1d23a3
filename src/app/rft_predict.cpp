#include "app/rft_predict.hpp"

#include <fmt/format.h>

#include <cmath>

#include <nlohmann/json.hpp>

#include "analysis/rft_fit.hpp"
#include "analysis/rft_surface.hpp"
#include "app/analysis_outputs.hpp"
#include "core/error.hpp"
#include "geometry/angles.hpp"
#include "geometry/body_path.hpp"
#include "geometry/mesh_patches.hpp"
#include "geometry/solid_patches.hpp"
#include "io/scenario.hpp"
#include "io/toml_section.hpp"
#include "protocol/scenario_physics.hpp"

namespace intrude {

namespace {

RftCoefficients read_rft_model(const std::string& path) {
  const nlohmann::json m = read_json(path);
  if (m.value("kind", "") != "rft" || !m.contains("coefficients_n_m3")) {
    throw InputError(path, "(kind " + m.value("kind", std::string("none")) + ")", "must be a model written by intrude fit --rft");
  }
  RftCoefficients c{};
  for (std::size_t i = 0; i < 9; ++i) c[i] = json_number(m["coefficients_n_m3"], kRftCoefficientNames[i], path);
  return c;
}

// The patches of a rod, sphere, cone or mesh as the run holds it (world axes), about its
// reference point, and how far that point sits above the lowest point. `height_m`: how far up
// an endless rod or cone is cut (past the surface at the deepest row: above it, nothing).
struct PlacedPatches {
  std::vector<SurfacePatch> patches;
  double reference_above_tip_m;
};

// Patch counts: the rod's and the cone's side in bands of at most 0.25 mm, 128 sectors around,
// the sphere's 128 zones; enough that a sphere's buried force is its integral to 1e-4
// (tests/rft_surface_test.cpp).
constexpr int kSectors = 128;

PlacedPatches placed_patches(const IntruderSpec& in, double height_m) {
  const int bands = std::max(1, static_cast<int>(std::ceil(height_m / 2.5e-4)));
  switch (in.shape) {
    case IntruderShape::rod: {
      const double r = 0.5 * in.diameter_m;
      std::vector<SurfacePatch> patches = rod_patches(r, height_m, 64, bands, kSectors);
      // Tilted about y as the run tilts it (protocol/intrusion.cpp): own z to (sin t, 0, cos t).
      const CosSin t = cos_sin_deg(in.tilt_deg);
      const auto turn = [&](const Vec3& v) { return Vec3{t.cos * v.x + t.sin * v.z, v.y, -t.sin * v.x + t.cos * v.z}; };
      for (SurfacePatch& p : patches) {
        p.centre = turn(p.centre);
        p.normal = turn(p.normal);
        for (Vec3& corner : p.corners) corner = turn(corner);
      }
      return {std::move(patches), r * std::fabs(t.sin)};
    }
    case IntruderShape::sphere: return {sphere_patches(0.5 * in.diameter_m, 128, kSectors), 0.5 * in.diameter_m};
    case IntruderShape::cone: return {cone_patches(in.half_angle_rad, height_m, bands, kSectors), 0.0};
    case IntruderShape::mesh: {
      double lowest = INFINITY;
      for (const Vec3& v : in.mesh->vertices()) lowest = std::min(lowest, v.z);
      return {mesh_patches(in.mesh).patches, -lowest};
    }
    case IntruderShape::plate: break;
  }
  throw InputError("intruder.shape", "plate", "a plate is predicted by its strips (rft_plate_force)");
}

// A rod, sphere, cone or mesh: the map summed over its leading patches.
std::string surface_prediction_csv(const RftCoefficients& c, const Scenario& sc, const std::string& scenario_path) {
  const IntruderSpec& in = sc.intruder;
  std::string csv = "v0_m_s,time_s,depth_m,force_x_N,force_y_N,force_z_N,torque_x_Nm,torque_y_Nm,torque_z_Nm\n";
  auto rows = [&](const PlacedPatches& placed, double v0, double t, const Vec3& displacement, const Vec3& v, const Vec3& w) {
    const double tip_z = in.start_gap_m + displacement.z;
    const RftLoad l = rft_surface_load(c, placed.patches, {0.0, 0.0, tip_z + placed.reference_above_tip_m}, v, w);
    csv += fmt::format("{:.6g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g}\n", v0, t, -tip_z, l.force_N.x, l.force_N.y,
                       l.force_N.z, l.torque_N_m.x, l.torque_N_m.y, l.torque_N_m.z);
  };
  if (in.prescribed_path()) {
    const BodyPath path(in.path);
    // A rod spins about its own axis and a sphere any way: their patches are the same however
    // turned (to the cut's symmetry). A mesh's would not be.
    if (in.shape == IntruderShape::mesh && path.peak_angular_speed_rad_s() > 0.0) {
      throw InputError("intruder.path", scenario_path, "an RFT prediction of a turning mesh is not supported yet");
    }
    const PlacedPatches placed = placed_patches(in, in.start_gap_m - path.extent().low.z + in.diameter_m);
    const auto n = static_cast<long>(std::floor(path.duration_s() / in.sample_interval_s + 1e-9));
    for (long k = 1; k <= n; ++k) {
      const double t = static_cast<double>(k) * in.sample_interval_s;
      rows(placed, in.speeds_m_s.front(), t, path.displacement(t), path.velocity(t), path.angular_velocity(t));
    }
    return csv;
  }
  const PlacedPatches placed = placed_patches(in, in.start_gap_m + in.max_depth_m + in.diameter_m);
  for (double v0 : in.speeds_m_s) {
    const double step = sc.run.sample_depth_m / v0;
    const auto n = static_cast<long>(std::floor((in.start_gap_m + in.max_depth_m) / sc.run.sample_depth_m + 1e-9));
    for (long k = 1; k <= n; ++k) {
      const double t = static_cast<double>(k) * step;
      rows(placed, v0, t, {0.0, 0.0, -v0 * t}, {0.0, 0.0, -v0}, in.spin_rad_s);
    }
  }
  return csv;
}

}  // namespace

std::string rft_prediction_csv(const std::string& model_path, const std::string& scenario_path, const std::vector<std::string>& overrides) {
  const RftCoefficients c = read_rft_model(model_path);
  toml::table table = parse_toml_file(scenario_path);
  for (const std::string& assignment : overrides) apply_override(table, assignment);
  resolve_scenario_files(table, scenario_path);
  const Scenario sc = load_scenario(table);
  const IntruderSpec& in = sc.intruder;
  if (in.dynamic()) throw InputError("intruder.mode", scenario_path, "an RFT prediction follows a prescribed motion: constant speed or a path");
  if (in.shape != IntruderShape::plate) return surface_prediction_csv(c, sc, scenario_path);
  const double beta = in.attack_angle_deg * M_PI / 180.0;
  // The lowest corner start_gap above the surface, as the run places it (protocol/intrusion.cpp).
  const double reach = 0.5 * (in.length_m * std::fabs(std::sin(beta)) + in.thickness_m * std::fabs(std::cos(beta)));
  const double start_centre_z = in.start_gap_m + reach;
  // v0_m_s names the run: each of the speeds, or the path's nominal speed (intruder.speeds).
  std::string csv = "v0_m_s,time_s,depth_m,force_x_N,force_z_N\n";
  auto row = [&](double v0, double t, double centre_z, const Vec3& v) {
    const RftPlateForce f = rft_plate_force(c, in.length_m, in.width_m, beta, centre_z, v.x, v.z);
    csv += fmt::format("{:.6g},{:.9g},{:.9g},{:.9g},{:.9g}\n", v0, t, reach - centre_z, f.force_x_N, f.force_z_N);
  };
  if (in.prescribed_path()) {
    const BodyPath path(in.path);
    if (path.peak_angular_speed_rad_s() > 0.0) throw InputError("intruder.path", scenario_path, "an RFT prediction of a turning plate is not supported yet");
    if (std::fabs(path.extent().low.y) + std::fabs(path.extent().high.y) > 0.0) {
      throw InputError("intruder.path", scenario_path, "an RFT prediction moves the plate in the x-z plane (vy = 0)");
    }
    const auto n = static_cast<long>(std::floor(path.duration_s() / in.sample_interval_s + 1e-9));
    for (long k = 1; k <= n; ++k) {
      const double t = static_cast<double>(k) * in.sample_interval_s;
      row(in.speeds_m_s.front(), t, start_centre_z + path.displacement(t).z, path.velocity(t));
    }
    return csv;
  }
  const CosSin gamma = cos_sin_deg(in.direction_deg);
  for (double v0 : in.speeds_m_s) {
    const Vec3 v{gamma.cos * v0, 0.0, gamma.sin * v0};
    const double step = sc.run.sample_depth_m / (-v.z);  // time per row of depth
    const auto n = static_cast<long>(std::floor((in.start_gap_m + in.max_depth_m) / sc.run.sample_depth_m + 1e-9));
    for (long k = 1; k <= n; ++k) {
      const double t = static_cast<double>(k) * step;
      row(v0, t, start_centre_z + v.z * t, v);
    }
  }
  return csv;
}

}  // namespace intrude

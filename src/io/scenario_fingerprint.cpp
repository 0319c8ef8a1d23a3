#include "io/scenario_fingerprint.hpp"

#include <fmt/format.h>

#include <fstream>
#include <iterator>
#include <sstream>

#include "core/error.hpp"
#include "io/byte_codec.hpp"

namespace intrude {

namespace {

// The FNV-1a hash of a file's bytes, in hex; InputError (preparation.bed_file) if unreadable.
std::string file_content_hash(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError("preparation.bed_file", path, "cannot be opened");
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  return fmt::format("{:016x}", fnv1a(bytes.data(), bytes.size()));
}

}  // namespace

StudyFingerprints study_fingerprints(const toml::table& table, const Scenario& sc) {
  toml::table run_keys = table;
  run_keys.erase("threads");
  if (auto* t = run_keys["run"].as_table()) {
    for (const char* k : {"checkpoint_interval", "checkpoint_wall_interval", "max_overlap", "allow_unsafe_timestep",
                          "inject_nan_at_step", "rank_grid", "rank_balance"}) {
      t->erase(k);
    }
  }
  if (auto* t = run_keys["analysis"].as_table()) t->erase("report");
  toml::table bed_keys = run_keys;
  if (auto* t = bed_keys["intruder"].as_table()) {
    // The intruder is parked far above the container while the bed is made: none of its keys
    // shape the bed, so one bed serves every intruder (a rod's study and a sphere's impacts).
    for (const char* k : {"shape", "diameter", "half_angle_deg", "speeds", "max_depth", "max_depths", "start_gap", "realizations",
                          "realization_depth", "timesteps", "mode", "mass", "density", "forces", "guided", "max_time", "sample_interval",
                          "length", "width", "thickness", "attack_angle_deg", "direction_deg", "path", "trajectory_file",
                          "velocity", "angular_velocity", "duration", "tilt_deg", "mesh_file", "mesh_scale", "mesh_rotation_deg"}) {
      t->erase(k);
    }
  }
  if (auto* t = bed_keys["run"].as_table()) {
    for (const char* k : {"sample_depth", "snapshot_depths", "rest_speed"}) t->erase(k);
    // The rain's resting grains use the same buffer: then it shapes the bed.
    if (sc.preparation.rest_speed_m_s == 0.0) t->erase("rest_buffer");
    if (sc.preparation.method == PreparationMethod::rain) t->erase("timestep");
  }
  bed_keys.erase("analysis");
  std::ostringstream bed_print, run_print;
  bed_print << bed_keys;
  run_print << run_keys;
  if (!sc.preparation.bed_file.empty()) {
    const std::string content_hash = file_content_hash(sc.preparation.bed_file);
    bed_print << "\nbed_file_fnv1a=" << content_hash;
    run_print << "\nbed_file_fnv1a=" << content_hash;
  }
  // A mesh stands in by its vertices and triangles as read, so that an edited file is a new run.
  if (sc.intruder.mesh) {
    std::string bytes;
    for (const Vec3& v : sc.intruder.mesh->vertices()) bytes += fmt::format("{:a},{:a},{:a};", v.x, v.y, v.z);
    for (const auto& t : sc.intruder.mesh->triangles()) bytes += fmt::format("{},{},{};", t[0], t[1], t[2]);
    run_print << "\nmesh_fnv1a=" << fmt::format("{:016x}", fnv1a(bytes.data(), bytes.size()));
  }
  // A path read from a file stands in by its knots, so that an edited file is a new run.
  if (sc.intruder.prescribed_path()) {
    std::string knots;
    for (const PathKnot& k : sc.intruder.path) {
      knots += fmt::format("{:a},{:a},{:a},{:a},{:a},{:a},{:a};", k.time_s, k.velocity_m_s.x, k.velocity_m_s.y, k.velocity_m_s.z,
                           k.angular_velocity_rad_s.x, k.angular_velocity_rad_s.y, k.angular_velocity_rad_s.z);
    }
    run_print << "\npath_fnv1a=" << fmt::format("{:016x}", fnv1a(knots.data(), knots.size()));
  }
  return {bed_print.str(), run_print.str()};
}

}  // namespace intrude

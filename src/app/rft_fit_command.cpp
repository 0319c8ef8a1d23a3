#include "app/rft_fit_command.hpp"

#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <iostream>

#include <nlohmann/json.hpp>

#include "analysis/rft_fit.hpp"
#include "analysis/rft_surface.hpp"
#include "app/analysis_outputs.hpp"
#include "core/error.hpp"
#include "io/atomic_file.hpp"
#include "io/csv_table.hpp"

namespace intrude {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

struct Sample {
  RftSample rft;
  std::string dir;
  std::size_t segment;
  double speed_m_s;
  double bulk_density_kg_m3;  // phi0 times the grains' density: DRFT's rho
};

// The and Li et al.'s comparison points, in Li's angles: (beta, gamma) and the
// generic map's value there (in units of zeta).
struct LiPoint {
  const char* what;
  double beta_deg, gamma_deg;
};
constexpr LiPoint kLiPoints[] = {
    {"flat plate pushed down", 0.0, 90.0},     {"plate tilted +45 pushed down", 45.0, 90.0},
    {"plate tilted -45 pushed down", -45.0, 90.0}, {"vertical plate pushed down", 90.0, 90.0},
    {"flat plate pulled up", 0.0, -90.0},      {"vertical plate dragged sideways", 90.0, 0.0},
    {"flat plate dragged edgewise", 0.0, 0.0},
};

double deg(double rad) { return rad * 180.0 / M_PI; }

// Each finished run of an analysed path study: its run.json, where that is, its analysis (the
// path's segments) and the bed's phi0. A run not done is named in the warnings and left out.
template <class PerRun>
void for_each_done_run(const fs::path& dir, std::vector<std::string>& warnings, PerRun&& per_run) {
  if (!fs::is_directory(dir)) throw InputError("STUDY_DIR", dir.string(), "must be a path study folder (missing)");
  const fs::path summary_path = dir / "summary.json", analysis_path = dir / "analysis" / "summary.json";
  const json summary = read_json(summary_path);
  if (summary.value("mode", "") != "path") throw InputError("STUDY_DIR", dir.string(), "must be a study of intruder.mode = \"path\" for --rft");
  if (!fs::exists(analysis_path)) throw InputError("STUDY_DIR", dir.string(), "must be analysed by intrude analyze (no analysis/summary.json)");
  const json analysis = read_json(analysis_path);
  const double phi0 = json_number(summary, "phi0", summary_path);
  const json& runs = summary["runs"];
  for (std::size_t r = 0; r < runs.size(); ++r) {
    const json& ar = analysis["runs"][r];
    if (ar.value("pending", false)) {
      warnings.push_back(fmt::format("{}: {} is not done; left out", dir.string(), ar.value("dir", "?")));
      continue;
    }
    const fs::path run_path = dir / runs[r]["run_json"].get<std::string>();
    per_run(read_json(run_path), run_path, ar, phi0);
  }
}

// Whether the path turns anywhere in segment k (knots k and k + 1 hold an angular velocity).
bool turns_in(const json& knots, std::size_t k) {
  bool turning = false;
  for (int c = 4; c < 7; ++c) turning |= knots[k][c].get<double>() != 0.0 || knots[k + 1][c].get<double>() != 0.0;
  return turning;
}

// Our plate in the x-z plane against Li's frame (docs/rft.md): Li's x points against our x, so
// gamma_Li = atan2(-v_z, v_x), beta_Li = -attack_angle, sigma_x_Li = -F_x / A, sigma_z = F_z / A.
std::vector<Sample> study_samples(const fs::path& dir, std::vector<std::string>& warnings) {
  std::vector<Sample> out;
  for_each_done_run(dir, warnings, [&](const json& run, const fs::path& run_path, const json& ar, double phi0) {
    if (run.value("shape", "") != "plate") {
      throw InputError(run_path.string(), "shape " + run.value("shape", "?"), "--rft fits plates only; --rft --local fits any shape from its stress map");
    }
    const double area = json_number(run, "length_m", run_path) * json_number(run, "width_m", run_path);
    const double beta = (0.0 - json_number(run, "attack_angle_deg", run_path)) * M_PI / 180.0;  // no -0
    // Half the plate's vertical reach: a centre shallower than that leaves part of it above the surface.
    const double l = json_number(run, "length_m", run_path), t = json_number(run, "thickness_m", run_path);
    const double half_height = 0.5 * (l * std::fabs(std::sin(beta)) + t * std::fabs(std::cos(beta)));
    const json& knots = run["path"];
    const json& segments = ar["segments"];
    for (std::size_t k = 0; k < segments.size(); ++k) {
      const json& seg = segments[k];
      const json& steady = seg["steady"];
      const bool turning = turns_in(knots, k);
      const double vx = seg["mean_velocity_m_s"][0].get<double>(), vy = seg["mean_velocity_m_s"][1].get<double>(),
                   vz = seg["mean_velocity_m_s"][2].get<double>();
      const std::string name = fmt::format("{}: {} segment {}", dir.string(), ar.value("dir", "?"), k);
      if (!seg["constant_velocity"].get<bool>() || turning || (vx == 0.0 && vz == 0.0)) continue;
      if (vy != 0.0) {
        warnings.push_back(name + " moves along y; left out (the map is fitted in the plate's x-z plane)");
        continue;
      }
      if (steady["rows"].get<int>() == 0 || !steady["mean_centre_depth_m"].is_number()) {
        warnings.push_back(name + " has no rows in its steady half; left out");
        continue;
      }
      const double depth = steady["mean_centre_depth_m"].get<double>();
      if (!(depth > half_height)) {
        warnings.push_back(fmt::format("{} is not fully below the surface (centre {:.4g} m deep, half height {:.4g} m); left out", name, depth,
                                       half_height));
        continue;
      }
      const json& f = steady["mean_force_N"];
      out.push_back({{beta, std::atan2(0.0 - vz, vx), depth, -f[0].get<double>() / area, f[2].get<double>() / area}, name, k,
                     std::hypot(vx, vz), phi0 * json_number(run, "grain_density_kg_m3", run_path)});
    }
  });
  return out;
}

// The local stress map (docs/rft.md, "A fit from the stress map"): every patch of every window
// that leads (n . u > 0) and lies deeper than its own size, in a segment of constant velocity
// without turning, is a sample of the map at its own angles (analysis/rft_surface.hpp), whatever
// the shape. A window whose patches are all behind the motion gives nothing.
std::vector<Sample> local_samples(const fs::path& dir, std::vector<std::string>& warnings) {
  std::vector<Sample> out;
  for_each_done_run(dir, warnings, [&](const json& run, const fs::path& run_path, const json& ar, double phi0) {
    const fs::path map_path = run_path.parent_path() / "stress_map.csv";
    if (!fs::exists(map_path)) {
      throw InputError(map_path.string(), "(missing)", "--rft --local needs each run's stress map (a path run of any shape but the cone writes one)");
    }
    const CsvTable t = CsvTable::read(map_path.string());
    const json& segments = ar["segments"];
    std::size_t taken = 0;
    for (std::size_t i = 0; i < t.rows(); ++i) {
      const auto k = static_cast<std::size_t>(t.column("segment")[i]);
      if (k >= segments.size() || !segments[k]["constant_velocity"].get<bool>() || turns_in(run["path"], k)) continue;
      const double area = t.column("area_m2")[i], depth = t.column("centre_depth_m")[i];
      if (!(depth > std::sqrt(area))) continue;
      const Vec3 n{t.column("normal_x")[i], t.column("normal_y")[i], t.column("normal_z")[i]};
      const Vec3 u{t.column("v_x_m_s")[i], t.column("v_y_m_s")[i], t.column("v_z_m_s")[i]};
      const Vec3 f{t.column("force_x_N")[i], t.column("force_y_N")[i], t.column("force_z_N")[i]};
      const std::optional<RftSample> sample = rft_patch_sample(n, area, depth, u, f);
      if (!sample) continue;
      out.push_back({*sample, fmt::format("{}: {} segment {} patch {}", dir.string(), ar.value("dir", "?"), k, t.column("patch")[i]), k,
                     norm(u), phi0 * json_number(run, "grain_density_kg_m3", run_path)});
      ++taken;
    }
    if (taken == 0) warnings.push_back(fmt::format("{}: {} has no leading patch below the surface; left out", dir.string(), ar.value("dir", "?")));
  });
  return out;
}

// DRFT (Agarwal et al., Sci. Adv. 2021): at one orientation and direction, the resistive
// stress along the motion grows with the speed as sigma = K |z| + lambda rho v^2. Samples of
// the same (beta, gamma), to 0.1 degree, at two speeds or more are fitted by least squares for
// K and lambda; rho is the bed's bulk density phi0 rho_g.
json drft_fits(const std::vector<Sample>& samples) {
  json out = json::array();
  std::vector<bool> used(samples.size(), false);
  for (std::size_t i = 0; i < samples.size(); ++i) {
    if (used[i]) continue;
    std::vector<std::size_t> group;
    for (std::size_t j = i; j < samples.size(); ++j) {
      if (std::fabs(deg(samples[j].rft.beta_rad) - deg(samples[i].rft.beta_rad)) < 0.1 &&
          std::fabs(deg(samples[j].rft.gamma_rad) - deg(samples[i].rft.gamma_rad)) < 0.1) {
        group.push_back(j);
        used[j] = true;
      }
    }
    double v_min = INFINITY, v_max = 0.0;
    for (std::size_t j : group) v_min = std::min(v_min, samples[j].speed_m_s), v_max = std::max(v_max, samples[j].speed_m_s);
    if (group.size() < 2 || !(v_max > v_min * (1.0 + 1e-9))) continue;
    // sigma along the motion (Li's frame: x against the horizontal motion, z up), against
    // [|z|, rho v^2]: the 2 x 2 normal equations.
    const double g = samples[i].rft.gamma_rad;
    double a11 = 0, a12 = 0, a22 = 0, b1 = 0, b2 = 0;
    for (std::size_t j : group) {
      const RftSample& r = samples[j].rft;
      const double along = r.sigma_x_pa * std::cos(g) + r.sigma_z_pa * std::sin(g);
      const double x1 = r.depth_m, x2 = samples[j].bulk_density_kg_m3 * samples[j].speed_m_s * samples[j].speed_m_s;
      a11 += x1 * x1, a12 += x1 * x2, a22 += x2 * x2, b1 += x1 * along, b2 += x2 * along;
    }
    const double det = a11 * a22 - a12 * a12;
    if (!(std::fabs(det) > 1e-12 * a11 * a22)) continue;  // the depths and speeds do not separate the two terms
    out.push_back({{"beta_deg", deg(samples[i].rft.beta_rad)},
                   {"gamma_deg", deg(g)},
                   {"samples", group.size()},
                   {"speeds_m_s", {v_min, v_max}},
                   {"k_n_m3", (a22 * b1 - a12 * b2) / det},
                   {"lambda", (a11 * b2 - a12 * b1) / det}});
  }
  return out;
}

// zeta from a rod study's alpha (docs/rft.md): the study's analysis/summary.json, its alpha and
// the inputs it was made with.
json zeta_from_rod(const std::string& dir, double plate_zeta_n_m3) {
  const fs::path path = fs::path(dir) / "analysis" / "summary.json";
  if (!fs::exists(path)) throw InputError("--rod-study", dir, "must be a rod study analysed by intrude analyze (no analysis/summary.json)");
  const json s = read_json(path);
  if (!s.contains("alpha") || !s["alpha"].is_object() || !s["alpha"].contains("value") || !s["alpha"]["value"].is_number()) {
    throw InputError("--rod-study", dir, "has no alpha yet (pending or not a constant-speed rod study)");
  }
  const json& in = s.at("inputs");
  const double alpha = json_number(s["alpha"], "value", path), alpha_sigma = json_number(s["alpha"], "uncertainty", path);
  const double scale = 4.0 * json_number(in, "friction", path) * json_number(in, "grain_density_kg_m3", path) *
                       json_number(in, "gravity_m_s2", path) / M_PI;
  return {{"study", dir},
          {"alpha", alpha},
          {"alpha_uncertainty", alpha_sigma},
          {"zeta_n_m3", scale * alpha},
          {"zeta_uncertainty_n_m3", scale * alpha_sigma},
          {"plates_over_rod", plate_zeta_n_m3 / (scale * alpha)}};
}

}  // namespace

void fit_rft_model(const std::vector<std::string>& study_dirs, const std::optional<std::string>& out_path,
                   const std::optional<std::string>& rod_study, bool local) {
  std::vector<std::string> warnings;
  std::vector<Sample> samples;
  for (const std::string& d : study_dirs) {
    for (Sample& s : local ? local_samples(d, warnings) : study_samples(d, warnings)) samples.push_back(std::move(s));
  }
  std::vector<RftSample> rft;
  for (const Sample& s : samples) rft.push_back(s.rft);
  const RftFit fit = fit_rft(rft, "STUDY_DIR");
  for (const std::string& w : fit.warnings) warnings.push_back(w);
  json coefficients = json::object(), over_zeta = json::object(), generic = json::object();
  for (std::size_t i = 0; i < 9; ++i) {
    coefficients[kRftCoefficientNames[i]] = fit.coefficients[i];
    over_zeta[kRftCoefficientNames[i]] = fit.coefficients[i] / fit.zeta_n_m3;
    generic[kRftCoefficientNames[i]] = kLiGenericMap[i];
  }
  // A local fit has a sample per patch and window: the list is written up to kListedSamples.
  constexpr std::size_t kListedSamples = 2000;
  json sample_list = json::array();
  for (const Sample& s : samples) {
    if (sample_list.size() == kListedSamples) break;
    const RftAlpha a = rft_alpha(fit.coefficients, s.rft.beta_rad, s.rft.gamma_rad);
    sample_list.push_back({{"run", s.dir},
                           {"beta_deg", deg(s.rft.beta_rad)},
                           {"gamma_deg", deg(s.rft.gamma_rad)},
                           {"centre_depth_m", s.rft.depth_m},
                           {"alpha_x_n_m3", s.rft.sigma_x_pa / s.rft.depth_m},
                           {"alpha_z_n_m3", s.rft.sigma_z_pa / s.rft.depth_m},
                           {"fit_alpha_x_n_m3", a.x},
                           {"fit_alpha_z_n_m3", a.z}});
  }
  json against_li = json::array();
  for (const LiPoint& p : kLiPoints) {
    const double b = p.beta_deg * M_PI / 180.0, g = p.gamma_deg * M_PI / 180.0;
    const RftAlpha ours = rft_alpha(fit.coefficients, b, g), li = rft_alpha(kLiGenericMap, b, g);
    against_li.push_back({{"what", p.what},
                          {"beta_deg", p.beta_deg},
                          {"gamma_deg", p.gamma_deg},
                          {"alpha_z_over_zeta", ours.z / fit.zeta_n_m3},
                          {"alpha_x_over_zeta", ours.x / fit.zeta_n_m3},
                          {"li_alpha_z_over_zeta", li.z},
                          {"li_alpha_x_over_zeta", li.x}});
  }
  json model = {{"kind", "rft"},
                 {"source", local ? "local stress map: each leading patch below the surface a sample" : "plates: each segment's mean force a sample"},
                 {"sample_count", samples.size()},
                      {"form", "Li, Zhang & Goldman, Science 339, 1408 (2013): leading Fourier terms; docs/rft.md"},
                      {"coefficients_n_m3", coefficients},
                      {"coefficients_over_zeta", over_zeta},
                      {"zeta_n_m3", fit.zeta_n_m3},
                      {"rms_residual_n_m3", fit.rms_residual_n_m3},
                      {"fitted_range_deg", {{"beta", {deg(fit.beta_min_rad), deg(fit.beta_max_rad)}}, {"gamma", {deg(fit.gamma_min_rad), deg(fit.gamma_max_rad)}}}},
                      {"samples", sample_list},
                      {"against_li_generic", against_li},
                      {"li_generic_over_zeta", generic},
                      {"drft", local ? json::array() : drft_fits(samples)},
                      {"warnings", warnings},
                      {"studies", study_dirs}};
  if (rod_study) model["zeta_from_rod"] = zeta_from_rod(*rod_study, fit.zeta_n_m3);
  const fs::path out = out_path ? fs::path(*out_path) : fs::path(study_dirs.front()) / "rft_model.json";
  write_file_atomically(out.string(), model.dump(2) + "\n");
  for (const std::string& w : warnings) std::cerr << "warning: " << w << "\n";
  std::cout << out.string() << "\n";
}

}  // namespace intrude

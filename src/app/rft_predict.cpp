#include "app/rft_predict.hpp"

#include <fmt/format.h>

#include <cmath>

#include <nlohmann/json.hpp>

#include "analysis/rft_fit.hpp"
#include "app/analysis_outputs.hpp"
#include "core/error.hpp"
#include "geometry/angles.hpp"
#include "geometry/body_path.hpp"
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

}  // namespace

std::string rft_prediction_csv(const std::string& model_path, const std::string& scenario_path) {
  const RftCoefficients c = read_rft_model(model_path);
  const Scenario sc = load_scenario(parse_toml_file(scenario_path));
  const IntruderSpec& in = sc.intruder;
  if (in.shape != IntruderShape::plate) throw InputError("intruder.shape", scenario_path, "an RFT prediction is for a plate (for now)");
  if (in.dynamic()) throw InputError("intruder.mode", scenario_path, "an RFT prediction follows a prescribed motion: constant speed or a path");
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

#include "app/penetration_analysis.hpp"

#include <fmt/format.h>

#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "analysis/penetration_fit.hpp"
#include "app/analysis_outputs.hpp"
#include "app/analysis_table.hpp"
#include "core/error.hpp"
#include "io/atomic_file.hpp"
#include "io/csv_table.hpp"

namespace intrude {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

PenetrationTrace read_penetration_trace(const fs::path& path, double start_time_s) {
  const CsvTable t = CsvTable::read(path.string());
  PenetrationTrace trace;
  trace.time_s = t.column("time_s");
  for (double& time : trace.time_s) time -= start_time_s;
  trace.depth_m = t.column("depth_m");
  trace.speed_m_s = t.column("speed_m_s");
  trace.force_z_N = t.column("force_z_N");
  trace.contacts = t.column("contacts");
  return trace;
}

// The alpha of a constant-speed study on the same bed (its analysis/summary.json).
std::optional<double> reference_alpha(const json& summary, const fs::path& summary_path) {
  if (!summary.contains("alpha_from") || !summary["alpha_from"].is_string()) return std::nullopt;
  const fs::path path = fs::path(summary["alpha_from"].get<std::string>()) / "analysis" / "summary.json";
  if (!fs::exists(path)) {
    throw InputError("analysis.alpha_from", summary["alpha_from"].get<std::string>(),
                     "must be a finished constant-speed study folder (no " + path.string() + "; named in " + summary_path.string() + ")");
  }
  const json reference = read_json(path);
  if (!reference.contains("alpha") || !reference["alpha"].is_object() || !reference["alpha"]["value"].is_number()) {
    throw InputError("analysis.alpha_from", path.string(), "holds no alpha (is it a constant-speed study?)");
  }
  return reference["alpha"]["value"].get<double>();
}

std::optional<double> first_contact_depth(const PenetrationTrace& t) {
  for (std::size_t i = 0; i < t.depth_m.size(); ++i) {
    if (t.contacts[i] > 0.0) return t.depth_m[i];
  }
  return std::nullopt;
}

}  // namespace

void analyze_penetration_study(const fs::path& dir, const json& summary) {
  const fs::path summary_path = dir / "summary.json";
  const std::string mode = summary["mode"].get<std::string>();
  const bool free_flight = mode == "free-flight";
  const std::optional<double> alpha = reference_alpha(summary, summary_path);
  std::string csv =
      "dir,v0_m_s,load_N,mass_kg,final_depth_m,stop_time_s,drop_height_m,total_drop_m,kd_k_N_m,kd_k_uncertainty_N_m,kd_d1_m,"
      "kd_d1_uncertainty_m,kd_rows,kd_contact_depth_m,kd_depth_m,kd_stop_time_s,energy_in_J,grain_work_J,energy_balance_error,"
      "quasistatic_depth_m,final_over_quasistatic\n";
  std::string fitted = "dir,time_s,depth_m,speed_m_s\n";
  json runs = json::array();
  std::vector<double> drops, depths;
  for (const json& run : summary["runs"]) {
    const std::string run_dir = run.value("dir", "");
    const fs::path run_path = dir / run_dir / "run.json";
    const json r = read_json(run_path);
    const double m = json_number(r, "intruder_mass_kg", run_path), g = json_number(r, "gravity_m_s2", run_path);
    const double v0 = json_number(r, "v0_m_s", run_path), load = r.value("load_N", 0.0);
    const double start_time = r.value("start_time_s", 0.0);
    const double start_depth = json_number(r, "surface_z_m", run_path) - json_number(r, "start_tip_z_m", run_path);
    const PenetrationTrace trace = read_penetration_trace(dir / run_dir / "force.csv", start_time);
    const bool stopped = r.value("stopped", false);
    const double stop_time = stopped ? r["stop_time_s"].get<double>() : (trace.time_s.empty() ? 0.0 : trace.time_s.back());
    const double final_depth = json_number(r, "final_depth_m", run_path);
    // Energy: what the intruder brought in (kinetic, and the work of gravity and the applied
    // force down to the stop) against the grains' work, sum of F dz.
    const double energy_in = 0.5 * m * v0 * v0 + (m * g + load) * (final_depth - start_depth);
    const double work = grain_work_J(trace, start_depth, stop_time);
    // Katsuragi & Durian's z is the depth since first contact (the first row with a load): the
    // grains at the top of a poured bed stand above its mean surface.
    const double contact_depth = first_contact_depth(trace).value_or(0.0);
    PenetrationTrace since_contact = trace;
    for (double& z : since_contact.depth_m) z -= contact_depth;
    const std::optional<KatsuragiDurianFit> kd = fit_katsuragi_durian(since_contact, m, stop_time);
    std::optional<PenetrationOutcome> back;
    std::vector<PenetrationPoint> path;
    if (kd) {
      back = integrate_katsuragi_durian(m, g, load, kd->k_N_m, kd->d1_m, start_depth - contact_depth, v0,
                                        10.0 * std::max(stop_time, 1e-3), &path, std::max(stop_time, 1e-3) / 400.0);
      back->depth_m += contact_depth;
    }
    for (const PenetrationPoint& p : path) {
      fitted += fmt::format("{},{:.6g},{:.6g},{:.6g}\n", run_dir, p.time_s, p.depth_m + contact_depth, p.speed_m_s);
    }
    const double drop = free_flight ? v0 * v0 / (2.0 * g) : 0.0;
    double quasistatic = NAN;
    if (alpha) {
      const double fz_per_depth = *alpha * r.value("friction", 0.3) * r.value("grain_density_kg_m3", 3000.0) * g *
                                  std::pow(r.value("diameter_m", 0.02), 2);
      quasistatic = (load + m * g) / fz_per_depth;
    }
    if (free_flight && stopped) {
      drops.push_back(drop + final_depth);
      depths.push_back(final_depth);
    }
    csv += fmt::format("{},{:g},{:g},{:g},{:.6g},{},{:.6g},{:.6g},{},{},{},{},{},{:.6g},{},{},{:.6g},{:.6g},{:.4g},{},{}\n", run_dir, v0, load, m,
                       final_depth, stopped ? fmt::format("{:.6g}", stop_time) : "", drop, drop + final_depth,
                       kd ? fmt::format("{:.6g}", kd->k_N_m) : "", kd ? fmt::format("{:.3g}", kd->k_uncertainty_N_m) : "",
                       kd ? fmt::format("{:.6g}", kd->d1_m) : "", kd ? fmt::format("{:.3g}", kd->d1_uncertainty_m) : "",
                       kd ? std::to_string(kd->rows) : "", contact_depth, back ? fmt::format("{:.6g}", back->depth_m) : "",
                       back && back->stopped ? fmt::format("{:.6g}", back->time_s) : "", energy_in, work,
                       (work - energy_in) / energy_in, std::isfinite(quasistatic) ? fmt::format("{:.6g}", quasistatic) : "",
                       std::isfinite(quasistatic) ? fmt::format("{:.4g}", final_depth / quasistatic) : "");
    json entry = {{"dir", run_dir},
                  {"v0_m_s", v0},
                  {"load_N", load},
                  {"mass_kg", m},
                  {"stopped", stopped},
                  {"final_depth_m", final_depth},
                  {"stop_time_s", stopped ? json(stop_time) : json(nullptr)},
                  {"energy_in_J", energy_in},
                  {"grain_work_J", work},
                  {"energy_balance_error", (work - energy_in) / energy_in},
                  {"quasistatic_depth_m", number_or_null(quasistatic)}};
    if (kd) {
      entry["katsuragi_durian"] = {{"k_N_m", kd->k_N_m},   {"k_uncertainty_N_m", kd->k_uncertainty_N_m},
                                   {"d1_m", kd->d1_m},     {"d1_uncertainty_m", kd->d1_uncertainty_m},
                                   {"rows", kd->rows},     {"rms_residual_N", kd->rms_residual_N},
                                   {"contact_depth_m", contact_depth},
                                   {"depth_m", back->depth_m}, {"stop_time_s", back->stopped ? json(back->time_s) : json(nullptr)}};
    } else {
      entry["katsuragi_durian"] = nullptr;
    }
    runs.push_back(entry);
  }
  json out = {{"mode", mode}, {"runs", runs}, {"alpha_reference", alpha ? json(*alpha) : json(nullptr)}};
  if (free_flight) {
    const std::optional<LogSlope> u = log_log_slope(drops, depths);
    out["uehara_slope"] = u ? json{{"slope", u->slope}, {"uncertainty", u->uncertainty}, {"prefactor_m", u->prefactor}, {"expected", 1.0 / 3.0}}
                            : json(nullptr);
  }
  const fs::path analysis = dir / "analysis";
  fs::create_directories(analysis);
  write_file_atomically((analysis / "penetration.csv").string(), csv);
  write_file_atomically((analysis / "katsuragi_durian_fits.csv").string(), fitted);
  write_file_atomically((analysis / "summary.json").string(), out.dump(2) + "\n");
}

}  // namespace intrude

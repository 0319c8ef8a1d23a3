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

struct ReferenceAlpha {
  std::optional<double> alpha;
  bool pending = false;  // the reference study's alpha waits for its own missing runs
};

// The alpha of a constant-speed study on the same bed (its analysis/summary.json).
ReferenceAlpha reference_alpha(const json& summary, const fs::path& summary_path) {
  if (!summary.contains("alpha_from") || !summary["alpha_from"].is_string()) return {};
  const fs::path path = fs::path(summary["alpha_from"].get<std::string>()) / "analysis" / "summary.json";
  if (!fs::exists(path)) {
    throw InputError("analysis.alpha_from", summary["alpha_from"].get<std::string>(),
                     "must be a finished constant-speed study folder (no " + path.string() + "; named in " + summary_path.string() + ")");
  }
  const json reference = read_json(path);
  if (reference.contains("alpha") && reference["alpha"].is_object() && reference["alpha"].value("pending", false)) {
    return {std::nullopt, true};
  }
  if (!reference.contains("alpha") || !reference["alpha"].is_object() || !reference["alpha"]["value"].is_number()) {
    throw InputError("analysis.alpha_from", path.string(), "holds no alpha (is it a constant-speed study?)");
  }
  return {reference["alpha"]["value"].get<double>(), false};
}

// A run not yet done: its entry names it, every number pending.
json pending_entry(const StudyTask& task, const json& run) {
  json entry = {{"dir", task.dir}, {"v0_m_s", task.v0_m_s}, {"load_N", run.value("load_N", 0.0)}, {"pending", true}};
  for (const char* key : {"mass_kg", "stopped", "final_depth_m", "stop_time_s", "energy_in_J", "grain_work_J", "energy_balance_error",
                          "quasistatic_depth_m", "katsuragi_durian"}) {
    entry[key] = nullptr;
  }
  return entry;
}

std::optional<double> first_contact_depth(const PenetrationTrace& t) {
  for (std::size_t i = 0; i < t.depth_m.size(); ++i) {
    if (t.contacts[i] > 0.0) return t.depth_m[i];
  }
  return std::nullopt;
}

// One run's measurements and fits.
struct RunPenetration {
  std::string dir;
  double v0 = 0.0, load = 0.0, mass = 0.0, final_depth = 0.0, stop_time = 0.0, drop = 0.0;
  double energy_in = 0.0, work = 0.0, contact_depth = 0.0, quasistatic = NAN;
  bool stopped = false;
  std::optional<KatsuragiDurianFit> kd;
  std::optional<PenetrationOutcome> back;  // the fitted law integrated from the run's start
  std::vector<PenetrationPoint> path;
};

RunPenetration analyze_run(const fs::path& dir, const json& run, const std::optional<double>& alpha, bool free_flight) {
  RunPenetration out;
  out.dir = run.value("dir", "");
  const fs::path run_path = dir / out.dir / "run.json";
  const json r = read_json(run_path);
  const double m = json_number(r, "intruder_mass_kg", run_path), g = json_number(r, "gravity_m_s2", run_path);
  out.mass = m;
  out.v0 = json_number(r, "v0_m_s", run_path);
  out.load = r.value("load_N", 0.0);
  const double start_time = r.value("start_time_s", 0.0);
  const double start_depth = json_number(r, "surface_z_m", run_path) - json_number(r, "start_tip_z_m", run_path);
  const PenetrationTrace trace = read_penetration_trace(dir / out.dir / "force.csv", start_time);
  out.stopped = r.value("stopped", false);
  out.stop_time = out.stopped ? r["stop_time_s"].get<double>() : (trace.time_s.empty() ? 0.0 : trace.time_s.back());
  out.final_depth = json_number(r, "final_depth_m", run_path);
  // Energy: what the intruder brought in (kinetic, and the work of gravity and the applied
  // force down to the stop) against the grains' work, sum of F dz.
  out.energy_in = 0.5 * m * out.v0 * out.v0 + (m * g + out.load) * (out.final_depth - start_depth);
  out.work = grain_work_J(trace, start_depth, out.stop_time);
  // Katsuragi & Durian's z is the depth since first contact (the first row with a load): the
  // grains at the top of a poured bed stand above its mean surface.
  out.contact_depth = first_contact_depth(trace).value_or(0.0);
  PenetrationTrace since_contact = trace;
  for (double& z : since_contact.depth_m) z -= out.contact_depth;
  out.kd = fit_katsuragi_durian(since_contact, m, out.stop_time);
  if (out.kd) {
    out.back = integrate_katsuragi_durian(m, g, out.load, out.kd->k_N_m, out.kd->d1_m, start_depth - out.contact_depth, out.v0,
                                          10.0 * std::max(out.stop_time, 1e-3), &out.path, std::max(out.stop_time, 1e-3) / 400.0);
    out.back->depth_m += out.contact_depth;
  }
  out.drop = free_flight ? out.v0 * out.v0 / (2.0 * g) : 0.0;
  if (alpha) {
    const double fz_per_depth = *alpha * r.value("friction", 0.3) * r.value("grain_density_kg_m3", 3000.0) * g *
                                std::pow(r.value("diameter_m", 0.02), 2);
    out.quasistatic = (out.load + m * g) / fz_per_depth;
  }
  return out;
}

std::string csv_row(const RunPenetration& p) {
  const auto& kd = p.kd;
  const auto& back = p.back;
  return fmt::format("{},{:g},{:g},{:g},{:.6g},{},{:.6g},{:.6g},{},{},{},{},{},{:.6g},{},{},{:.6g},{:.6g},{:.4g},{},{}\n", p.dir,
                     p.v0, p.load, p.mass, p.final_depth, p.stopped ? fmt::format("{:.6g}", p.stop_time) : "", p.drop,
                     p.drop + p.final_depth, kd ? fmt::format("{:.6g}", kd->k_N_m) : "",
                     kd ? fmt::format("{:.3g}", kd->k_uncertainty_N_m) : "", kd ? fmt::format("{:.6g}", kd->d1_m) : "",
                     kd ? fmt::format("{:.3g}", kd->d1_uncertainty_m) : "", kd ? std::to_string(kd->rows) : "",
                     p.contact_depth, back ? fmt::format("{:.6g}", back->depth_m) : "",
                     back && back->stopped ? fmt::format("{:.6g}", back->time_s) : "", p.energy_in, p.work,
                     (p.work - p.energy_in) / p.energy_in, std::isfinite(p.quasistatic) ? fmt::format("{:.6g}", p.quasistatic) : "",
                     std::isfinite(p.quasistatic) ? fmt::format("{:.4g}", p.final_depth / p.quasistatic) : "");
}

json json_entry(const RunPenetration& p) {
  json entry = {{"dir", p.dir},
                {"v0_m_s", p.v0},
                {"load_N", p.load},
                {"mass_kg", p.mass},
                {"stopped", p.stopped},
                {"final_depth_m", p.final_depth},
                {"stop_time_s", p.stopped ? json(p.stop_time) : json(nullptr)},
                {"energy_in_J", p.energy_in},
                {"grain_work_J", p.work},
                {"energy_balance_error", (p.work - p.energy_in) / p.energy_in},
                {"quasistatic_depth_m", number_or_null(p.quasistatic)}};
  if (p.kd) {
    const KatsuragiDurianFit& kd = *p.kd;
    entry["katsuragi_durian"] = {{"k_N_m", kd.k_N_m},   {"k_uncertainty_N_m", kd.k_uncertainty_N_m},
                                 {"d1_m", kd.d1_m},     {"d1_uncertainty_m", kd.d1_uncertainty_m},
                                 {"rows", kd.rows},     {"rms_residual_N", kd.rms_residual_N},
                                 {"contact_depth_m", p.contact_depth},
                                 {"depth_m", p.back->depth_m}, {"stop_time_s", p.back->stopped ? json(p.back->time_s) : json(nullptr)}};
  } else {
    entry["katsuragi_durian"] = nullptr;
  }
  return entry;
}

}  // namespace

void analyze_penetration_study(const fs::path& dir, const json& summary, const StudyTasks& tasks) {
  const std::string mode = summary["mode"].get<std::string>();
  const bool free_flight = mode == "free-flight";
  const ReferenceAlpha reference = reference_alpha(summary, dir / "summary.json");
  const std::optional<double>& alpha = reference.alpha;
  std::string csv =
      "dir,v0_m_s,load_N,mass_kg,final_depth_m,stop_time_s,drop_height_m,total_drop_m,kd_k_N_m,kd_k_uncertainty_N_m,kd_d1_m,"
      "kd_d1_uncertainty_m,kd_rows,kd_contact_depth_m,kd_depth_m,kd_stop_time_s,energy_in_J,grain_work_J,energy_balance_error,"
      "quasistatic_depth_m,final_over_quasistatic\n";
  std::string fitted = "dir,time_s,depth_m,speed_m_s\n";
  json runs = json::array();
  std::vector<double> drops, depths;
  for (std::size_t k = 0; k < tasks.tasks.size(); ++k) {
    const json& run = summary["runs"][k];
    if (!tasks.tasks[k].done) {
      runs.push_back(pending_entry(tasks.tasks[k], run));
      continue;
    }
    const RunPenetration p = analyze_run(dir, run, alpha, free_flight);
    for (const PenetrationPoint& point : p.path) {
      fitted += fmt::format("{},{:.6g},{:.6g},{:.6g}\n", p.dir, point.time_s, point.depth_m + p.contact_depth, point.speed_m_s);
    }
    if (free_flight && p.stopped) {
      drops.push_back(p.drop + p.final_depth);
      depths.push_back(p.final_depth);
    }
    csv += csv_row(p);
    runs.push_back(json_entry(p));
    if (reference.pending) {
      runs.back()["quasistatic_depth_m"] = nullptr;
      runs.back()["quasistatic_depth_m_pending"] = true;
    }
  }
  json out = {{"mode", mode}, {"runs", runs}, {"alpha_reference", alpha ? json(*alpha) : json(nullptr)},
              {"missing_tasks", tasks.missing()}};
  if (reference.pending) out["alpha_reference_pending"] = true;
  if (free_flight) {
    const std::optional<LogSlope> u = log_log_slope(drops, depths);
    out["uehara_slope"] = u ? json{{"slope", u->slope}, {"uncertainty", u->uncertainty}, {"prefactor_m", u->prefactor}, {"expected", 1.0 / 3.0}}
                            : json(nullptr);
    // Fitted across every run that stops: it waits for all of them.
    if (!tasks.all_done()) out["uehara_slope"] = {{"slope", nullptr}, {"uncertainty", nullptr}, {"prefactor_m", nullptr},
                                                  {"expected", 1.0 / 3.0}, {"pending", true}};
  }
  const fs::path analysis = dir / "analysis";
  fs::create_directories(analysis);
  write_file_atomically((analysis / "penetration.csv").string(), csv);
  write_file_atomically((analysis / "katsuragi_durian_fits.csv").string(), fitted);
  write_file_atomically((analysis / "summary.json").string(), out.dump(2) + "\n");
}

}  // namespace intrude

#include "app/analyze_command.hpp"

#include "app/analysis_outputs.hpp"
#include "app/analysis_table.hpp"
#include "app/path_analysis.hpp"
#include "app/penetration_analysis.hpp"
#include "app/study_tasks.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <nlohmann/json.hpp>

#include "analysis/bed_slice.hpp"
#include "analysis/flow_findings.hpp"
#include "analysis/force_analysis.hpp"
#include "protocol/analysis_setup.hpp"
#include "protocol/run_outputs.hpp"
#include "core/error.hpp"
#include "io/atomic_file.hpp"
#include "io/csv_table.hpp"
#include "io/vtu_reader.hpp"

namespace intrude {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
}  // namespace

void analyze_study(const std::string& dir_name) {
  const fs::path dir(dir_name);
  if (!fs::is_directory(dir)) throw InputError("DIR", dir_name, "must be a folder written by intrude run");
  const fs::path summary_path = dir / "summary.json";
  const json summary = read_json(summary_path);
  if (!summary.contains("analysis_settings") || !summary.contains("runs") || !summary["runs"].is_array()) {
    throw InputError(summary_path.string(), "(no analysis_settings or runs)", "must be a summary.json written by intrude run");
  }
  const json& runs = summary["runs"];
  const StudyTasks tasks = read_study_tasks(dir, runs);
  // Before anything is written: a refused folder keeps the analysis it had.
  check_one_bed_and_build(dir, tasks);
  if (summary.contains("mode") && summary["mode"] == "path") {
    analyze_path_study(dir, summary, tasks);
    return;
  }
  if (summary.contains("mode") && summary["mode"].is_string() && summary["mode"].get<std::string>() != "constant-speed") {
    analyze_penetration_study(dir, summary, tasks);
    return;
  }
  const ForceAnalysisSettings settings = settings_from_json(summary["analysis_settings"], summary_path.string());
  const double phi0 = json_number(summary, "phi0", summary_path);
  double phi0_unc = kNaN;
  if (fs::exists(dir / "bed.json")) {
    const json bed = read_json(dir / "bed.json");
    if (bed.contains("phi0_uncertainty") && bed["phi0_uncertainty"].is_number()) phi0_unc = bed["phi0_uncertainty"].get<double>();
  }
  // Only the speeds with every realization done are read: the others are pending as a whole.
  std::vector<ForceTrace> traces;
  for (std::size_t k = 0; k < tasks.tasks.size(); ++k) {
    const StudyTask& task = tasks.tasks[k];
    if (task.done && tasks.speed_done(task.v0_m_s)) {
      traces.push_back(read_force_trace(dir / runs[k]["force_csv"].get<std::string>(), task.v0_m_s));
    }
  }
  const std::vector<double> pending_speeds = tasks.pending_speeds();
  const ForceAnalysis a = analyze_forces(traces, settings, pending_speeds);
  const fs::path out = analysis_dir(dir);
  write_force_curves(out, a);
  write_peak_morphology(out, a, settings.rod_diameter_m);
  // A study without the in-situ probes (a plate: protocol/intrusion.hpp) has force curves only.
  const bool in_situ = !(summary.contains("in_situ_analysis") && summary["in_situ_analysis"] == false);
  MovingMassFit moving;
  SurfaceStrips strips;
  if (in_situ) {
    moving = write_statistics(dir, out, runs, tasks, a, settings, phi0);
    std::optional<SnapshotGeometry> geometry;
    if (summary.contains("analysis_geometry")) geometry = geometry_from_json(summary["analysis_geometry"], summary_path.string());
    strips = write_fields(dir, out, runs, tasks, settings, geometry);
  }
  write_file_atomically((out / "summary.json").string(),
                        analysis_summary(a, settings, phi0, phi0_unc, moving, strips, "simulation", tasks.missing()).dump(2) + "\n");
}

void analyze_trace(const TraceOptions& o) {
  auto positive = [](const char* flag, double v) {
    if (!(v > 0.0 && std::isfinite(v))) throw InputError(flag, fmt::format("{:g}", v), "must be > 0");
  };
  positive("--speed", o.v0_m_s);
  positive("--diameter", o.rod_diameter_m);
  positive("--grain-diameter", o.grain_diameter_m);
  positive("--grain-density", o.grain_density_kg_m3);
  positive("--friction", o.friction);
  positive("--gravity", o.gravity_m_s2);
  const CsvTable t = CsvTable::read(o.csv_path);
  ForceTrace trace;
  trace.v0_m_s = o.v0_m_s;
  if (t.has("depth_m")) {
    trace.depth_m = t.column("depth_m");
    trace.time_s = t.has("time_s") ? t.column("time_s") : std::vector<double>(t.rows(), kNaN);
    if (!t.has("time_s")) {
      for (std::size_t i = 0; i < t.rows(); ++i) trace.time_s[i] = trace.depth_m[i] / o.v0_m_s;
    }
  } else if (t.has("time_s")) {
    // Time from first contact at the surface; constant speed gives the depth.
    trace.time_s = t.column("time_s");
    for (double time : trace.time_s) trace.depth_m.push_back(time * o.v0_m_s);
  } else {
    throw InputError(o.csv_path, "(no depth_m or time_s column)", "must have a column depth_m (m) or time_s (s from contact)");
  }
  trace.force_N = t.has("force_N") ? t.column("force_N") : t.column("force_z_N");
  if (t.rows() < 8) throw InputError(o.csv_path, "(" + std::to_string(t.rows()) + " rows)", "must hold at least 8 rows");
  for (std::size_t i = 1; i < trace.depth_m.size(); ++i) {
    if (!(trace.depth_m[i] > trace.depth_m[i - 1])) {
      throw InputError(o.csv_path, fmt::format("row {}", i + 1), "depth (or time) must increase from row to row");
    }
  }
  ForceAnalysisSettings s =
      grain_scaled_settings(o.rod_diameter_m, o.grain_diameter_m, o.grain_density_kg_m3, o.friction, o.gravity_m_s2);
  s.peak_fit_min_speed_m_s = 0.0;  // one speed: no power law to restrict
  const ForceTrace traces[] = {trace};
  const ForceAnalysis a = analyze_forces(traces, s);
  const fs::path out = analysis_dir(o.out_dir);
  write_force_curves(out, a);
  write_peak_morphology(out, a, s.rod_diameter_m);
  write_file_atomically((out / "summary.json").string(),
                        analysis_summary(a, s, o.phi0.value_or(kNaN), kNaN, MovingMassFit{}, SurfaceStrips{}, "measured trace", {}).dump(2) + "\n");
}

}  // namespace intrude

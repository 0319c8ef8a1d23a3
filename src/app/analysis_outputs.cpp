#include "app/analysis_outputs.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "analysis/bed_slice.hpp"
#include "analysis/flow_findings.hpp"
#include "analysis/force_analysis.hpp"
#include "core/error.hpp"
#include "io/atomic_file.hpp"
#include "io/csv_table.hpp"
#include "io/vtu_reader.hpp"
#include "protocol/analysis_setup.hpp"
#include "protocol/run_outputs.hpp"

namespace intrude {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Fields and slices of every run, copied under names that carry the speed, with v_z(depth)
// averaged (packing-weighted) over the strip r/D in [0.75, 1.25].
// v_z(depth) over the strip r/D in [0.75, 1.25], packing-weighted, from a field file.
std::string strip_rows(const CsvTable& field, double v0, double t_tilde, double rod_diameter) {
  std::string rows;
  const auto& r = field.column("r_m");
  const auto& depth = field.column("depth_m");
  const auto& phi = field.column("phi");
  const auto& vz = field.column("v_z_m_s");
  // Rows come depth by depth; sum each depth's strip cells.
  for (std::size_t i = 0; i < field.rows();) {
    double sw = 0.0, swv = 0.0;
    std::size_t j = i;
    for (; j < field.rows() && depth[j] == depth[i]; ++j) {
      const double x = r[j] / rod_diameter;
      if (x >= 0.75 && x <= 1.25 && std::isfinite(vz[j])) {
        const double w = phi[j] * r[j];  // packing times the annulus' circumference
        sw += w;
        swv += w * vz[j];
      }
    }
    rows += fmt::format("{:g},{:g},{},{}\n", v0, t_tilde, csv_number(depth[i]), csv_number(sw > 0.0 ? swv / sw : kNaN));
    i = j;
  }
  return rows;
}

// Saved VTU snapshots of a run, coarse-grained on the in-situ grid: field and slice files
// named by the snapshot's depth.
void snapshot_fields(const fs::path& run_dir, const fs::path& out, double v0, const SnapshotGeometry& geometry,
                     const ForceAnalysisSettings& s, std::string& fields, std::string& slices, std::string& strips) {
  std::vector<fs::path> snapshots;
  for (const auto& entry : fs::directory_iterator(run_dir)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind("grains_depth_", 0) == 0 && entry.path().extension() == ".vtu") snapshots.push_back(entry.path());
  }
  std::sort(snapshots.begin(), snapshots.end());
  for (const fs::path& snapshot : snapshots) {
    const std::string stem = snapshot.stem().string();
    double depth = 0.0;
    try {
      depth = std::stod(stem.substr(std::string("grains_depth_").size()));
    } catch (const std::exception&) {
      throw InputError(snapshot.string(), "(name)", "snapshots are named grains_depth_<depth in m>.vtu");
    }
    const Particles grains = read_grains_vtu(snapshot.string(), s.grain_density_kg_m3);
    const MeridianField field = coarse_grain_field(grains, geometry.domain, geometry.axis, geometry.grid, geometry.kernel_width_m);
    const std::string field_name = fmt::format("field_v{:.3f}_depth{:.4f}.csv", v0, depth);
    const std::string slice_name = fmt::format("slice_v{:.3f}_depth{:.4f}.csv", v0, depth);
    const std::string field_text = field_csv(field, geometry.surface_z_m);
    write_file_atomically((out / field_name).string(), field_text);
    write_file_atomically((out / slice_name).string(), slice_csv(bed_slice(grains, geometry.domain, geometry.axis, geometry.surface_z_m)));
    const double t_tilde = s.t_tilde(depth, v0);
    fields += fmt::format("{:g},{:g},{},{}\n", v0, t_tilde, csv_number(depth), field_name);
    slices += fmt::format("{:g},{:g},{},{}\n", v0, t_tilde, csv_number(depth), slice_name);
    strips += strip_rows(CsvTable::parse(field_text, (out / field_name).string()), v0, t_tilde, s.rod_diameter_m);
  }
}

// The strip's v_z near the surface (depth 0 to 2 d), packing-weighted, from a field file.
double strip_surface_v_z(const CsvTable& field, double rod_diameter, double grain_diameter) {
  const auto& r = field.column("r_m");
  const auto& depth = field.column("depth_m");
  const auto& phi = field.column("phi");
  const auto& vz = field.column("v_z_m_s");
  double sw = 0.0, swv = 0.0;
  for (std::size_t i = 0; i < field.rows(); ++i) {
    const double x = r[i] / rod_diameter;
    if (x >= 0.75 && x <= 1.25 && depth[i] >= 0.0 && depth[i] <= 2.0 * grain_diameter && std::isfinite(vz[i]) &&
        std::isfinite(phi[i])) {
      sw += phi[i] * r[i];
      swv += phi[i] * r[i] * vz[i];
    }
  }
  return sw > 0.0 ? swv / sw : kNaN;
}

}  // namespace

json read_json(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string(), "(missing)", "the file must exist and be readable");
  std::ostringstream text;
  text << in.rdbuf();
  try {
    return json::parse(text.str());
  } catch (const json::parse_error& e) {
    throw InputError(path.string(), "(not valid JSON)", std::string("must be valid JSON: ") + e.what());
  }
}

double json_number(const json& j, const char* key, const fs::path& file) {
  if (!j.is_object() || !j.contains(key) || !j[key].is_number()) {
    throw InputError(file.string(), std::string("(no number ") + key + ")", std::string("must hold a number ") + key);
  }
  return j[key].get<double>();
}

std::string csv_number(double v) { return std::isfinite(v) ? fmt::format("{:.9g}", v) : "nan"; }

ForceTrace read_force_trace(const fs::path& path, double v0) {
  const CsvTable t = CsvTable::read(path.string());
  ForceTrace trace;
  trace.v0_m_s = v0;
  trace.time_s = t.column("time_s");
  trace.depth_m = t.column("depth_m");
  trace.force_N = t.column("force_z_N");
  if (t.rows() < 2) throw InputError(path.string(), "(" + std::to_string(t.rows()) + " rows)", "must hold a force curve");
  for (std::size_t i = 1; i < trace.depth_m.size(); ++i) {
    if (!(trace.depth_m[i] > trace.depth_m[i - 1])) {
      throw InputError(path.string(), fmt::format("depth_m at row {}", i + 1), "must increase from row to row");
    }
  }
  return trace;
}

void write_force_curves(const fs::path& out, const ForceAnalysis& a) {
  std::string curves =
      "v0_m_s,depth_m,time_s,t_tilde,force_z_N,force_smoothed_N,force_over_v0sq_N_s2_m2,f_over_fz,peak_excluded,realizations\n";
  for (const SpeedAnalysis& s : a.speeds) {
    const ForceTrace& t = s.mean;
    for (std::size_t i = 0; i < t.depth_m.size(); ++i) {
      curves += fmt::format("{:g},{},{},{},{},{},{},{},{},{}\n", t.v0_m_s, csv_number(t.depth_m[i]), csv_number(t.time_s[i]),
                            csv_number(s.t_tilde[i]), csv_number(t.force_N[i]), csv_number(s.force_smoothed_N[i]),
                            csv_number(s.force_smoothed_N[i] / (t.v0_m_s * t.v0_m_s)), csv_number(s.f_over_fz[i]),
                            s.peak_excluded[i] ? 1 : 0, s.realizations);
    }
  }
  write_file_atomically((out / "force_curves.csv").string(), curves);
}

// The rows from first contact (the first non-zero force: the rod meets grains standing above
// the mean surface before depth 0) down to depth D/2, of each speed's mean curve.
void write_peak_morphology(const fs::path& out, const ForceAnalysis& a, double rod_diameter) {
  std::string text = "v0_m_s,time_after_contact_s,depth_m,force_z_N\n";
  for (const SpeedAnalysis& s : a.speeds) {
    const ForceTrace& t = s.mean;
    std::size_t first = 0;
    while (first < t.force_N.size() && t.force_N[first] == 0.0) ++first;
    for (std::size_t i = first; i < t.depth_m.size() && t.depth_m[i] <= 0.5 * rod_diameter; ++i) {
      const double since = std::isfinite(t.time_s[i]) && std::isfinite(t.time_s[first]) ? t.time_s[i] - t.time_s[first]
                                                                                        : (t.depth_m[i] - t.depth_m[first]) / t.v0_m_s;
      text += fmt::format("{:g},{},{},{}\n", t.v0_m_s, csv_number(since), csv_number(t.depth_m[i]), csv_number(t.force_N[i]));
    }
  }
  write_file_atomically((out / "peak_morphology.csv").string(), text);
}

const SpeedAnalysis* find_speed(const ForceAnalysis& a, double v0) {
  for (const SpeedAnalysis& s : a.speeds) {
    if (s.v0_m_s == v0) return &s;
  }
  return nullptr;
}

const SpeedAnalysis& speed_of(const ForceAnalysis& a, double v0) {
  if (const SpeedAnalysis* s = find_speed(a, v0)) return *s;
  throw RunError(fmt::format("no analysis for v0 = {:g} m/s", v0));
}

// The in-situ statistics of every run, joined with its speed's smoothed mean force at each
// sample depth, and the slope of F against mu g M_moving below the peak.
MovingMassFit write_statistics(const fs::path& dir, const fs::path& out, const json& runs, const StudyTasks& tasks,
                               const ForceAnalysis& a, const ForceAnalysisSettings& s, double phi0) {
  const double v_c = std::sqrt(2.0 * s.gravity_m_s2 * s.grain_diameter_m);
  std::string text =
      "v0_m_s,realization,time_s,depth_m,t_tilde,phi_center,phi_edge,annulus_v_z_m_s,annulus_phi,annulus_dphi,"
      "annulus_dphi_over_v0_vc,fast_momentum_kg_m_s,fast_count,slow_momentum_kg_m_s,slow_count,mean_moving_momentum_kg_m_s,"
      "moving_mass_kg,mu_g_moving_mass_N,fast_momentum_speed_kg_m_s,fast_count_speed,slow_momentum_speed_kg_m_s,"
      "slow_count_speed,moving_mass_speed_kg,far_surface_v_z_m_s,far_moving_mass_kg,force_z_N\n";
  std::vector<double> weight, force;
  MovingMassFit fit;
  bool any = false;
  fit.pending = tasks.statistics_pending();
  for (std::size_t k = 0; k < tasks.tasks.size(); ++k) {
    const StudyTask& task = tasks.tasks[k];
    if (!task.has_statistics) continue;
    const double v0 = task.v0_m_s;
    const int realization = task.realization;
    if (!task.done) {
      if (realization == 0) {
        FlowFindings placeholder;
        placeholder.v0_m_s = v0;
        fit.flow.push_back({placeholder, true});
      }
      continue;
    }
    const CsvTable t = CsvTable::read((dir / runs[k]["statistics_csv"].get<std::string>()).string());
    any = true;
    // A speed still missing a realization has no mean force yet: its column is nan.
    const SpeedAnalysis* speed = find_speed(a, v0);
    if (!speed) fit.pending = true;
    const double exclusion = speed ? speed->peak_depth_m + s.peak_exclusion_m : kNaN;
    const char* names[] = {"time_s", "depth_m", "t_tilde", "phi_center", "phi_edge", "annulus_v_z_m_s", "annulus_phi",
                           "fast_momentum_kg_m_s", "fast_count", "slow_momentum_kg_m_s", "slow_count",
                           "mean_moving_momentum_kg_m_s", "moving_mass_kg", "fast_momentum_speed_kg_m_s", "fast_count_speed",
                           "slow_momentum_speed_kg_m_s", "slow_count_speed", "moving_mass_speed_kg", "far_surface_v_z_m_s",
                           "far_moving_mass_kg"};
    std::vector<const std::vector<double>*> c;
    for (const char* name : names) c.push_back(&t.column(name));
    const auto& depth = *c[1];
    const auto& aphi = *c[6];
    const auto& mass = *c[12];
    const auto& far_mass = *c[19];
    if (realization == 0) fit.flow.push_back({flow_findings({v0, *c[2], aphi, *c[7], *c[11]}, phi0), false});
    for (std::size_t i = 0; i < t.rows(); ++i) {
      const double dphi = aphi[i] - phi0;
      const double mu_g_m = s.friction * s.gravity_m_s2 * mass[i];
      const double f = speed ? smoothed_force_at(*speed, depth[i]) : kNaN;
      std::string row = fmt::format("{:g},{},{},{},{},{},{},{},{},{},{}", v0, realization, csv_number((*c[0])[i]), csv_number(depth[i]),
                                    csv_number((*c[2])[i]), csv_number((*c[3])[i]), csv_number((*c[4])[i]),
                                    csv_number((*c[5])[i]), csv_number(aphi[i]), csv_number(dphi), csv_number(dphi / (v0 / v_c)));
      for (std::size_t col = 7; col <= 12; ++col) row.append(",").append(csv_number((*c[col])[i]));
      row.append(",").append(csv_number(mu_g_m));
      for (std::size_t col = 13; col < c.size(); ++col) row.append(",").append(csv_number((*c[col])[i]));
      text.append(row).append(",").append(csv_number(f)).append("\n");
      if (std::isfinite(mass[i])) fit.max_moving_mass_kg = std::max(fit.max_moving_mass_kg, mass[i]);
      if (mass[i] > 0.0 && std::isfinite(far_mass[i])) fit.max_far_fraction = std::max(fit.max_far_fraction, far_mass[i] / mass[i]);
      if (depth[i] > exclusion && std::isfinite(f) && std::isfinite(mu_g_m)) {
        weight.push_back(mu_g_m);
        force.push_back(f);
      }
    }
  }
  if (!any) return fit;
  write_file_atomically((out / "statistics.csv").string(), text);
  if (fit.pending) return fit;
  const Estimate slope = fit_through_origin(weight, force);
  if (std::isfinite(slope.value)) fit.slope = slope;
  return fit;
}

SurfaceStrips write_fields(const fs::path& dir, const fs::path& out, const json& runs, const StudyTasks& tasks,
                           const ForceAnalysisSettings& settings, const std::optional<SnapshotGeometry>& geometry) {
  SurfaceStrips surface;
  const double rod_diameter = settings.rod_diameter_m;
  std::string fields = "v0_m_s,t_tilde,tip_depth_m,file\n", slices = "v0_m_s,t_tilde,tip_depth_m,file\n";
  std::string strips = "v0_m_s,t_tilde,depth_m,v_z_m_s\n";
  for (std::size_t k = 0; k < tasks.tasks.size(); ++k) {
    if (!tasks.tasks[k].done || !runs[k].contains("frames_csv")) continue;
    if (runs[k].contains("realization") && runs[k]["realization"] != 0) continue;  // the first realization's fields
    const fs::path index = dir / runs[k]["frames_csv"].get<std::string>();
    const CsvTable frames = CsvTable::read(index.string());
    const double v0 = tasks.tasks[k].v0_m_s;
    const auto& tt = frames.column("t_tilde");
    const auto& tip = frames.column("tip_depth_m");
    for (std::size_t f = 0; f < frames.rows(); ++f) {
      const std::string field_name = fmt::format("field_v{:.3f}_t{:.2f}.csv", v0, tt[f]);
      const std::string slice_name = fmt::format("slice_v{:.3f}_t{:.2f}.csv", v0, tt[f]);
      const fs::path run_dir = index.parent_path();
      const fs::path field_src = run_dir / field_file_name(tt[f]);
      const fs::path slice_src = run_dir / slice_file_name(tt[f]);
      const CsvTable field = CsvTable::read(field_src.string());
      (void)CsvTable::read(slice_src.string());
      std::error_code ec;
      fs::copy_file(field_src, out / field_name, fs::copy_options::overwrite_existing, ec);
      if (!ec) fs::copy_file(slice_src, out / slice_name, fs::copy_options::overwrite_existing, ec);
      if (ec) throw RunError("cannot copy into " + out.string() + ": " + ec.message());
      fields += fmt::format("{:g},{:g},{},{}\n", v0, tt[f], csv_number(tip[f]), field_name);
      slices += fmt::format("{:g},{:g},{},{}\n", v0, tt[f], csv_number(tip[f]), slice_name);
      strips += strip_rows(field, v0, tt[f], rod_diameter);
      surface[v0].first.push_back(tt[f]);
      surface[v0].second.push_back(strip_surface_v_z(field, rod_diameter, settings.grain_diameter_m));
    }
    if (geometry) snapshot_fields(index.parent_path(), out, v0, *geometry, settings, fields, slices, strips);
  }
  write_file_atomically((out / "fields.csv").string(), fields);
  write_file_atomically((out / "slices.csv").string(), slices);
  write_file_atomically((out / "strips.csv").string(), strips);
  return surface;
}

fs::path analysis_dir(const fs::path& dir) {
  const fs::path out = dir / "analysis";
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec) throw InputError(out.string(), "(cannot be created)", ec.message());
  return out;
}

}  // namespace intrude

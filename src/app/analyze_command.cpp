#include "app/analyze_command.hpp"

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

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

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

json number_or_null(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }
json estimate_json(const std::optional<Estimate>& e) {
  if (!e) return {{"value", nullptr}, {"uncertainty", nullptr}};
  return {{"value", number_or_null(e->value)}, {"uncertainty", number_or_null(e->uncertainty)}};
}
std::string csv_number(double v) { return std::isfinite(v) ? fmt::format("{:.9g}", v) : "nan"; }

// One line of the report's table: our number beside the paper's. It passes when the paper's
// value lies within its stated range plus two of our standard deviations.
json table_row(const char* quantity, const char* label, const std::optional<Estimate>& ours, double paper, double paper_unc,
               const char* paper_text, const std::string& note) {
  json row = {{"quantity", quantity}, {"label", label}, {"paper", paper}, {"paper_uncertainty", paper_unc},
              {"paper_text", paper_text}, {"note", note}};
  if (ours && std::isfinite(ours->value)) {
    const double unc = std::isfinite(ours->uncertainty) ? ours->uncertainty : 0.0;
    row["ours"] = ours->value;
    row["uncertainty"] = number_or_null(ours->uncertainty);
    row["pass"] = std::abs(ours->value - paper) <= paper_unc + 2.0 * unc;
  } else {
    row["ours"] = nullptr;
    row["uncertainty"] = nullptr;
    row["pass"] = nullptr;
  }
  return row;
}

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

json estimate_pair(const Estimate& e) { return {{"value", number_or_null(e.value)}, {"uncertainty", number_or_null(e.uncertainty)}}; }

json alpha_fit_json(const std::optional<AlphaFit>& f) {
  if (!f) return nullptr;
  return {{"alpha", estimate_pair(f->alpha)},
          {"alpha_free", estimate_pair(f->alpha_free)},
          {"intercept_N", estimate_pair(f->intercept_N)},
          {"window_m", json::array({f->window_m.first, f->window_m.second})}};
}

json speeds_json(const ForceAnalysis& a) {
  json speeds = json::array();
  for (const SpeedAnalysis& s : a.speeds) {
    speeds.push_back({{"v0_m_s", s.v0_m_s},
                      {"realizations", s.realizations},
                      {"peak_force_N", number_or_null(s.peak_force_N.value)},
                      {"peak_force_uncertainty_N", number_or_null(s.peak_force_N.uncertainty)},
                      {"peak_depth_m", number_or_null(s.peak_depth_m)},
                      {"peak_quasi_static_N", number_or_null(s.peak_quasi_static_N)},
                      {"alpha_fit", alpha_fit_json(s.alpha_fit)},
                      {"realization_alpha", s.realization_alpha},
                      {"alpha_late", s.alpha_late ? number_or_null(s.alpha_late->value) : json(nullptr)},
                      {"alpha_late_uncertainty", s.alpha_late ? number_or_null(s.alpha_late->uncertainty) : json(nullptr)},
                      {"crossover_t_tilde", s.crossover ? number_or_null(s.crossover->crossover.value) : json(nullptr)},
                      {"crossover_t_tilde_uncertainty", s.crossover ? number_or_null(s.crossover->crossover.uncertainty) : json(nullptr)},
                      {"max_t_tilde", s.t_tilde.empty() ? json(nullptr) : number_or_null(s.t_tilde.back())},
                      {"first_reach_t_tilde", s.first_reach_t_tilde ? json(*s.first_reach_t_tilde) : json(nullptr)}});
  }
  return speeds;
}

json peak_law_json(const ForceAnalysis& a) {
  if (!a.peak_law) return {{"prefactor", nullptr}, {"exponent", nullptr}, {"exponent_uncertainty", nullptr}};
  return {{"prefactor", a.peak_law->prefactor()},
          {"exponent", a.peak_law->exponent},
          {"exponent_uncertainty", number_or_null(std::sqrt(a.peak_law->var_exponent))}};
}

std::optional<Estimate> exponent_estimate(const ForceAnalysis& a) {
  if (!a.peak_law) return std::nullopt;
  return Estimate{a.peak_law->exponent, std::sqrt(a.peak_law->var_exponent)};
}

const SpeedAnalysis& speed_of(const ForceAnalysis& a, double v0) {
  for (const SpeedAnalysis& s : a.speeds) {
    if (s.v0_m_s == v0) return s;
  }
  throw RunError(fmt::format("no analysis for v0 = {:g} m/s", v0));
}

struct MovingMassFit {
  std::optional<Estimate> slope;
  double max_moving_mass_kg = 0.0;  // the largest M_moving of any sample
  double max_far_fraction = 0.0;    // the largest share of M_moving in the far field
  std::vector<FlowFindings> flow;   // per speed, from its first realization
};

// The in-situ statistics of every run, joined with its speed's smoothed mean force at each
// sample depth, and the slope of F against mu g M_moving below the peak.
MovingMassFit write_statistics(const fs::path& dir, const fs::path& out, const json& runs, std::span<const ForceTrace> traces,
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
  for (std::size_t k = 0; k < traces.size(); ++k) {
    if (!runs[k].contains("statistics_csv")) continue;
    const CsvTable t = CsvTable::read((dir / runs[k]["statistics_csv"].get<std::string>()).string());
    any = true;
    const double v0 = traces[k].v0_m_s;
    const int realization = runs[k].contains("realization") && runs[k]["realization"].is_number_integer()
                                ? runs[k]["realization"].get<int>() : 0;
    const SpeedAnalysis& speed = speed_of(a, v0);
    const double exclusion = speed.peak_depth_m + s.peak_exclusion_m;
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
    if (realization == 0) fit.flow.push_back(flow_findings({v0, *c[2], aphi, *c[7], *c[11]}, phi0));
    for (std::size_t i = 0; i < t.rows(); ++i) {
      const double dphi = aphi[i] - phi0;
      const double mu_g_m = s.friction * s.gravity_m_s2 * mass[i];
      const double f = smoothed_force_at(speed, depth[i]);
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
  const Estimate slope = fit_through_origin(weight, force);
  if (std::isfinite(slope.value)) fit.slope = slope;
  return fit;
}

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

// Per speed, the strip's near-surface v_z at each frame's t~ (the first realization's frames).
using SurfaceStrips = std::map<double, std::pair<std::vector<double>, std::vector<double>>>;

SurfaceStrips write_fields(const fs::path& dir, const fs::path& out, const json& runs, std::span<const ForceTrace> traces,
                           const ForceAnalysisSettings& settings, const std::optional<SnapshotGeometry>& geometry) {
  SurfaceStrips surface;
  const double rod_diameter = settings.rod_diameter_m;
  std::string fields = "v0_m_s,t_tilde,tip_depth_m,file\n", slices = "v0_m_s,t_tilde,tip_depth_m,file\n";
  std::string strips = "v0_m_s,t_tilde,depth_m,v_z_m_s\n";
  for (std::size_t k = 0; k < traces.size(); ++k) {
    if (!runs[k].contains("frames_csv")) continue;
    if (runs[k].contains("realization") && runs[k]["realization"] != 0) continue;  // the first realization's fields
    const fs::path index = dir / runs[k]["frames_csv"].get<std::string>();
    const CsvTable frames = CsvTable::read(index.string());
    const double v0 = traces[k].v0_m_s;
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

json inputs_json(const ForceAnalysisSettings& s, double phi0, double phi0_unc, const char* source) {
  return {{"diameter_m", s.rod_diameter_m},
          {"grain_diameter_m", s.grain_diameter_m},
          {"grain_density_kg_m3", s.grain_density_kg_m3},
          {"friction", s.friction},
          {"gravity_m_s2", s.gravity_m_s2},
          {"phi0", number_or_null(phi0)},
          {"phi0_uncertainty", number_or_null(phi0_unc)},
          {"v_c_definition_m_s", std::sqrt(2.0 * s.gravity_m_s2 * s.grain_diameter_m)},
          {"source", source}};
}

// The flow findings' rows (docs/analysis.md, "Flow findings"): over the speeds that reach
// t~ = 1.5, or, for the dilation's collapse, those at 2 v_c or more.
void flow_rows(json& table, json& flow, const MovingMassFit& moving, const SurfaceStrips& strips, double v_c) {
  std::vector<double> dilation_per_vc, fast_peaks, exponents, exponent_var, sign_changes;
  double max_dilation = -1.0;
  std::string dilation_note, peak_note, exponent_note, sign_note;
  for (const FlowFindings& f : moving.flow) {
    json j = {{"v0_m_s", f.v0_m_s}, {"max_t_tilde", f.max_t_tilde}};
    j["max_dilation"] = f.max_dilation ? number_or_null(*f.max_dilation) : json(nullptr);
    j["max_dilation_t_tilde"] = f.max_dilation_t_tilde ? number_or_null(*f.max_dilation_t_tilde) : json(nullptr);
    j["fast_momentum_peak_t_tilde"] = f.fast_momentum_peak_t_tilde ? number_or_null(*f.fast_momentum_peak_t_tilde) : json(nullptr);
    j["mean_momentum_exponent"] = f.mean_momentum_exponent ? estimate_pair(*f.mean_momentum_exponent) : json(nullptr);
    const auto strip = strips.find(f.v0_m_s);
    std::optional<double> sign;
    if (strip != strips.end()) {
      sign = sign_change_t_tilde(strip->second.first, strip->second.second);
      j["strip_surface_t_tilde"] = strip->second.first;
      j["strip_surface_v_z_m_s"] = strip->second.second;
    }
    j["strip_sign_change_t_tilde"] = sign ? json(*sign) : json(nullptr);
    flow.push_back(j);
    const bool reaches = f.max_t_tilde >= 1.5;
    if (f.max_dilation && f.max_t_tilde >= 1.0) {
      max_dilation = std::max(max_dilation, *f.max_dilation);
      dilation_note += fmt::format("{}{:g} m/s: {:.1f}", dilation_note.empty() ? "" : "; ", f.v0_m_s, 100.0 * *f.max_dilation);
      if (f.v0_m_s >= 2.0 * v_c) dilation_per_vc.push_back(*f.max_dilation / (f.v0_m_s / v_c));
    }
    if (reaches && f.fast_momentum_peak_t_tilde) {
      fast_peaks.push_back(*f.fast_momentum_peak_t_tilde);
      peak_note += fmt::format("{}{:g} m/s: {:.2f}", peak_note.empty() ? "" : "; ", f.v0_m_s, *f.fast_momentum_peak_t_tilde);
    }
    if (reaches && f.mean_momentum_exponent) {
      exponents.push_back(f.mean_momentum_exponent->value);
      exponent_var.push_back(f.mean_momentum_exponent->uncertainty * f.mean_momentum_exponent->uncertainty);
      exponent_note += fmt::format("{}{:g} m/s: {:.2f}", exponent_note.empty() ? "" : "; ", f.v0_m_s, f.mean_momentum_exponent->value);
    }
    if (sign) {
      sign_changes.push_back(*sign);
      sign_note += fmt::format("{}{:g} m/s: {:.2f}", sign_note.empty() ? "" : "; ", f.v0_m_s, *sign);
    }
  }
  auto mean_of = [](const std::vector<double>& v) -> std::optional<Estimate> {
    if (v.empty()) return std::nullopt;
    Estimate e = mean_and_error(v);
    if (!std::isfinite(e.uncertainty)) e.uncertainty = 0.0;
    return e;
  };
  std::optional<Estimate> dilation;
  if (max_dilation >= 0.0) dilation = Estimate{100.0 * max_dilation, 0.0};
  table.push_back(table_row("annulus_dilation", "largest dilation of the annulus before t̃ = 1 (percentage points)", dilation, 4.0,
                            1.0, "\"up to four percentage points\" (± 1 read from Fig. 3d)",
                            dilation_note.empty() ? "no speed reaches t̃ = 1" : "per speed, " + dilation_note));
  std::optional<Estimate> spread;
  if (dilation_per_vc.size() >= 2) {
    const Estimate m = mean_and_error(dilation_per_vc);
    spread = Estimate{m.uncertainty * std::sqrt(static_cast<double>(dilation_per_vc.size())) / m.value, 0.0};
  }
  table.push_back(table_row("dilation_collapse", "spread of the largest dilation over v0/v_c (relative standard deviation)", spread,
                            0.0, 0.25, "collapses (Fig. 3e; ± 0.25 read from it)",
                            fmt::format("{} speeds at 2 v_c or more", dilation_per_vc.size())));
  table.push_back(table_row("strip_sign_change", "t̃ where the strip's v_z near the surface turns negative", mean_of(sign_changes), 1.0,
                            0.3, "\"from positive to negative once t̃ > 1\" (between its frames 0.7 and 1.3)",
                            sign_note.empty() ? "no frame pair shows the change" : "per speed, " + sign_note));
  table.push_back(table_row("fast_momentum_peak", "t̃ where the fastest grains' momentum is largest", mean_of(fast_peaks), 1.0, 0.2,
                            "\"decreases sharply at t̃ = 1\" (± 0.2 read from Fig. 5a)",
                            peak_note.empty() ? "no speed reaches t̃ = 1.5" : "speeds reaching t̃ = 1.5, " + peak_note));
  table.push_back(table_row("mean_momentum_exponent", "exponent of the mean momentum per moving grain against t̃ past 1",
                            mean_of(exponents), -1.0, 0.2, "\"a 1/t̃ relationship\" (± 0.2 read from Fig. 5c)",
                            exponent_note.empty() ? "no speed reaches t̃ = 1.5" : "speeds reaching t̃ = 1.5, " + exponent_note));
}

json analysis_summary(const ForceAnalysis& a, const ForceAnalysisSettings& s, double phi0, double phi0_unc,
                      const MovingMassFit& moving, const SurfaceStrips& strips, const char* source) {
  json table = json::array();
  std::optional<Estimate> alpha;
  if (a.alpha) alpha = a.alpha->alpha;
  table.push_back(table_row(
      "alpha", "α in F_z = α μ ρ_g g D² z (through the origin)", alpha, 35.0, 5.0, "35 ± 5",
      a.alpha ? fmt::format("the slowest speed ({:g} m/s), {:.1f}–{:.1f} mm: past its peak, 2 D above the floor; free line: "
                            "α = {:.1f} ± {:.1f}, intercept {:.2f} ± {:.2f} N",
                            a.alpha_speed_m_s, 1e3 * a.alpha->window_m.first, 1e3 * a.alpha->window_m.second,
                            a.alpha->alpha_free.value, a.alpha->alpha_free.uncertainty, a.alpha->intercept_N.value,
                            a.alpha->intercept_N.uncertainty)
              : std::string("the slowest speed has no long enough part past its peak and above the floor")));
  std::string peak_speeds;
  int realizations = 0;
  for (const SpeedAnalysis& sp : a.speeds) {
    if (sp.v0_m_s >= s.peak_fit_min_speed_m_s) peak_speeds += fmt::format("{}{:g}", peak_speeds.empty() ? "" : ", ", sp.v0_m_s);
    realizations = std::max(realizations, sp.realizations);
  }
  table.push_back(table_row("peak_exponent", "exponent n of F_peak − F_qs ∝ v0ⁿ", exponent_estimate(a), 2.0, 0.1,
                            "2 (read from the paper's figure: ± 0.1)",
                            fmt::format("speeds {} m/s, up to {} realizations each", peak_speeds, realizations)));
  table.push_back(table_row("crossover_t_tilde", "crossover t̃ where F/F_z joins 1", a.crossover_t_tilde, 1.0, 0.1,
                            "1 (read from the paper's figure: ± 0.1)", "hinge fit of F/F_z, weighted over the speeds"));
  for (const SpeedAnalysis& sp : a.speeds) {
    std::optional<Estimate> c;
    if (sp.crossover) c = sp.crossover->crossover;
    table.push_back(table_row("crossover_t_tilde_speed", "", c, 1.0, 0.1, "1",
                              fmt::format("v0 = {:g} m/s, reaches t̃ = {:.2f}", sp.v0_m_s, sp.t_tilde.empty() ? 0.0 : sp.t_tilde.back())));
    table.back()["label"] = fmt::format("crossover t̃ at v0 = {:g} m/s", sp.v0_m_s);
    table.back()["v0_m_s"] = sp.v0_m_s;
  }
  std::optional<Estimate> phi;
  if (std::isfinite(phi0)) phi = Estimate{phi0, std::isfinite(phi0_unc) ? phi0_unc : 0.0};
  table.push_back(table_row("phi0", "bed packing fraction φ0", phi, 0.61, 0.01, "≈ 0.61", "bulk of the settled bed"));
  table.push_back(table_row("moving_mass_slope", "slope of F against μ g M_moving", moving.slope, 1.0, 0.1,
                            "1:1 (read from the paper's figure: ± 0.1)",
                            fmt::format("M_moving: v_z > v0/320; all samples below the peak, every speed; largest M_moving "
                                        "{:.3g} kg, of which up to {:.0f}% in the far field",
                                        moving.max_moving_mass_kg, 100.0 * moving.max_far_fraction)));
  json flow = json::array();
  flow_rows(table, flow, moving, strips, a.v_c_m_s);
  json alpha_json = alpha_fit_json(a.alpha);
  if (a.alpha) {
    alpha_json["value"] = number_or_null(a.alpha->alpha.value);
    alpha_json["uncertainty"] = number_or_null(a.alpha->alpha.uncertainty);
    alpha_json["speed_m_s"] = a.alpha_speed_m_s;
  }
  return {{"inputs", inputs_json(s, phi0, phi0_unc, source)},
          {"speeds", speeds_json(a)},
          {"alpha", alpha_json},
          {"peak_law", peak_law_json(a)},
          {"crossover_t_tilde", estimate_json(a.crossover_t_tilde)},
          {"v_c_m_s", a.v_c_m_s},
          {"moving_mass_slope", estimate_json(moving.slope)},
          {"moving_mass_max_kg", moving.max_moving_mass_kg},
          {"moving_mass_far_fraction_max", moving.max_far_fraction},
          {"flow", flow},
          {"settings", settings_json(s)},
          {"table", table}};
}

fs::path analysis_dir(const fs::path& dir) {
  const fs::path out = dir / "analysis";
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec) throw InputError(out.string(), "(cannot be created)", ec.message());
  return out;
}

}  // namespace

void analyze_study(const std::string& dir_name) {
  const fs::path dir(dir_name);
  if (!fs::is_directory(dir)) throw InputError("DIR", dir_name, "must be a folder written by intrude run");
  const fs::path summary_path = dir / "summary.json";
  const json summary = read_json(summary_path);
  if (!summary.contains("analysis_settings") || !summary.contains("runs") || !summary["runs"].is_array()) {
    throw InputError(summary_path.string(), "(no analysis_settings or runs)", "must be a summary.json written by intrude run");
  }
  const ForceAnalysisSettings settings = settings_from_json(summary["analysis_settings"], summary_path.string());
  const double phi0 = json_number(summary, "phi0", summary_path);
  double phi0_unc = kNaN;
  if (fs::exists(dir / "bed.json")) {
    const json bed = read_json(dir / "bed.json");
    if (bed.contains("phi0_uncertainty") && bed["phi0_uncertainty"].is_number()) phi0_unc = bed["phi0_uncertainty"].get<double>();
  }
  const json& runs = summary["runs"];
  std::vector<ForceTrace> traces;
  for (const json& run : runs) {
    if (!run.is_object() || !run.contains("force_csv") || !run["force_csv"].is_string()) {
      throw InputError(summary_path.string(), "(a run without force_csv)", "every run must name its force.csv");
    }
    traces.push_back(read_force_trace(dir / run["force_csv"].get<std::string>(), json_number(run, "v0_m_s", summary_path)));
  }
  const ForceAnalysis a = analyze_forces(traces, settings);
  const fs::path out = analysis_dir(dir);
  write_force_curves(out, a);
  write_peak_morphology(out, a, settings.rod_diameter_m);
  const MovingMassFit moving = write_statistics(dir, out, runs, traces, a, settings, phi0);
  std::optional<SnapshotGeometry> geometry;
  if (summary.contains("analysis_geometry")) geometry = geometry_from_json(summary["analysis_geometry"], summary_path.string());
  const SurfaceStrips strips = write_fields(dir, out, runs, traces, settings, geometry);
  write_file_atomically((out / "summary.json").string(),
                        analysis_summary(a, settings, phi0, phi0_unc, moving, strips, "simulation").dump(2) + "\n");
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
                        analysis_summary(a, s, o.phi0.value_or(kNaN), kNaN, MovingMassFit{}, SurfaceStrips{}, "measured trace").dump(2) + "\n");
}

}  // namespace intrude

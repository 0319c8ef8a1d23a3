#include "app/analysis_table.hpp"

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

using nlohmann::json;

json number_or_null(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

namespace {

json estimate_json(const std::optional<Estimate>& e) {
  if (!e) return {{"value", nullptr}, {"uncertainty", nullptr}};
  return {{"value", number_or_null(e->value)}, {"uncertainty", number_or_null(e->uncertainty)}};
}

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

json estimate_pair(const Estimate& e) { return {{"value", number_or_null(e.value)}, {"uncertainty", number_or_null(e.uncertainty)}}; }

// A number that needs a task not yet done (docs/analysis-files.md, "Partial studies"): null,
// with "pending": true on an object that stands for it alone, or "<key>_pending": true beside
// it in an object that also holds numbers already known.
json& mark_pending(json& object) {
  object["pending"] = true;
  return object;
}

void mark_pending_key(json& object, const std::string& key) {
  object[key] = nullptr;
  object[key + "_pending"] = true;
}

void mark_row_pending(json& row, const std::string& why) {
  row["ours"] = nullptr;
  row["uncertainty"] = nullptr;
  row["pass"] = nullptr;
  row["note"] = "pending: " + why;
  mark_pending(row);
}

std::string waits_for(std::vector<double> speeds) {
  std::sort(speeds.begin(), speeds.end());
  speeds.erase(std::unique(speeds.begin(), speeds.end()), speeds.end());
  std::string list;
  for (double v : speeds) list += fmt::format("{}{:g}", list.empty() ? "" : ", ", v);
  return fmt::format("waits for the runs still missing at v0 = {} m/s (missing_tasks)", list);
}

// The study's speeds, ascending: each with its analysis, or none while it is pending.
std::vector<std::pair<double, const SpeedAnalysis*>> planned_speeds(const ForceAnalysis& a) {
  std::vector<std::pair<double, const SpeedAnalysis*>> speeds;
  for (const SpeedAnalysis& s : a.speeds) speeds.emplace_back(s.v0_m_s, &s);
  for (double v : a.pending_speeds) speeds.emplace_back(v, nullptr);
  std::sort(speeds.begin(), speeds.end(), [](const auto& x, const auto& y) { return x.first < y.first; });
  return speeds;
}

// The speeds a speed's crossover waits for: its own (if pending) and alpha's.
std::vector<double> crossover_waits_for(const ForceAnalysis& a, double v0, bool own_pending) {
  std::vector<double> speeds;
  if (own_pending) speeds.push_back(v0);
  if (a.alpha_pending) speeds.push_back(a.alpha_speed_m_s);
  return speeds;
}

std::vector<double> peak_law_waits_for(const ForceAnalysis& a, const ForceAnalysisSettings& s) {
  std::vector<double> speeds;
  for (double v : a.pending_speeds) {
    if (v >= s.peak_fit_min_speed_m_s) speeds.push_back(v);
  }
  if (a.alpha_pending) speeds.push_back(a.alpha_speed_m_s);
  return speeds;
}

json alpha_fit_json(const std::optional<AlphaFit>& f) {
  if (!f) return nullptr;
  return {{"alpha", estimate_pair(f->alpha)},
          {"alpha_free", estimate_pair(f->alpha_free)},
          {"intercept_N", estimate_pair(f->intercept_N)},
          {"window_m", json::array({f->window_m.first, f->window_m.second})}};
}

// A speed whose realizations are not all done: every number of it pending.
json pending_speed_json(double v0) {
  json entry = {{"v0_m_s", v0}, {"realization_alpha", json::array()}};
  for (const char* key : {"realizations", "peak_force_N", "peak_force_uncertainty_N", "peak_depth_m", "peak_quasi_static_N", "alpha_fit",
                          "alpha_late", "alpha_late_uncertainty", "crossover_t_tilde", "crossover_t_tilde_uncertainty", "max_t_tilde",
                          "first_reach_t_tilde"}) {
    entry[key] = nullptr;
  }
  return mark_pending(entry);
}

json speeds_json(const ForceAnalysis& a) {
  json speeds = json::array();
  for (const auto& [v0, speed] : planned_speeds(a)) {
    if (!speed) {
      speeds.push_back(pending_speed_json(v0));
      continue;
    }
    const SpeedAnalysis& s = *speed;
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
    if (a.alpha_pending) {
      for (const char* key : {"peak_quasi_static_N", "crossover_t_tilde", "crossover_t_tilde_uncertainty", "first_reach_t_tilde"}) {
        mark_pending_key(speeds.back(), key);
      }
    }
  }
  return speeds;
}

json peak_law_json(const ForceAnalysis& a) {
  if (a.peak_law_pending) {
    json law = {{"prefactor", nullptr}, {"exponent", nullptr}, {"exponent_uncertainty", nullptr}};
    return mark_pending(law);
  }
  if (!a.peak_law) return {{"prefactor", nullptr}, {"exponent", nullptr}, {"exponent_uncertainty", nullptr}};
  return {{"prefactor", a.peak_law->prefactor()},
          {"exponent", a.peak_law->exponent},
          {"exponent_uncertainty", number_or_null(std::sqrt(a.peak_law->var_exponent))}};
}

std::optional<Estimate> exponent_estimate(const ForceAnalysis& a) {
  if (!a.peak_law) return std::nullopt;
  return Estimate{a.peak_law->exponent, std::sqrt(a.peak_law->var_exponent)};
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
  std::vector<double> pending, pending_fast;  // speeds whose first realization is missing; at 2 v_c or more
  double max_dilation = -1.0;
  std::string dilation_note, peak_note, exponent_note, sign_note;
  for (const FlowEntry& entry : moving.flow) {
    const FlowFindings& f = entry.findings;
    if (entry.pending) {
      json j = {{"v0_m_s", f.v0_m_s}};
      for (const char* key : {"max_t_tilde", "max_dilation", "max_dilation_t_tilde", "fast_momentum_peak_t_tilde",
                              "mean_momentum_exponent", "strip_sign_change_t_tilde"}) {
        j[key] = nullptr;
      }
      flow.push_back(mark_pending(j));
      pending.push_back(f.v0_m_s);
      if (f.v0_m_s >= 2.0 * v_c) pending_fast.push_back(f.v0_m_s);
      continue;
    }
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
  // Which speeds reach t~ = 1 or 1.5, or have a strip, is known only once their runs are done:
  // every row but the collapse's waits for all first realizations.
  const auto push_flow_row = [&](json row) {
    table.push_back(std::move(row));
    if (!pending.empty()) mark_row_pending(table.back(), waits_for(pending));
  };
  push_flow_row(table_row("annulus_dilation", "largest dilation of the annulus before t̃ = 1 (percentage points)", dilation, 4.0,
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
  if (!pending_fast.empty()) mark_row_pending(table.back(), waits_for(pending_fast));
  push_flow_row(table_row("strip_sign_change", "t̃ where the strip's v_z near the surface turns negative", mean_of(sign_changes), 1.0,
                          0.3, "\"from positive to negative once t̃ > 1\" (between its frames 0.7 and 1.3)",
                          sign_note.empty() ? "no frame pair shows the change" : "per speed, " + sign_note));
  push_flow_row(table_row("fast_momentum_peak", "t̃ where the fastest grains' momentum is largest", mean_of(fast_peaks), 1.0, 0.2,
                          "\"decreases sharply at t̃ = 1\" (± 0.2 read from Fig. 5a)",
                          peak_note.empty() ? "no speed reaches t̃ = 1.5" : "speeds reaching t̃ = 1.5, " + peak_note));
  push_flow_row(table_row("mean_momentum_exponent", "exponent of the mean momentum per moving grain against t̃ past 1",
                          mean_of(exponents), -1.0, 0.2, "\"a 1/t̃ relationship\" (± 0.2 read from Fig. 5c)",
                          exponent_note.empty() ? "no speed reaches t̃ = 1.5" : "speeds reaching t̃ = 1.5, " + exponent_note));
}

}  // namespace

json analysis_summary(const ForceAnalysis& a, const ForceAnalysisSettings& s, double phi0, double phi0_unc,
                      const MovingMassFit& moving, const SurfaceStrips& strips, const char* source,
                      const std::vector<int>& missing_tasks) {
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
  if (a.alpha_pending) mark_row_pending(table.back(), waits_for({a.alpha_speed_m_s}));
  std::string peak_speeds;
  int realizations = 0;
  for (const SpeedAnalysis& sp : a.speeds) {
    if (sp.v0_m_s >= s.peak_fit_min_speed_m_s) peak_speeds += fmt::format("{}{:g}", peak_speeds.empty() ? "" : ", ", sp.v0_m_s);
    realizations = std::max(realizations, sp.realizations);
  }
  table.push_back(table_row("peak_exponent", "exponent n of F_peak − F_qs ∝ v0ⁿ", exponent_estimate(a), 2.0, 0.1,
                            "2 (read from the paper's figure: ± 0.1)",
                            fmt::format("speeds {} m/s, up to {} realizations each", peak_speeds, realizations)));
  if (a.peak_law_pending) mark_row_pending(table.back(), waits_for(peak_law_waits_for(a, s)));
  table.push_back(table_row("crossover_t_tilde", "crossover t̃ where F/F_z joins 1", a.crossover_t_tilde, 1.0, 0.1,
                            "1 (read from the paper's figure: ± 0.1)", "hinge fit of F/F_z, weighted over the speeds"));
  if (a.crossover_pending) mark_row_pending(table.back(), waits_for(a.pending_speeds));
  for (const auto& [v0, sp] : planned_speeds(a)) {
    std::optional<Estimate> c;
    if (sp && sp->crossover) c = sp->crossover->crossover;
    table.push_back(table_row("crossover_t_tilde_speed", "", c, 1.0, 0.1, "1",
                              sp ? fmt::format("v0 = {:g} m/s, reaches t̃ = {:.2f}", v0, sp->t_tilde.empty() ? 0.0 : sp->t_tilde.back())
                                 : fmt::format("v0 = {:g} m/s", v0)));
    if (!sp || a.alpha_pending) mark_row_pending(table.back(), waits_for(crossover_waits_for(a, v0, !sp)));
    table.back()["label"] = fmt::format("crossover t̃ at v0 = {:g} m/s", v0);
    table.back()["v0_m_s"] = v0;
  }
  std::optional<Estimate> phi;
  if (std::isfinite(phi0)) phi = Estimate{phi0, std::isfinite(phi0_unc) ? phi0_unc : 0.0};
  table.push_back(table_row("phi0", "bed packing fraction φ0", phi, 0.61, 0.01, "≈ 0.61", "bulk of the settled bed"));
  table.push_back(table_row("moving_mass_slope", "slope of F against μ g M_moving", moving.slope, 1.0, 0.1,
                            "1:1 (read from the paper's figure: ± 0.1)",
                            fmt::format("M_moving: v_z > v0/320; all samples below the peak, every speed; largest M_moving "
                                        "{:.3g} kg, of which up to {:.0f}% in the far field",
                                        moving.max_moving_mass_kg, 100.0 * moving.max_far_fraction)));
  if (moving.pending) mark_row_pending(table.back(), "waits for the statistics of every run (missing_tasks)");
  json flow = json::array();
  flow_rows(table, flow, moving, strips, a.v_c_m_s);
  json alpha_json = alpha_fit_json(a.alpha);
  if (a.alpha) {
    alpha_json["value"] = number_or_null(a.alpha->alpha.value);
    alpha_json["uncertainty"] = number_or_null(a.alpha->alpha.uncertainty);
    alpha_json["speed_m_s"] = a.alpha_speed_m_s;
  }
  if (a.alpha_pending) {
    alpha_json = {{"value", nullptr}, {"uncertainty", nullptr}, {"speed_m_s", a.alpha_speed_m_s}};
    mark_pending(alpha_json);
  }
  json crossover = estimate_json(a.crossover_t_tilde);
  if (a.crossover_pending) mark_pending(crossover);
  json moving_slope = estimate_json(moving.slope);
  if (moving.pending) mark_pending(moving_slope);
  json summary = {{"inputs", inputs_json(s, phi0, phi0_unc, source)},
                  {"speeds", speeds_json(a)},
                  {"alpha", alpha_json},
                  {"peak_law", peak_law_json(a)},
                  {"crossover_t_tilde", crossover},
                  {"v_c_m_s", a.v_c_m_s},
                  {"moving_mass_slope", moving_slope},
                  {"moving_mass_max_kg", moving.max_moving_mass_kg},
                  {"moving_mass_far_fraction_max", moving.max_far_fraction},
                  {"flow", flow},
                  {"settings", settings_json(s)},
                  {"table", table},
                  {"missing_tasks", missing_tasks}};
  if (moving.pending) {
    mark_pending_key(summary, "moving_mass_max_kg");
    mark_pending_key(summary, "moving_mass_far_fraction_max");
  }
  return summary;
}

}  // namespace intrude

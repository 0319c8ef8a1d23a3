#include "app/fit_command.hpp"

#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <limits>

#include <nlohmann/json.hpp>

#include "analysis/model_fit.hpp"
#include "app/analysis_outputs.hpp"
#include "app/model_json.hpp"
#include "app/rft_fit_command.hpp"
#include "core/error.hpp"
#include "io/atomic_file.hpp"
#include "io/byte_codec.hpp"
#include "io/csv_table.hpp"

namespace intrude {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double number_or_nan(const json& j, const char* key) {
  return j.contains(key) && j[key].is_number() ? j[key].get<double>() : kNaN;
}

std::vector<ModelFitCurve> read_curves(const fs::path& path) {
  const CsvTable t = CsvTable::read(path.string());
  const std::vector<double> v = t.column("v0_m_s"), z = t.column("depth_m"), tt = t.column("t_tilde"),
                            f = t.column("force_smoothed_N"), ratio = t.column("f_over_fz");
  std::vector<ModelFitCurve> curves;
  for (std::size_t i = 0; i < t.rows(); ++i) {
    if (curves.empty() || curves.back().v0_m_s != v[i]) curves.push_back(ModelFitCurve{v[i], {}, {}, {}, {}});
    ModelFitCurve& c = curves.back();
    c.depth_m.push_back(z[i]), c.t_tilde.push_back(tt[i]), c.force_smoothed_N.push_back(f[i]), c.f_over_fz.push_back(ratio[i]);
  }
  return curves;
}

ModelFitStudy read_study(const fs::path& dir, ModelSource& source) {
  const fs::path summary_path = dir / "analysis" / "summary.json";
  if (!fs::is_directory(dir)) throw InputError("STUDY_DIR", dir.string(), "must be a study folder (missing)");
  if (!fs::exists(summary_path)) {
    throw InputError("STUDY_DIR", dir.string(), "must be a study analysed by intrude analyze (no analysis/summary.json)");
  }
  const json s = read_json(summary_path);
  if (!s.contains("inputs") || !s.contains("settings") || !s.contains("speeds") || !s.contains("alpha")) {
    throw InputError(summary_path.string(), "(no inputs, settings, speeds or alpha)", "must be an analysis summary written by intrude analyze");
  }
  ModelFitStudy st;
  const json& in = s["inputs"];
  st.grains = {json_number(in, "friction", summary_path), json_number(in, "grain_density_kg_m3", summary_path),
               json_number(in, "grain_diameter_m", summary_path)};
  st.diameter_m = json_number(in, "diameter_m", summary_path);
  st.gravity_m_s2 = json_number(in, "gravity_m_s2", summary_path);
  st.peak_fit_min_speed_m_s = json_number(s["settings"], "peak_fit_min_speed_m_s", summary_path);
  if (s["alpha"].is_object() && s["alpha"].contains("alpha")) {
    st.alpha = {number_or_nan(s["alpha"]["alpha"], "value"), number_or_nan(s["alpha"]["alpha"], "uncertainty")};
  } else {
    st.alpha = {kNaN, kNaN};
  }
  for (const json& sp : s["speeds"]) {
    ModelFitSpeed f;
    f.v0_m_s = json_number(sp, "v0_m_s", summary_path);
    f.peak_force_N = {json_number(sp, "peak_force_N", summary_path), number_or_nan(sp, "peak_force_uncertainty_N")};
    f.peak_depth_m = json_number(sp, "peak_depth_m", summary_path);
    f.peak_quasi_static_N = json_number(sp, "peak_quasi_static_N", summary_path);
    const double tc = number_or_nan(sp, "crossover_t_tilde");
    if (std::isfinite(tc)) f.crossover_t_tilde = Estimate{tc, number_or_nan(sp, "crossover_t_tilde_uncertainty")};
    st.speeds.push_back(f);
  }
  st.curves = read_curves(dir / "analysis" / "force_curves.csv");
  std::ifstream bytes_in(summary_path, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(bytes_in)), std::istreambuf_iterator<char>());
  source.dir = dir.string();
  source.fingerprint = fmt::format("{:016x}", fnv1a(bytes.data(), bytes.size()));
  if (fs::exists(dir / "bed.json")) {
    const json bed = read_json(dir / "bed.json");
    if (bed.contains("commit") && bed["commit"].is_string()) source.commit = bed["commit"].get<std::string>();
  }
  return st;
}

}  // namespace

void fit_model(const FitOptions& o) {
  if (o.study_dirs.empty()) throw InputError("STUDY_DIR", "(none)", "give at least one study folder");
  if (o.rod_study && !o.rft) throw InputError("--rod-study", *o.rod_study, "goes with --rft (the plates' zeta against the rod's alpha)");
  if (o.local && !o.rft) throw InputError("--local", "(set)", "goes with --rft (a map from the runs' stress maps)");
  if (o.rft) {
    fit_rft_model(o.study_dirs, o.out_path, o.rod_study, o.local);
    return;
  }
  std::vector<ModelFitStudy> studies;
  std::vector<ModelSource> sources;
  for (const std::string& dir : o.study_dirs) {
    sources.emplace_back();
    studies.push_back(read_study(dir, sources.back()));
  }
  const IntrusionModel model = fit_intrusion_model(studies);
  const std::string out = o.out_path.value_or((fs::path(o.study_dirs.front()) / "model.json").string());
  write_file_atomically(out, model_to_json(model, sources).dump(2) + "\n");
  const ModelConstants& c = model.constants;
  std::cout << fmt::format("alpha {:.3g} +- {:.2g}, crossover t~ {:.3g} +- {:.2g}, peak exponent {:.3g}{}: {}\n", c.alpha.value,
                           c.alpha.uncertainty, c.crossover_t_tilde.value, c.crossover_t_tilde.uncertainty, c.peak_exponent.value,
                           c.peak_exponent_assumed ? " (assumed)" : "", out);
}

}  // namespace intrude

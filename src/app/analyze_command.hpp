#pragma once
// Use case `intrude analyze`: the paper's analysis of a finished study folder, or of a
// measured force trace, written to DIR/analysis/ (docs/analysis-files.md).
#include <optional>
#include <string>

namespace intrude {

// Throws InputError naming the file for a missing or corrupt input.
void analyze_study(const std::string& dir);

struct TraceOptions {
  std::string csv_path;        // columns depth_m (or time_s) and force_N (or force_z_N)
  std::string out_dir;
  double v0_m_s = 0.0;
  double rod_diameter_m = 0.0;
  double grain_diameter_m = 0.002;
  double grain_density_kg_m3 = 3000.0;
  double friction = 0.3;
  double gravity_m_s2 = 9.81;
  std::optional<double> phi0;
};

void analyze_trace(const TraceOptions& options);

}  // namespace intrude

#pragma once
// The files of `intrude analyze` (docs/analysis-files.md): the study's inputs read back, and the
// force curves, peak morphology, joined statistics and fields written into DIR/analysis.
#include <filesystem>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "analysis/curve_fits.hpp"
#include "analysis/flow_findings.hpp"
#include "analysis/force_analysis.hpp"
#include "app/study_tasks.hpp"
#include "protocol/analysis_setup.hpp"

namespace intrude {

nlohmann::json read_json(const std::filesystem::path& path);
// InputError naming the file when it holds no number `key`.
double json_number(const nlohmann::json& j, const char* key, const std::filesystem::path& file);
std::string csv_number(double v);
ForceTrace read_force_trace(const std::filesystem::path& path, double v0);

void write_force_curves(const std::filesystem::path& out, const ForceAnalysis& analysis);
void write_peak_morphology(const std::filesystem::path& out, const ForceAnalysis& analysis, double rod_diameter);

const SpeedAnalysis& speed_of(const ForceAnalysis& analysis, double v0);
// The speed's analysis, or nothing while it is pending.
const SpeedAnalysis* find_speed(const ForceAnalysis& analysis, double v0);

// One speed's flow findings, or a placeholder while its first realization is not done.
struct FlowEntry {
  FlowFindings findings;
  bool pending = false;
};

struct MovingMassFit {
  std::optional<Estimate> slope;
  double max_moving_mass_kg = 0.0;  // the largest M_moving of any sample
  double max_far_fraction = 0.0;    // the largest share of M_moving in the far field
  bool pending = false;             // the three above wait for a run with statistics
  std::vector<FlowEntry> flow;      // per speed, from its first realization
};
// The in-situ statistics of every done run, joined with its speed's smoothed mean force at
// each sample depth (nan while the speed is pending), and the slope of F against mu g
// M_moving below the peak.
MovingMassFit write_statistics(const std::filesystem::path& dir, const std::filesystem::path& out, const nlohmann::json& runs,
                               const StudyTasks& tasks, const ForceAnalysis& analysis, const ForceAnalysisSettings& settings,
                               double phi0);

// Per speed, the strip's near-surface v_z at each frame's t~ (the first realization's frames).
using SurfaceStrips = std::map<double, std::pair<std::vector<double>, std::vector<double>>>;
// Fields and slices of every speed's first realization (when done), copied under names that
// carry the speed, with v_z(depth) over the strip r/D in [0.75, 1.25]; saved snapshots
// coarse-grained the same way.
SurfaceStrips write_fields(const std::filesystem::path& dir, const std::filesystem::path& out, const nlohmann::json& runs,
                           const StudyTasks& tasks, const ForceAnalysisSettings& settings,
                           const std::optional<SnapshotGeometry>& geometry);

// DIR/analysis, created if need be.
std::filesystem::path analysis_dir(const std::filesystem::path& dir);

}  // namespace intrude

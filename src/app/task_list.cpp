#include "app/task_list.hpp"

#include <fmt/format.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "app/analysis_outputs.hpp"
#include "protocol/pour.hpp"
#include "protocol/realizations.hpp"

namespace intrude {

namespace {

// The roth2021 preparation measured on this machine with 0dbb593's build (issue 27): 1,479 s
// for 370,351 grains rained to 0.18 m. The rain's cost grows as the grains times its steps,
// and its steps as the bed's height, so other beds are scaled by N H.
constexpr double kMeasuredPreparation_s = 1479.0;
constexpr double kMeasuredPreparationGrainMetres = 370351.0 * 0.18;

std::uint64_t planned_steps(const Scenario& sc, const PlannedRun& run) {
  if (sc.intruder.dynamic()) return static_cast<std::uint64_t>(std::ceil(sc.intruder.max_time_s / run.timestep_s));
  if (sc.intruder.prescribed_path()) return static_cast<std::uint64_t>(std::ceil(sc.intruder.path.back().time_s / run.timestep_s));
  return static_cast<std::uint64_t>(std::ceil((sc.intruder.start_gap_m + run.max_depth_m) / (run.v0_m_s * run.timestep_s)));
}

}  // namespace

TaskListBed task_list_bed(const Scenario& sc, const std::string& out_dir) {
  TaskListBed bed{bed_grain_count(sc), std::nullopt};
  const std::filesystem::path bed_json = std::filesystem::path(out_dir) / "bed.json";
  if (!std::filesystem::exists(bed_json)) return bed;
  const nlohmann::json j = read_json(bed_json);
  if (j.contains("n_grains") && j["n_grains"].is_number_unsigned()) bed.n_grains = j["n_grains"].get<std::size_t>();
  if (j.contains("preparation_wall_s") && j["preparation_wall_s"].is_number()) {
    bed.preparation_wall_s = j["preparation_wall_s"].get<double>();
  }
  return bed;
}

std::string task_list_csv(const Scenario& sc, const TaskListBed& bed, double rate) {
  std::string out = "index,v0_m_s,realization,max_depth_m,steps,grain_steps,estimated_wall_s,timestep_s,dir\n";
  std::uint64_t total_steps = 0;
  double total_grain_steps = 0.0, total_wall_s = 0.0;
  for (const PlannedRun& run : plan_runs(sc)) {
    const std::uint64_t steps = planned_steps(sc, run);
    const double grain_steps = static_cast<double>(steps) * static_cast<double>(bed.n_grains);
    out += fmt::format("{},{:g},{},{:g},{},{:.4g},{:.1f},{:g},{}\n", run.index, run.v0_m_s, run.realization, run.max_depth_m, steps,
                       grain_steps, grain_steps / rate, run.timestep_s, run.dir);
    total_steps += steps;
    total_grain_steps += grain_steps;
    total_wall_s += grain_steps / rate;
  }
  const double preparation_s = bed.preparation_wall_s.value_or(
      kMeasuredPreparation_s * static_cast<double>(bed.n_grains) * sc.preparation.bed_height_m / kMeasuredPreparationGrainMetres);
  out += fmt::format("preparation,,,{:g},,,{:.1f},,{}\n", sc.preparation.bed_height_m, preparation_s,
                     bed.preparation_wall_s ? "done (bed.json)" : "to do");
  out += fmt::format("total,,,,{},{:.4g},{:.1f},,\n", total_steps, total_grain_steps, total_wall_s + preparation_s);
  return out;
}

}  // namespace intrude

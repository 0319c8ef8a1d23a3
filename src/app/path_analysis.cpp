#include "app/path_analysis.hpp"

#include <fmt/format.h>

#include <string>
#include <vector>

#include "app/analysis_outputs.hpp"
#include "core/error.hpp"
#include "io/atomic_file.hpp"
#include "io/csv_table.hpp"

namespace intrude {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

double number_at(const json& j, const char* key, const fs::path& file) {
  if (!j.contains(key) || !j[key].is_number()) throw InputError(file.string(), std::string("(no ") + key + ")", "must be a run.json of a path run");
  return j[key].get<double>();
}

// The mean load and depths over the rows whose end lies in (from, to] of the path's time (a
// row is the mean since the previous one).
struct RowMean {
  double force[3] = {0, 0, 0}, torque[3] = {0, 0, 0}, depth = 0.0, centre_z = 0.0;
  std::size_t rows = 0;
};

RowMean row_mean(const CsvTable& t, double start_time_s, double from, double to) {
  const char* force_cols[] = {"force_x_N", "force_y_N", "force_z_N"};
  // Folders written before 2026-12-22 name the torque columns torque_x_N_m.
  const bool old_names = !t.has("torque_x_Nm") && t.has("torque_x_N_m");
  const char* torque_cols[] = {old_names ? "torque_x_N_m" : "torque_x_Nm", old_names ? "torque_y_N_m" : "torque_y_Nm",
                               old_names ? "torque_z_N_m" : "torque_z_Nm"};
  const auto& time = t.column("time_s");
  const auto& depth = t.column("depth_m");
  const auto& z = t.column("z_m");
  RowMean m;
  for (std::size_t i = 0; i < t.rows(); ++i) {
    const double tau = time[i] - start_time_s;
    if (!(tau > from && tau <= to)) continue;
    for (int c = 0; c < 3; ++c) {
      m.force[c] += t.column(force_cols[c])[i];
      m.torque[c] += t.column(torque_cols[c])[i];
    }
    m.depth += depth[i];
    m.centre_z += z[i];
    ++m.rows;
  }
  if (m.rows > 0) {
    const double inv = 1.0 / static_cast<double>(m.rows);
    for (int c = 0; c < 3; ++c) {
      m.force[c] *= inv;
      m.torque[c] *= inv;
    }
    m.depth *= inv;
    m.centre_z *= inv;
  }
  return m;
}

json mean_json(const RowMean& m, double surface_z) {
  const bool any = m.rows > 0;
  auto vec = [&](const double* v) { return any ? json::array({v[0], v[1], v[2]}) : json(nullptr); };
  return {{"rows", m.rows},
          {"mean_depth_m", any ? json(m.depth) : json(nullptr)},
          {"mean_centre_depth_m", any ? json(surface_z - m.centre_z) : json(nullptr)},
          {"mean_force_N", vec(m.force)},
          {"mean_torque_N_m", vec(m.torque)}};
}

}  // namespace

void analyze_path_study(const fs::path& dir, const json& summary, const StudyTasks& tasks) {
  json runs_out = json::array();
  std::string csv = "dir,segment,from_s,to_s,v_x_m_s,v_y_m_s,v_z_m_s,steady,rows,mean_depth_m,mean_centre_depth_m,force_x_N,force_y_N,"
                    "force_z_N,torque_x_Nm,torque_y_Nm,torque_z_Nm\n";
  const json& runs = summary["runs"];
  const double surface_z = number_at(summary, "surface_z_m", dir / "summary.json");
  for (std::size_t r = 0; r < tasks.tasks.size(); ++r) {
    const StudyTask& task = tasks.tasks[r];
    if (!task.done) {
      runs_out.push_back({{"dir", task.dir}, {"pending", true}});
      continue;
    }
    const fs::path run_json_path = dir / runs[r]["run_json"].get<std::string>();
    const json run = read_json(run_json_path);
    if (!run.contains("path") || !run["path"].is_array()) throw InputError(run_json_path.string(), "(no path)", "must be a run.json of a path run");
    const double start = number_at(run, "start_time_s", run_json_path);
    const CsvTable t = CsvTable::read((dir / runs[r]["force_csv"].get<std::string>()).string());
    const json& knots = run["path"];
    json segments = json::array();
    for (std::size_t k = 0; k + 1 < knots.size(); ++k) {
      const double from = knots[k][0].get<double>(), to = knots[k + 1][0].get<double>();
      double v[3];
      bool constant = true;
      for (int c = 0; c < 3; ++c) {
        v[c] = 0.5 * (knots[k][1 + c].get<double>() + knots[k + 1][1 + c].get<double>());
        constant &= knots[k][1 + c].get<double>() == knots[k + 1][1 + c].get<double>();
      }
      // The second half of the segment: after the change of motion at its start has passed.
      const RowMean whole = row_mean(t, start, from, to), steady = row_mean(t, start, 0.5 * (from + to), to);
      segments.push_back({{"from_s", from},
                          {"to_s", to},
                          {"mean_velocity_m_s", json::array({v[0], v[1], v[2]})},
                          {"constant_velocity", constant},
                          {"whole", mean_json(whole, surface_z)},
                          {"steady", mean_json(steady, surface_z)}});
      for (int half = 0; half < 2; ++half) {
        const RowMean& m = half == 0 ? whole : steady;
        csv += fmt::format("{},{},{:.9g},{:.9g},{:.6g},{:.6g},{:.6g},{},{},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g}\n", task.dir,
                           k, from, to, v[0], v[1], v[2], half, m.rows, m.depth, surface_z - m.centre_z, m.force[0], m.force[1],
                           m.force[2], m.torque[0], m.torque[1], m.torque[2]);
      }
    }
    runs_out.push_back({{"dir", task.dir}, {"realization", task.realization}, {"segments", segments}});
  }
  const json out = {{"mode", "path"}, {"runs", runs_out}, {"missing_tasks", tasks.missing()}};
  const fs::path analysis = analysis_dir(dir);
  write_file_atomically((analysis / "summary.json").string(), out.dump(2) + "\n");
  write_file_atomically((analysis / "path_segments.csv").string(), csv);
}

}  // namespace intrude

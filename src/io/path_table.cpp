#include "io/path_table.hpp"

#include <fmt/format.h>

#include <cmath>

#include "core/error.hpp"
#include "io/csv_table.hpp"

namespace intrude {

namespace {

void check_knots(const std::vector<PathKnot>& knots, const std::string& where) {
  if (knots.size() < 2) throw InputError(where, fmt::format("{} row(s)", knots.size()), "a path needs at least two rows (time, velocity)");
  for (std::size_t k = 0; k < knots.size(); ++k) {
    const PathKnot& p = knots[k];
    const double values[] = {p.time_s, p.velocity_m_s.x, p.velocity_m_s.y, p.velocity_m_s.z,
                             p.angular_velocity_rad_s.x, p.angular_velocity_rad_s.y, p.angular_velocity_rad_s.z};
    for (double v : values) {
      if (!std::isfinite(v)) throw InputError(where, fmt::format("row {}: {}", k + 1, v), "every value must be a finite number");
    }
    if (k == 0 && p.time_s != 0.0) {
      throw InputError(where, fmt::format("row 1: time {:g} s", p.time_s), "the first row's time must be 0 (the start of the run)");
    }
    if (k > 0 && !(p.time_s > knots[k - 1].time_s)) {
      throw InputError(where, fmt::format("row {}: time {:g} s after {:g} s", k + 1, p.time_s, knots[k - 1].time_s),
                       "times must increase strictly from row to row");
    }
  }
  if (knots.back().time_s > kMaxPathDuration_s) {
    throw InputError(where, fmt::format("last time {:g} s", knots.back().time_s), fmt::format("a path lasts at most {:g} s", kMaxPathDuration_s));
  }
}

}  // namespace

std::vector<PathKnot> path_from_rows(const std::vector<std::vector<double>>& rows, const std::string& key) {
  std::vector<PathKnot> knots;
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const std::vector<double>& r = rows[k];
    if (r.size() != 4 && r.size() != 7) {
      throw InputError(key, fmt::format("row {}: {} numbers", k + 1, r.size()),
                       "each row is [time_s, vx, vy, vz] or [time_s, vx, vy, vz, wx, wy, wz] (m/s, rad/s)");
    }
    PathKnot p{r[0], {r[1], r[2], r[3]}, {}};
    if (r.size() == 7) p.angular_velocity_rad_s = {r[4], r[5], r[6]};
    knots.push_back(p);
  }
  check_knots(knots, key);
  return knots;
}

std::vector<PathKnot> read_path_file(const std::string& path) {
  const CsvTable t = CsvTable::read(path);
  const bool spins = t.has("wx") || t.has("wy") || t.has("wz");
  const auto& time = t.column("time_s");
  const auto& vx = t.column("vx");
  const auto& vy = t.column("vy");
  const auto& vz = t.column("vz");
  std::vector<PathKnot> knots(t.rows());
  for (std::size_t k = 0; k < t.rows(); ++k) knots[k] = {time[k], {vx[k], vy[k], vz[k]}, {}};
  if (spins) {
    const auto& wx = t.column("wx");
    const auto& wy = t.column("wy");
    const auto& wz = t.column("wz");
    for (std::size_t k = 0; k < t.rows(); ++k) knots[k].angular_velocity_rad_s = {wx[k], wy[k], wz[k]};
  }
  check_knots(knots, path);
  return knots;
}

}  // namespace intrude

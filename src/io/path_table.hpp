#pragma once
// A prescribed motion's table (intruder.mode = "path", docs/motion.md): inline rows
// [t, vx, vy, vz] or [t, vx, vy, vz, wx, wy, wz] (intruder.path), or a CSV file with columns
// time_s, vx, vy, vz (m/s) and optionally wx, wy, wz (rad/s) (intruder.trajectory_file,
// CONTRACTS.md). Either is checked whole: times from 0, strictly
// increasing, at most kMaxPathDuration_s; every value finite; at least two rows. Errors name
// the key or the file, the row and what is allowed (InputError).
#include <string>
#include <vector>

#include "geometry/body_path.hpp"

namespace intrude {

inline constexpr double kMaxPathDuration_s = 100.0;

std::vector<PathKnot> path_from_rows(const std::vector<std::vector<double>>& rows, const std::string& key);
std::vector<PathKnot> read_path_file(const std::string& path);

}  // namespace intrude

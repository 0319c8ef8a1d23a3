#pragma once
// Grains as a ParaView-readable VTK UnstructuredGrid (.vtu, ASCII): one vertex per grain with
// id, radius, velocity and speed as point data. Use a "Glyph" filter scaled by radius to draw
// spheres.
#include <string>

#include <optional>
#include <utility>
#include <vector>

#include "core/particles.hpp"
#include "geometry/body_mesh.hpp"

namespace intrude {

// With `time_s` (the snapshot's time, s) the file carries it as FieldData TimeValue, which
// ParaView reads as the dataset's time.
std::string grains_vtu(const Particles& particles, std::optional<double> time_s = std::nullopt);

// A body's surface (geometry/body_mesh.hpp) as triangles, with the time as above.
std::string surface_vtu(const SurfaceMesh& mesh, std::optional<double> time_s = std::nullopt);

// A ParaView collection (.pvd): the datasets as one time series, (time, file) in time order.
std::string pvd_collection(std::vector<std::pair<double, std::string>> datasets);

// The TimeValue a file written above carries, if any.
std::optional<double> vtu_time_value(const std::string& vtu_text);

}  // namespace intrude

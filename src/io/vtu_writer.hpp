#pragma once
// Grains as a ParaView-readable VTK UnstructuredGrid (.vtu, ASCII): one vertex per grain with
// id, radius, velocity and speed as point data. Use a "Glyph" filter scaled by radius to draw
// spheres.
#include <string>

#include "core/particles.hpp"

namespace intrude {

std::string grains_vtu(const Particles& particles);

}  // namespace intrude

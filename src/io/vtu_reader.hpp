#pragma once
// Reads back the grain snapshots that grains_vtu writes (positions, radii, velocities), so a
// finished run's snapshots can be coarse-grained after the fact. Throws InputError naming the
// file for anything else.
#include <string>

#include "core/particles.hpp"

namespace intrude {

// Grains of the given material density (the snapshot stores no masses).
Particles read_grains_vtu(const std::string& path, double density_kg_m3);

}  // namespace intrude

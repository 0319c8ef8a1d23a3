#pragma once
// Per grain, the bodies (walls, container, intruder) it may touch: the body half of the Verlet
// lists (neighbor/neighbor_lists.hpp holds the lists and builds their pair half).
#include <span>

#include "core/particles.hpp"
#include "geometry/body.hpp"
#include "neighbor/neighbor_lists.hpp"

namespace intrude {

// Rebuilds the body lists for the grains as they are (not re-sorted) and records the body
// origins; the pair lists and the grain origins are kept.
void rebuild_body_lists(const Particles& particles, std::span<const Body> bodies, double skin, NeighborLists& lists);

// True once a body has moved more than half the skin since the last body-list build.
bool bodies_moved_past_half_skin(std::span<const Body> bodies, const NeighborLists& lists, double skin);

// True once a grain or a body has moved more than half the skin since the last build.
bool neighbor_lists_stale(const Particles& particles, std::span<const Body> bodies, const NeighborLists& lists, double skin);

}  // namespace intrude

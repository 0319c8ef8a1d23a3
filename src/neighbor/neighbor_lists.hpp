#pragma once
// Verlet lists with a skin: a half list of grain pairs and, per grain, the bodies it may touch
// (the pair lists are built here; the body lists, which need the bodies' shapes, by
// engine/body_lists.hpp).
//
// The body lists reach further (kBodyReach skins) so that they can be renewed alone when only
// a body has moved, as a driven intruder does every few hundred steps while the grains barely
// move: a grain has moved at most half a skin since the pair lists were built, so at most one
// skin since any later body-list build; with a body that has moved less than half a skin since
// then, every grain-body pair left out is still 1.5 - 1 - 0.5 = 0 skins or more apart.
//
// Ownership and threads: grains are sorted by cell, x-layers are grouped into slabs, and a pair
// belongs to the grain in the lower slab (the higher one across the periodic seam; by index
// within a slab). Processing a slab therefore writes only its own grains and those of the next
// slab, so slabs of one parity can run concurrently without atomics, and every grain receives
// its force contributions in the same order whatever the thread count: trajectories are
// bitwise identical for 1 and N threads.
#include <cstdint>
#include <span>
#include <vector>

#include "core/particles.hpp"
#include "core/domain.hpp"
#include "neighbor/cell_grid.hpp"

namespace intrude {

struct NeighborLists {
  std::vector<std::uint32_t> pair_offsets;  // n + 1, CSR over owner grains
  std::vector<std::uint32_t> pair_other;    // partner index per entry
  std::vector<std::uint32_t> body_offsets;  // n + 1, CSR over grains
  std::vector<std::uint16_t> body_index;    // body per entry
  std::vector<std::uint32_t> slab_begin;    // n_slabs + 1 grain index ranges
  int n_slabs = 1;

  // Grain positions when the lists were built and body origins and axes when the body lists
  // were, for the skin criterion.
  std::vector<double> x0, y0, z0;
  std::vector<Vec3> body_origin0, body_axis0, body_side_axis0;
};

struct NeighborSettings {
  double skin = 0.0;        // m
  double max_radius = 0.0;  // largest grain radius the lists must serve, m
  int threads = 1;          // for the pair lists' build, slab by slab (the result does not depend on it)
};

// Re-sorts the grains by cell (returns the applied order: new index k held old index order[k])
// and rebuilds the pair lists, recording the grains' positions. Wraps positions into the box
// along periodic axes first. The body lists must be rebuilt after it.
std::vector<std::uint32_t> rebuild_neighbor_lists(Particles& particles, const Domain& domain, const NeighborSettings& settings,
                                                  NeighborLists& lists);

// Moves every position into the box along the periodic axes, as a rebuild does first: c - L
// floor((c - lo) / L), which leaves a position already inside unchanged.
void wrap_periodic(Particles& particles, const Domain& domain);

// Body lists reach grains within radius + kBodyReach skins of a body's surface.
inline constexpr double kBodyReach = 1.5;

// True once a grain has moved more than half the skin since the last build (or the grains are
// not the ones the lists were built for).
bool grains_moved_past_half_skin(const Particles& particles, const NeighborLists& lists, double skin);

}  // namespace intrude

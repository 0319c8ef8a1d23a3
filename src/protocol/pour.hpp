#pragma once
// Bed preparation: fill the container at once with a loose, non-overlapping random packing of
// polydisperse grains above the floor, let it fall and settle under gravity with the real
// contact law, and stop when the mean kinetic energy per grain falls below the threshold.
#include <cstdint>
#include <functional>
#include <vector>

#include "core/particles.hpp"
#include "engine/engine.hpp"
#include "geometry/body.hpp"
#include "geometry/domain.hpp"
#include "io/scenario.hpp"

namespace intrude {

struct Container {
  Domain domain;
  std::vector<Body> walls;  // the floor first, then side walls or the cylinder
};

Container make_container(const Scenario& scenario);

// Grains on a jittered cubic lattice at the scenario's insertion packing, radii drawn
// uniformly from the polydisperse range, in a random (seeded) order; all at rest.
Particles loose_fill(const Scenario& scenario, const Container& container);

struct BedProfile {
  double phi_bulk;     // packing fraction in the bulk (away from floor, walls and surface)
  double surface_z_m;  // height where the horizontally averaged packing falls to phi_bulk / 2
  double phi_bulk_uncertainty;  // standard error over one-diameter blocks of the bulk
};

// Packing-fraction profile in horizontal slices (exact sphere-slab volumes) over the given
// cross-section area; bulk from 3 mean diameters above the floor to 3 below the surface (the
// middle half of the bed if it is shallower than that).
BedProfile measure_bed(const Particles& p, double cross_section_m2, double mean_diameter_m);

struct SettleProgress {
  double time_s;
  double kinetic_energy_per_grain;  // in units of m g d
};

// The settled bed is the whole engine, contact histories included, so that every run starts
// from the same state.
template <class Law>
struct SettledBed {
  Engine<Law> engine;
  BedProfile profile;
};

// `bodies` are the container's walls followed by any bodies the later stages drive (parked
// out of reach while the bed settles). Throws RunError if the bed has not settled by
// preparation.max_time.
template <class Law>
SettledBed<Law> pour_and_settle(const Scenario& scenario, const Container& container, std::vector<Body> bodies,
                                const std::function<void(const SettleProgress&)>& progress);

double cross_section_m2(const ContainerSpec& container);

}  // namespace intrude

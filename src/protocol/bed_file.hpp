#pragma once
// A settled bed read from a LAMMPS data file (preparation.bed_file) in place of the pour: the
// same bed in both codes for side-by-side runs, or a bed prepared elsewhere.
//
// The file's box, copied preparation.replicate times side by side (as LAMMPS `replicate`
// does), must have the container's x and y lengths; the grains are shifted so that the box
// lies on the container's, and keep their heights (the floor is z = 0 in both). They keep
// their velocities; a data file holds no contact histories, so the bed starts without them,
// as LAMMPS's read_data does.
#include "core/particles.hpp"
#include "io/scenario.hpp"
#include "protocol/pour.hpp"

namespace intrude {

// Throws InputError (key preparation.bed_file) for a file that cannot be read, a box that does
// not match, a container that is not a periodic box, or a grain outside the container.
Particles read_bed_file(const Scenario& scenario, const Container& container);

// The bed as the preparation stage hands it on: an engine holding the file's grains, and its
// measured profile.
template <class Law>
SettledBed<Law> bed_from_file(const Scenario& scenario, const Container& container, std::vector<Body> bodies);

}  // namespace intrude

#pragma once
// LAMMPS data files with `atom_style sphere` (as written by write_data), and LAMMPS-style
// replication of a bed in x and y.
//
// Read: the header counts and box, the "Atoms # sphere" section (id type diameter density x y z
// [ix iy iz]) and, if present, "Velocities" (id vx vy vz wx wy wz). Other sections are skipped.
// Image flags are ignored: the positions in the box are what a periodic engine needs.
#include <string>
#include <vector>

#include "core/particles.hpp"
#include "geometry/domain.hpp"

namespace intrude {

struct LammpsBed {
  Domain domain;  // box only: a data file does not record which sides are periodic
  std::vector<GrainInit> grains;  // ordered by LAMMPS id; material = atom type - 1
};

// Throws InputError (key = path) for an unreadable file or malformed content.
LammpsBed read_lammps_data(const std::string& path);

// nx x ny copies side by side, each shifted by whole box lengths; the box grows to match.
// Grains are ordered as LAMMPS `replicate` numbers them: copies with x fastest, then y, each
// copy in the original order.
LammpsBed replicate(const LammpsBed& bed, int nx, int ny);

}  // namespace intrude

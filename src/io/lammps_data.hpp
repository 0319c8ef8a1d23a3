#pragma once
// LAMMPS data files with `atom_style sphere` (as written by write_data), and LAMMPS-style
// replication of a bed in x and y.
//
// Read: the header counts and box, the "Atoms # sphere" section (id type diameter density x y z
// [ix iy iz]) and, if present, "Velocities" (id vx vy vz wx wy wz). Other sections are skipped.
#include <array>
#include <string>
#include <vector>

#include "core/particles.hpp"
#include "core/domain.hpp"

namespace intrude {

struct LammpsBed {
  Domain domain;  // box only: a data file does not record which sides are periodic
  std::vector<GrainInit> grains;  // ordered by LAMMPS id; material = atom type - 1
  // Per grain, the periodic images crossed (0 when the file has none). Only replicate needs
  // them: LAMMPS replicates unwrapped positions, which decides the copy a grain lands in.
  std::vector<std::array<int, 3>> image;
};

// Throws InputError (key = path) for an unreadable file or malformed content.
LammpsBed read_lammps_data(const std::string& path);

// A data file LAMMPS reads with `read_data` (atom_style sphere, one atom type): the box,
// "Atoms # sphere" (id type diameter density x y z 0 0 0, ids from 1 in the grains' id order)
// and "Velocities" (id vx vy vz wx wy wz). Round-trips through read_lammps_data.
std::string lammps_data_text(const Particles& grains, const Domain& domain);

// nx x ny copies side by side, each shifted by whole box lengths; the box grows to match.
// Matches LAMMPS `replicate` grain for grain: copies ordered with x fastest, then y, each in
// the original order; each copy shifts the unwrapped position and wraps it into the new box.
LammpsBed replicate(const LammpsBed& bed, int nx, int ny);

}  // namespace intrude

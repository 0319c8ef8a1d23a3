#pragma once
// The ranks' share of the box (issue 30, docs/mpi-design.md section 3): columns of whole slabs
// along x and whole cell rows along y, each with all of z. Cuts follow the global CellGrid, so
// a cell, and with it the order of its grains, is never split between ranks, and the slabs'
// colours stay those of the one-rank run. The cut decides only where a grain is computed,
// never what: any cut gives the same bytes.
#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "neighbor/cell_grid.hpp"

namespace intrude {

struct ColumnCut {
  std::vector<int> slab_cuts;  // the x parts' first slabs, then n_slabs: px + 1 entries
  std::vector<int> row_cuts;   // the y parts' first cell rows, then dims_y: py + 1 entries

  int x_parts() const { return static_cast<int>(slab_cuts.size()) - 1; }
  int y_parts() const { return static_cast<int>(row_cuts.size()) - 1; }
  int ranks() const { return x_parts() * y_parts(); }
  // Rank px_index * y_parts + py_index holds x part px_index and y part py_index.
  int rank_of(int slab, int row) const;
  int rank_of_cell(const CellGrid& grid, const std::array<int, 3>& cell) const {
    return rank_of(grid.slab_of_layer(cell[0]), cell[1]);
  }
};

// `ranks` columns of as equal a size as whole slabs and rows allow, the split into x and y
// parts the one with the least halo per column (the columns' sides, Lx/px + Ly/py). Throws
// InputError if the box has fewer slabs times rows than ranks.
ColumnCut even_column_cut(const CellGrid& grid, const std::array<double, 2>& box_xy_m, int ranks);
// x_parts by y_parts columns of as equal a size as whole slabs and rows allow (LAMMPS's
// `processors` with a z count of 1). Throws InputError if the box has fewer slabs or rows.
ColumnCut column_cut(const CellGrid& grid, int x_parts, int y_parts);
// The same parts, re-cut so that each holds as nearly equal a share of the load as whole slabs
// and rows allow: `slab_load` per slab and `row_load` per cell row (the load summed over the
// other direction), each part at least one slab or row wide. Loads of zero give `cut` back.
ColumnCut balanced_column_cut(const ColumnCut& cut, std::span<const double> slab_load, std::span<const double> row_load);

struct GhostCell {
  std::uint32_t index;  // the global cell index
  int owner;            // the rank that owns its grains
};

// The cells other ranks own within one cell of `rank`'s column (periodic sides wrapped, as the
// grid's stencil wraps them), in increasing index: where its ghosts come from.
std::vector<GhostCell> ghost_cells(const CellGrid& grid, const ColumnCut& cut, int rank);

}  // namespace intrude

#include "engine/decomposition.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "core/error.hpp"

namespace intrude {

namespace {

// The first index of each of `parts` near-equal parts of `count`, then count.
std::vector<int> even_cuts(int count, int parts) {
  std::vector<int> cuts(static_cast<std::size_t>(parts) + 1);
  for (int k = 0; k <= parts; ++k) cuts[static_cast<std::size_t>(k)] = static_cast<int>(static_cast<long long>(k) * count / parts);
  return cuts;
}

int part_of(const std::vector<int>& cuts, int index) {
  return static_cast<int>(std::upper_bound(cuts.begin(), cuts.end(), index) - cuts.begin()) - 1;
}

}  // namespace

int ColumnCut::rank_of(int slab, int row) const {
  return part_of(slab_cuts, slab) * y_parts() + part_of(row_cuts, row);
}

ColumnCut even_column_cut(const CellGrid& grid, const std::array<double, 2>& box_xy_m, int ranks) {
  const int slabs = grid.n_slabs();
  const int rows = grid.dims()[1];
  int best_px = 0;
  double best_halo = std::numeric_limits<double>::infinity();
  for (int px = 1; px <= ranks; ++px) {
    if (ranks % px != 0 || px > slabs || ranks / px > rows) continue;
    const double halo = box_xy_m[0] / px + box_xy_m[1] / (ranks / px);
    if (halo < best_halo) {
      best_halo = halo;
      best_px = px;
    }
  }
  if (best_px == 0) {
    throw InputError("ranks", std::to_string(ranks),
                     "this box takes at most " + std::to_string(slabs) + " x-slabs times " + std::to_string(rows) +
                         " cell rows, in a product that gives the rank count");
  }
  return {even_cuts(slabs, best_px), even_cuts(rows, ranks / best_px)};
}

ColumnCut column_cut(const CellGrid& grid, int x_parts, int y_parts) {
  const int slabs = grid.n_slabs();
  const int rows = grid.dims()[1];
  if (x_parts < 1 || y_parts < 1 || x_parts > slabs || y_parts > rows) {
    throw InputError("rank grid", std::to_string(x_parts) + " x " + std::to_string(y_parts),
                     "this box takes at most " + std::to_string(slabs) + " parts along x (its slabs) and " + std::to_string(rows) +
                         " along y (its cell rows)");
  }
  return {even_cuts(slabs, x_parts), even_cuts(rows, y_parts)};
}

namespace {

// The first index of each of `parts` parts of load[0..n), each cut where the running sum comes
// nearest its share k / parts of the total (the first such index on a tie), every part at least
// one index wide.
std::vector<int> balanced_cuts(std::span<const double> load, int parts, const std::vector<int>& fallback) {
  const int n = static_cast<int>(load.size());
  std::vector<double> before(static_cast<std::size_t>(n) + 1, 0.0);
  for (int i = 0; i < n; ++i) before[static_cast<std::size_t>(i) + 1] = before[static_cast<std::size_t>(i)] + load[static_cast<std::size_t>(i)];
  const double total = before.back();
  if (!(total > 0.0) || parts > n) return fallback;
  std::vector<int> cuts(static_cast<std::size_t>(parts) + 1, 0);
  cuts.back() = n;
  for (int k = 1; k < parts; ++k) {
    const double share = total * k / parts;
    int best = cuts[static_cast<std::size_t>(k) - 1] + 1;
    for (int i = best + 1; i <= n - (parts - k); ++i) {
      if (std::fabs(before[static_cast<std::size_t>(i)] - share) < std::fabs(before[static_cast<std::size_t>(best)] - share)) best = i;
    }
    cuts[static_cast<std::size_t>(k)] = best;
  }
  return cuts;
}

}  // namespace

ColumnCut balanced_column_cut(const ColumnCut& cut, std::span<const double> slab_load, std::span<const double> row_load) {
  return {balanced_cuts(slab_load, cut.x_parts(), cut.slab_cuts), balanced_cuts(row_load, cut.y_parts(), cut.row_cuts)};
}

std::vector<GhostCell> ghost_cells(const CellGrid& grid, const ColumnCut& cut, int rank) {
  const std::array<int, 3> dims = grid.dims();
  const std::array<bool, 3>& periodic = grid.periodic();
  std::vector<GhostCell> ghosts;
  for (int ix = 0; ix < dims[0]; ++ix) {
    for (int iy = 0; iy < dims[1]; ++iy) {
      if (cut.rank_of_cell(grid, {ix, iy, 0}) != rank) continue;
      for (int iz = 0; iz < dims[2]; ++iz) {
        for (int dx = -1; dx <= 1; ++dx) {
          for (int dy = -1; dy <= 1; ++dy) {
            for (int dz = -1; dz <= 1; ++dz) {
              std::array<int, 3> n{ix + dx, iy + dy, iz + dz};
              bool inside = true;
              for (int d = 0; d < 3; ++d) {
                if (periodic[d]) {
                  n[d] = (n[d] + dims[d]) % dims[d];
                } else if (n[d] < 0 || n[d] >= dims[d]) {
                  inside = false;
                }
              }
              if (!inside) continue;
              const int owner = cut.rank_of_cell(grid, n);
              if (owner != rank) ghosts.push_back({grid.index(n), owner});
            }
          }
        }
      }
    }
  }
  std::sort(ghosts.begin(), ghosts.end(), [](const GhostCell& a, const GhostCell& b) { return a.index < b.index; });
  ghosts.erase(std::unique(ghosts.begin(), ghosts.end(), [](const GhostCell& a, const GhostCell& b) { return a.index == b.index; }),
               ghosts.end());
  return ghosts;
}

}  // namespace intrude

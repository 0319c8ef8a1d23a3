#include "neighbor/cell_grid.hpp"

#include <algorithm>
#include <cmath>

namespace intrude {

CellGrid::CellGrid(const Domain& domain, double min_cell_size) : domain_(domain) {
  const Vec3 l = domain.length();
  const double lengths[3] = {l.x, l.y, l.z};
  // Cells grow beyond the cutoff only if a huge, sparse domain would otherwise need more
  // than max_cells of them.
  constexpr double max_cells = 1 << 24;
  double cell_size = min_cell_size;
  for (;;) {
    double total = 1.0;
    for (int d = 0; d < 3; ++d) {
      dims_[d] = static_cast<int>(std::max(1.0, std::floor(lengths[d] / cell_size)));
      total *= dims_[d];
    }
    if (total <= max_cells) break;
    cell_size *= 1.25;
  }
  for (int d = 0; d < 3; ++d) inv_cell_[d] = dims_[d] / lengths[d];
  // Slabs of whole x-layers, about kLayersPerSlab each: thick enough that most neighbours
  // share a slab (and so lie close in memory), thin enough to leave many slabs to share among
  // threads. Colouring alternates, so a periodic x needs an even count of at least 4; the count
  // is a multiple of 4 so that each colour has an even count to share between two threads (5
  // slabs of a colour on 2 threads cost 3 slab-times, not 2.5). Below 4 layers there is one
  // slab and the force loop runs serially. The count depends on the domain alone, never on the
  // threads, so neither does the order of the force sums.
  constexpr int kLayersPerSlab = 4;
  int slabs = 4 * static_cast<int>(std::lround(dims_[0] / (4.0 * kLayersPerSlab)));
  if (slabs < 4) slabs = dims_[0] >= 4 ? 4 : 1;
  n_slabs_ = std::max(slabs, 1);
  layer_slab_.resize(dims_[0]);
  for (int ix = 0; ix < dims_[0]; ++ix) {
    layer_slab_[ix] = static_cast<int>(static_cast<long long>(ix) * n_slabs_ / dims_[0]);
  }
  slab_first_layer_.assign(n_slabs_ + 1, dims_[0]);
  for (int ix = dims_[0] - 1; ix >= 0; --ix) slab_first_layer_[layer_slab_[ix]] = ix;
  slab_first_cell_.assign(n_slabs_ + 1, 0);
  const std::size_t layer_cells = static_cast<std::size_t>(dims_[1]) * dims_[2];
  for (int s = 0; s < n_slabs_; ++s) {
    slab_first_cell_[s + 1] = slab_first_cell_[s] + layer_cells * (slab_first_layer_[s + 1] - slab_first_layer_[s]);
  }
}

std::array<int, 3> CellGrid::coords(double x, double y, double z) const {
  const double p[3] = {x - domain_.lo.x, y - domain_.lo.y, z - domain_.lo.z};
  std::array<int, 3> c{};
  for (int d = 0; d < 3; ++d) {
    int k = static_cast<int>(std::floor(p[d] * inv_cell_[d]));
    if (domain_.periodic[d]) {
      k %= dims_[d];
      if (k < 0) k += dims_[d];
    } else {
      k = std::clamp(k, 0, dims_[d] - 1);
    }
    c[d] = k;
  }
  return c;
}

void CellGrid::stencil(const std::array<int, 3>& c, std::vector<StencilCell>& out) const {
  out.clear();
  for (int dx = -1; dx <= 1; ++dx) {
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dz = -1; dz <= 1; ++dz) {
        std::array<int, 3> n{c[0] + dx, c[1] + dy, c[2] + dz};
        bool inside = true;
        for (int d = 0; d < 3; ++d) {
          if (domain_.periodic[d]) {
            n[d] = (n[d] + dims_[d]) % dims_[d];
          } else if (n[d] < 0 || n[d] >= dims_[d]) {
            inside = false;
          }
        }
        if (inside) out.push_back({index(n), layer_slab_[n[0]]});
      }
    }
  }
  std::sort(out.begin(), out.end(), [](const StencilCell& a, const StencilCell& b) { return a.index < b.index; });
  out.erase(std::unique(out.begin(), out.end(), [](const StencilCell& a, const StencilCell& b) { return a.index == b.index; }),
            out.end());
}

}  // namespace intrude

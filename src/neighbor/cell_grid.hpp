#pragma once
// A uniform cell grid over the domain, with cells at least one interaction cutoff wide, and
// its grouping of x-layers into slabs. Grains are sorted by cell, slab by slab, so a slab is a
// contiguous index range; the force loop runs slabs of one colour in parallel (see
// neighbor/neighbor_lists.hpp for why that makes the result independent of the thread count).
//
// Within a slab the cells run with x fastest, then z, then y: a grain's neighbours in every
// direction then lie within a few hundred indices of it, whatever the size of the bed, so the
// force loop's working set stays in the core's cache (with x slowest, the neighbours in the
// next x-layer lay a whole layer of the bed away).
#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "core/domain.hpp"

namespace intrude {

class CellGrid {
 public:
  CellGrid() = default;
  CellGrid(const Domain& domain, double min_cell_size);

  std::array<int, 3> dims() const { return dims_; }
  std::size_t n_cells() const { return static_cast<std::size_t>(dims_[0]) * dims_[1] * dims_[2]; }
  int n_slabs() const { return n_slabs_; }
  int slab_of_layer(int ix) const { return layer_slab_[ix]; }
  const std::array<bool, 3>& periodic() const { return domain_.periodic; }

  // Cell coordinates of a point: wrapped along periodic axes, clamped along the others
  // (clamping never separates two points that are closer than a cell).
  std::array<int, 3> coords(double x, double y, double z) const;
  std::uint32_t index(const std::array<int, 3>& c) const {
    const int s = layer_slab_[c[0]];
    const int layers = slab_first_layer_[s + 1] - slab_first_layer_[s];
    return static_cast<std::uint32_t>(slab_first_cell_[s] +
                                      (static_cast<std::size_t>(c[1]) * dims_[2] + c[2]) * layers + (c[0] - slab_first_layer_[s]));
  }
  // The first cell index of slab s (s = n_slabs() gives n_cells()).
  std::size_t slab_first_cell(int s) const { return slab_first_cell_[s]; }

  struct StencilCell {
    std::uint32_t index;
    int slab;
  };
  // The distinct cells within one cell of c (c included), in increasing index order.
  void stencil(const std::array<int, 3>& c, std::vector<StencilCell>& out) const;

 private:
  Domain domain_;
  std::array<int, 3> dims_{1, 1, 1};
  std::array<double, 3> inv_cell_{0.0, 0.0, 0.0};
  int n_slabs_ = 1;
  std::vector<int> layer_slab_;
  std::vector<int> slab_first_layer_;          // n_slabs + 1
  std::vector<std::size_t> slab_first_cell_;   // n_slabs + 1
};

}  // namespace intrude

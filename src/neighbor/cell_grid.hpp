#pragma once
// A uniform cell grid over the domain, with cells at least one interaction cutoff wide, and
// its grouping of x-layers into slabs. Grains are sorted by cell (x slowest), so a slab is a
// contiguous index range; the force loop runs slabs of one colour in parallel (see
// neighbor/neighbor_lists.hpp for why that makes the result independent of the thread count).
#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "geometry/domain.hpp"

namespace intrude {

class CellGrid {
 public:
  CellGrid() = default;
  CellGrid(const Domain& domain, double min_cell_size);

  std::array<int, 3> dims() const { return dims_; }
  std::size_t n_cells() const { return static_cast<std::size_t>(dims_[0]) * dims_[1] * dims_[2]; }
  int n_slabs() const { return n_slabs_; }
  int slab_of_layer(int ix) const { return layer_slab_[ix]; }

  // Cell coordinates of a point: wrapped along periodic axes, clamped along the others
  // (clamping never separates two points that are closer than a cell).
  std::array<int, 3> coords(double x, double y, double z) const;
  std::uint32_t index(const std::array<int, 3>& c) const {
    return static_cast<std::uint32_t>((c[0] * dims_[1] + c[1]) * dims_[2] + c[2]);
  }

  // The distinct cells within one cell of c (c included), in a fixed order.
  void stencil(const std::array<int, 3>& c, std::vector<std::uint32_t>& out) const;

 private:
  Domain domain_;
  std::array<int, 3> dims_{1, 1, 1};
  std::array<double, 3> inv_cell_{0.0, 0.0, 0.0};
  int n_slabs_ = 1;
  std::vector<int> layer_slab_;
};

}  // namespace intrude

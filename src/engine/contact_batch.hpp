#pragma once
// Scratch for the batched force loop: one per thread, sized at each list rebuild, so the step
// itself never allocates.
//
// The force loop takes a chunk of owner grains at a time in three passes: screen their list
// entries and compact the touching ones here (with the separation already computed), evaluate
// the contact law over the whole batch in one loop the compiler vectorises (gathers of the
// two grains' state, the law's branches as masks), then add the forces to the grains in list
// order. Each grain receives its contributions in list order, a fixed sequence that does not
// depend on the thread count. Passes 1 and 3 walk a chunk's entries in one flat loop, with no
// branch per grain: a loop per owner ends in a mispredicted branch at nearly every grain.
#include <cstdint>
#include <vector>

namespace intrude {

struct alignas(32) PositionRadius {
  double x, y, z, radius;  // m
};

template <class History>
struct ContactBatch {
  // Owner grains per chunk: at most 256, as an entry's owner is kept as its place in the chunk
  // in one byte. The batch holds only the touching pairs, so it stays in L1/L2 even so, and the
  // law's loop runs long enough to pay for itself (measured: docs/performance.md, "Tuning
  // constants").
  static constexpr std::uint32_t kChunkGrains = 256;

  std::vector<std::uint32_t> owner, partner, entry;  // i, j, list entry k
  std::vector<double> dx, dy, dz;                    // x_i - x_j (minimum image), m
  // What the law needs of the two grains' motion (batch_motion.hpp).
  std::vector<double> dvx, dvy, dvz, sx, sy, sz, radius_i, radius_j, radius_sum, effective_radius, effective_mass;
  std::vector<double> fx, fy, fz;                    // force on i, N
  std::vector<double> nx_ft_x, nx_ft_y, nx_ft_z;     // n x F_t (torque on i is -R_i of it), N
  // The contacts' histories, copied in and written back: the vectorised loop then reads and
  // writes them contiguously instead of scattering into the list's history array.
  std::vector<History> history;

  void reserve(std::size_t contacts) {
    for (auto* v : {&owner, &partner, &entry}) v->resize(contacts);
    for (auto* v : {&dx, &dy, &dz, &fx, &fy, &fz, &nx_ft_x, &nx_ft_y, &nx_ft_z}) v->resize(contacts);
    for (auto* v : {&dvx, &dvy, &dvz, &sx, &sy, &sz, &radius_i, &radius_j, &radius_sum, &effective_radius, &effective_mass}) {
      v->resize(contacts);
    }
    history.resize(contacts);
  }
};

}  // namespace intrude

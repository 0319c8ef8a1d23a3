#pragma once
// The near list: the entries of the Verlet list (neighbor_lists.hpp) whose two grains are less
// than a small gap apart, rebuilt from it whenever the grains may have moved half that gap.
// The force loop screens only these. On the side-by-side bed the Verlet list (skin 0.4 mm)
// holds 4.7 entries per grain, of which 3.3 lie within 50 um and 1.2-1.4 touch.
//
// A pair left out was at least `gap` apart at the build; while every grain has moved less than
// gap / 2 since, it cannot touch, so the list holds every touching pair until the next build.
// Each owner's near entries keep the order of its Verlet entries, so the force sums run in the
// same order as over the whole Verlet list and the trajectory is the same to the bit.
//
// The contact history lives beside the near list, one record per entry. A rebuild carries it
// over by walking each owner's old near entries along its Verlet entries: both are in Verlet
// order and a partner appears once per owner (a periodic side is at least two cutoffs long),
// so an old entry is the one of the Verlet entry with its partner.
#include <cmath>
#include <cstdint>
#include <vector>

#include <span>

#include "core/domain.hpp"
#include "neighbor/neighbor_lists.hpp"

namespace intrude {

struct NearList {
  std::vector<std::uint32_t> offsets;  // n + 1, CSR over owner grains (the Verlet list's owners)
  std::vector<std::uint32_t> other;    // partner per entry
  std::size_t size() const { return other.size(); }
};

// Builds `out` from the Verlet list for the grains as they are (one record per grain with x, y,
// z and radius: the force loop's packed records, one cache line per partner), with each
// entry's history taken from `previous` (the near list of the same grains in the same order,
// and its histories) or empty where it had none; previous may be null (after a re-sort).
// `scratch` holds a byte per Verlet entry between the two passes. Runs on `threads` threads;
// the result does not depend on them.
//
// `unchanged` (with `previous`; may be null): owners whose Verlet partners and themselves have
// not moved since the previous build. Their entries are the previous ones, copied without a
// distance computed: the same positions give the same entries (resting grains,
// engine/rest_zones.hpp).
template <class Stored, class Record>
void build_near_list(std::span<const Record> grains, const Domain& domain, const NeighborLists& verlet, double gap_m,
                     int threads, const NearList* previous, const std::vector<Stored>* previous_history, NearList& out,
                     std::vector<Stored>& history, std::vector<std::uint8_t>& scratch,
                     const std::uint8_t* unchanged = nullptr) {
  const std::size_t n = grains.size();
  const Record* __restrict g = grains.data();
  const std::uint32_t* __restrict v_offsets = verlet.pair_offsets.data();
  const std::uint32_t* __restrict v_other = verlet.pair_other.data();
  const MinimumImage image = domain.minimum_image();
  auto near = [=](const Record& a, const Record& b) {
    const double dx = MinimumImage::along(a.x - b.x, image.lx, image.inv_lx);
    const double dy = MinimumImage::along(a.y - b.y, image.ly, image.inv_ly);
    const double dz = MinimumImage::along(a.z - b.z, image.lz, image.inv_lz);
    const double reach = a.radius + b.radius + gap_m;
    return dx * dx + dy * dy + dz * dz < reach * reach;
  };
  const std::int64_t n_signed = static_cast<std::int64_t>(n);
  out.offsets.resize(n + 1);
  out.offsets[0] = 0;
  std::uint32_t* __restrict offsets = out.offsets.data();
  // Two passes, marking and counting then filling, so that the entries land in place on any
  // thread count.
  scratch.resize(verlet.pair_other.size());
  std::uint8_t* __restrict is_near = scratch.data();
#pragma omp parallel for schedule(static) num_threads(threads) if (threads > 1)
  for (std::int64_t s = 0; s < n_signed; ++s) {
    const auto i = static_cast<std::uint32_t>(s);
    if (unchanged != nullptr && unchanged[i]) {
      offsets[i + 1] = previous->offsets[i + 1] - previous->offsets[i];
      continue;
    }
    const Record gi = g[i];
    std::uint32_t count = 0;
    for (std::uint32_t k = v_offsets[i]; k < v_offsets[i + 1]; ++k) {
      const bool yes = near(gi, g[v_other[k]]);
      is_near[k] = yes ? 1 : 0;
      count += yes ? 1u : 0u;
    }
    offsets[i + 1] = count;
  }
  for (std::size_t i = 0; i < n; ++i) offsets[i + 1] += offsets[i];
  out.other.resize(offsets[n]);
  history.resize(offsets[n]);
  std::uint32_t* __restrict other = out.other.data();
  Stored* __restrict h = history.data();
  const bool carry = previous != nullptr && previous_history != nullptr && previous->offsets.size() == n + 1;
#pragma omp parallel for schedule(static) num_threads(threads) if (threads > 1)
  for (std::int64_t s = 0; s < n_signed; ++s) {
    const auto i = static_cast<std::uint32_t>(s);
    std::uint32_t w = offsets[i];
    std::uint32_t o = carry ? previous->offsets[i] : 0, o_end = carry ? previous->offsets[i + 1] : 0;
    if (unchanged != nullptr && unchanged[i]) {
      for (; o < o_end; ++o, ++w) {
        other[w] = previous->other[o];
        h[w] = (*previous_history)[o];
      }
      continue;
    }
    for (std::uint32_t k = v_offsets[i]; k < v_offsets[i + 1]; ++k) {
      const std::uint32_t j = v_other[k];
      const bool had = o < o_end && previous->other[o] == j;
      if (is_near[k]) {
        other[w] = j;
        h[w] = had ? (*previous_history)[o] : Stored{};
        ++w;
      }
      o += had ? 1u : 0u;
    }
  }
}

}  // namespace intrude

#include "neighbor/neighbor_lists.hpp"

#include <algorithm>
#include <cmath>

#include "core/error.hpp"
#include "core/release_storage.hpp"

namespace intrude {

void wrap_periodic(Particles& p, const Domain& domain) {
  const Vec3 l = domain.length();
  auto wrap = [](std::vector<double>& coord, double lo, double length) {
    for (double& c : coord) c -= length * std::floor((c - lo) / length);
  };
  if (domain.periodic[0]) wrap(p.x, domain.lo.x, l.x);
  if (domain.periodic[1]) wrap(p.y, domain.lo.y, l.y);
  if (domain.periodic[2]) wrap(p.z, domain.lo.z, l.z);
}

namespace {

// A pair belongs to the grain in the lower slab (the last slab's across a periodic x seam),
// and within a slab to the lower index: slab si's grains own pairs into the slab after it.
int next_slab(int si, int n_slabs, bool periodic_x) { return periodic_x ? (si + 1) % n_slabs : si + 1; }

// A slab's share of the pair list: the last build's entries per grain times this, plus the
// slack. On the benchmark beds of 1e4, 1e5 and 1e6 grains no slab outgrew its share (the
// fullest used 91 % of it); one that does costs a copy of the list, not a wrong one.
constexpr double kShareMargin = 1.1;
constexpr std::size_t kShareSlack = 64;

}  // namespace

namespace {

void check_periodic_lengths(const Domain& domain, double cutoff) {
  const Vec3 l = domain.length();
  const double lengths[3] = {l.x, l.y, l.z};
  for (int d = 0; d < 3; ++d) {
    if (domain.periodic[d] && lengths[d] < 2.0 * cutoff) {
      throw InputError("container", "periodic length " + std::to_string(lengths[d]) + " m",
                       "a periodic side must be at least twice the neighbour cutoff (" + std::to_string(2.0 * cutoff) + " m)");
    }
  }
}

// Counting sort by cell, stable in the current index order: the grains re-sorted, the order
// applied returned, and where each cell's grains start.
std::vector<std::uint32_t> sort_by_cell(Particles& p, const CellGrid& grid, int threads, std::vector<std::uint32_t>& cell_start) {
  const std::size_t n = p.size();
  std::vector<std::uint32_t> cell_of(n);
  const std::int64_t n_signed = static_cast<std::int64_t>(n);
#pragma omp parallel for schedule(static) num_threads(threads) if (threads > 1)
  for (std::int64_t s = 0; s < n_signed; ++s) {
    const auto i = static_cast<std::size_t>(s);
    cell_of[i] = grid.index(grid.coords(p.x[i], p.y[i], p.z[i]));
  }
  cell_start.assign(grid.n_cells() + 1, 0);
  for (std::size_t i = 0; i < n; ++i) ++cell_start[cell_of[i] + 1];
  for (std::size_t c = 0; c < grid.n_cells(); ++c) cell_start[c + 1] += cell_start[c];
  std::vector<std::uint32_t> order(n);
  std::vector<std::uint32_t> fill(cell_start.begin(), cell_start.end() - 1);
  for (std::size_t i = 0; i < n; ++i) order[fill[cell_of[i]]++] = static_cast<std::uint32_t>(i);
  p.permute(order, threads);
  return order;
}

// One slab's pairs, walking its cells in index order (so the grains in theirs), into its share
// of pair_other and, past the share, into `rest`; each owner's entry count into pair_offsets.
struct SlabSearch {
  const Particles& p;
  const Domain& domain;
  const CellGrid& grid;
  const std::vector<std::uint32_t>& cell_start;
  double skin;
  int n_slabs;
};

void search_slab(const SlabSearch& g, int si, std::uint32_t* share, std::size_t share_size, std::vector<std::uint32_t>& rest,
                 std::vector<std::uint32_t>& pair_offsets, std::vector<CellGrid::StencilCell>& stencil, std::vector<int>& layers) {
  const auto dims = g.grid.dims();
  const MinimumImage image = g.domain.minimum_image();  // once, not a division per candidate pair
  std::size_t written = 0;
  layers.clear();
  for (int ix = 0; ix < dims[0]; ++ix) {
    if (g.grid.slab_of_layer(ix) == si) layers.push_back(ix);
  }
  for (int iy = 0; iy < dims[1]; ++iy) {
    for (int iz = 0; iz < dims[2]; ++iz) {
      for (int ix : layers) {
        const std::uint32_t c = g.grid.index({ix, iy, iz});
        if (g.cell_start[c] == g.cell_start[c + 1]) continue;
        g.grid.stencil({ix, iy, iz}, stencil);
        // Only the cells that can hold a partner i owns: the grains are sorted by cell, so
        // within the slab those are i's own cell (after i) and the cells after it, and outside
        // it the next slab's.
        std::erase_if(stencil, [&](const CellGrid::StencilCell& nc) {
          return nc.slab == si ? nc.index < c : nc.slab != next_slab(si, g.n_slabs, g.domain.periodic[0]);
        });
        for (std::uint32_t i = g.cell_start[c]; i < g.cell_start[c + 1]; ++i) {
          const Vec3 xi = g.p.position(i);
          const std::size_t before = written + rest.size();
          for (const CellGrid::StencilCell& nc : stencil) {
            const std::uint32_t first = nc.index == c ? i + 1 : g.cell_start[nc.index];
            for (std::uint32_t j = first; j < g.cell_start[nc.index + 1]; ++j) {
              const double reach = g.p.radius[i] + g.p.radius[j] + g.skin;
              if (norm2(image(xi - g.p.position(j))) < reach * reach) {
                if (written < share_size) {
                  share[written++] = j;
                } else {
                  rest.push_back(j);
                }
              }
            }
          }
          pair_offsets[i + 1] = static_cast<std::uint32_t>(written + rest.size() - before);
        }
      }
    }
  }
}

// The shares closed up in slab order (with the entries kept aside, if any slab outgrew its share).
void close_shares(NeighborLists& lists, const std::vector<std::size_t>& share_begin,
                  const std::vector<std::vector<std::uint32_t>>& overflow) {
  const std::size_t n = lists.pair_offsets.size() - 1;
  for (std::size_t i = 0; i < n; ++i) lists.pair_offsets[i + 1] += lists.pair_offsets[i];
  const std::size_t total = lists.pair_offsets[n];
  auto slab_entries = [&](int si) { return lists.pair_offsets[lists.slab_begin[si + 1]] - lists.pair_offsets[lists.slab_begin[si]]; };
  const bool overflowed = std::any_of(overflow.begin(), overflow.end(), [](const auto& v) { return !v.empty(); });
  if (!overflowed) {
    // Every share held its slab, so no slab starts after its share did and the shares close up
    // in slab order without overwriting one not yet moved.
    for (int si = 0; si < lists.n_slabs; ++si) {
      const std::uint32_t* from = lists.pair_other.data() + share_begin[si];
      std::uint32_t* to = lists.pair_other.data() + lists.pair_offsets[lists.slab_begin[si]];
      if (to != from) std::copy(from, from + slab_entries(si), to);
    }
    lists.pair_other.resize(total);
    return;
  }
  std::vector<std::uint32_t> joined(total);
  for (int si = 0; si < lists.n_slabs; ++si) {
    const std::vector<std::uint32_t>& rest = overflow[static_cast<std::size_t>(si)];
    const std::size_t in_share = slab_entries(si) - rest.size();
    const std::uint32_t* from = lists.pair_other.data() + share_begin[si];
    std::uint32_t* to = joined.data() + lists.pair_offsets[lists.slab_begin[si]];
    std::copy(rest.begin(), rest.end(), std::copy(from, from + in_share, to));
  }
  lists.pair_other.swap(joined);
}

}  // namespace

std::vector<std::uint32_t> rebuild_neighbor_lists(Particles& p, const Domain& domain, const NeighborSettings& settings,
                                                  NeighborLists& lists) {
  const double cutoff = 2.0 * settings.max_radius + settings.skin;
  check_periodic_lengths(domain, cutoff);
  wrap_periodic(p, domain);
  const CellGrid grid(domain, cutoff);
  const std::size_t n = p.size();
  const int threads = std::max(settings.threads, 1);
  std::vector<std::uint32_t> cell_start;
  const std::vector<std::uint32_t> order = sort_by_cell(p, grid, threads, cell_start);

  // Slab ranges: the cells of a slab are numbered together (cell_grid.hpp).
  lists.n_slabs = grid.n_slabs();
  lists.slab_begin.resize(lists.n_slabs + 1);
  for (int s = 0; s <= lists.n_slabs; ++s) lists.slab_begin[s] = cell_start[grid.slab_first_cell(s)];

  // Slabs are independent: each writes its entries into its own share of pair_other, and the
  // shares are then closed up in slab order, so the lists do not depend on the thread count. A
  // share is sized from the last build's entries per grain, with a margin; a slab that outgrows
  // it keeps the rest aside (docs/performance.md: per-slab vectors joined after the search took
  // 40 % longer on two threads).
  const std::size_t old_grains = lists.pair_offsets.size() > 1 ? lists.pair_offsets.size() - 1 : 0;
  const double entries_per_grain = old_grains > 0 ? static_cast<double>(lists.pair_other.size()) / static_cast<double>(old_grains) : 0.0;
  const int n_slabs = lists.n_slabs;
  std::vector<std::size_t> share_begin(static_cast<std::size_t>(n_slabs) + 1, 0);
  for (int si = 0; si < n_slabs; ++si) {
    const std::size_t grains = lists.slab_begin[si + 1] - lists.slab_begin[si];
    share_begin[si + 1] = share_begin[si] + static_cast<std::size_t>(kShareMargin * entries_per_grain * static_cast<double>(grains)) + kShareSlack;
  }
  // Storage large enough is reused as it is; the old entries need not survive.
  if (lists.pair_other.capacity() < share_begin[n_slabs]) release_storage(lists.pair_other);
  lists.pair_other.resize(share_begin[n_slabs]);
  std::vector<std::vector<std::uint32_t>> overflow(static_cast<std::size_t>(n_slabs));
  lists.pair_offsets.assign(n + 1, 0);
  const SlabSearch search{p, domain, grid, cell_start, settings.skin, n_slabs};
#pragma omp parallel num_threads(threads) if (threads > 1)
  {
    std::vector<CellGrid::StencilCell> stencil;
    std::vector<int> layers;
#pragma omp for schedule(dynamic, 1)
    for (int si = 0; si < n_slabs; ++si) {
      search_slab(search, si, lists.pair_other.data() + share_begin[si], share_begin[si + 1] - share_begin[si],
                  overflow[static_cast<std::size_t>(si)], lists.pair_offsets, stencil, layers);
    }
  }
  close_shares(lists, share_begin, overflow);

  lists.x0.resize(n);
  lists.y0.resize(n);
  lists.z0.resize(n);
  const std::int64_t n_signed = static_cast<std::int64_t>(n);
#pragma omp parallel for schedule(static) num_threads(threads) if (threads > 1)
  for (std::int64_t s = 0; s < n_signed; ++s) {
    const auto i = static_cast<std::size_t>(s);
    lists.x0[i] = p.x[i];
    lists.y0[i] = p.y[i];
    lists.z0[i] = p.z[i];
  }
  return order;
}

bool grains_moved_past_half_skin(const Particles& p, const NeighborLists& lists, double skin) {
  if (lists.x0.size() != p.size()) return true;
  const double limit2 = 0.25 * skin * skin;
  const std::size_t n = p.size();
  double max2 = 0.0;
#pragma omp simd reduction(max : max2)
  for (std::size_t i = 0; i < n; ++i) {
    const double dx = p.x[i] - lists.x0[i], dy = p.y[i] - lists.y0[i], dz = p.z[i] - lists.z0[i];
    max2 = std::max(max2, dx * dx + dy * dy + dz * dz);
  }
  return max2 > limit2;
}

}  // namespace intrude

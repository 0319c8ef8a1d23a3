// The ranks' columns (engine/decomposition.hpp): every cell on exactly one rank, in whole slabs
// and cell rows, and each rank's ghost cells exactly what the grid's own stencil reaches from
// its cells, checked against CellGrid::stencil, which the neighbour search uses.
#include <gtest/gtest.h>

#include <algorithm>
#include <set>

#include "core/error.hpp"
#include "engine/decomposition.hpp"

namespace intrude {
namespace {

constexpr double kCell = 0.0024;

Domain box(bool periodic_x, bool periodic_y) {
  Domain d;
  d.lo = {0.0, 0.0, 0.0};
  d.hi = {0.03, 0.024, 0.01};  // 12 x 10 x 4 cells, 4 slabs of 3 layers
  d.periodic = {periodic_x, periodic_y, false};
  return d;
}

void expect_columns(const CellGrid& grid, const ColumnCut& cut, int ranks) {
  ASSERT_EQ(cut.ranks(), ranks);
  const auto dims = grid.dims();
  std::vector<int> cells_of(static_cast<std::size_t>(ranks), 0);
  for (int ix = 0; ix < dims[0]; ++ix) {
    for (int iy = 0; iy < dims[1]; ++iy) {
      const int r = cut.rank_of_cell(grid, {ix, iy, 0});
      ASSERT_GE(r, 0);
      ASSERT_LT(r, ranks);
      ++cells_of[static_cast<std::size_t>(r)];
      for (int iz = 1; iz < dims[2]; ++iz) EXPECT_EQ(cut.rank_of_cell(grid, {ix, iy, iz}), r) << "a column has all of z";
      // a layer's slab has one rank per row: no slab is split along x
      EXPECT_EQ(cut.rank_of(grid.slab_of_layer(ix), iy), r);
    }
  }
  EXPECT_GT(*std::min_element(cells_of.begin(), cells_of.end()), 0) << "a rank without cells";
  // whole slabs and whole rows, split as evenly as they go: the parts differ by one at most
  auto parts_differ_by_at_most_one = [](const std::vector<int>& cuts, int count) {
    int fewest = count, most = 0;
    for (std::size_t k = 0; k + 1 < cuts.size(); ++k) {
      fewest = std::min(fewest, cuts[k + 1] - cuts[k]);
      most = std::max(most, cuts[k + 1] - cuts[k]);
    }
    return cuts.front() == 0 && cuts.back() == count && most - fewest <= 1;
  };
  EXPECT_TRUE(parts_differ_by_at_most_one(cut.slab_cuts, grid.n_slabs()));
  EXPECT_TRUE(parts_differ_by_at_most_one(cut.row_cuts, dims[1]));
}

class Cuts : public ::testing::TestWithParam<std::tuple<int, bool>> {};

TEST_P(Cuts, EveryCellHasOneRankAndTheGhostsAreWhatTheStencilReaches) {
  const auto [ranks, periodic] = GetParam();
  const Domain d = box(periodic, periodic);
  const CellGrid grid(d, kCell);
  ASSERT_EQ(grid.n_slabs(), 4);
  const ColumnCut cut = even_column_cut(grid, {d.length().x, d.length().y}, ranks);
  expect_columns(grid, cut, ranks);
  const auto dims = grid.dims();
  std::vector<CellGrid::StencilCell> stencil;
  for (int r = 0; r < ranks; ++r) {
    const std::vector<GhostCell> ghosts = ghost_cells(grid, cut, r);
    std::set<std::uint32_t> ghost_set, reached;
    for (const GhostCell& g : ghosts) {
      EXPECT_TRUE(ghost_set.insert(g.index).second) << "a ghost cell twice";
      EXPECT_NE(g.owner, r);
    }
    std::set<std::uint32_t> owned;
    for (int ix = 0; ix < dims[0]; ++ix) {
      for (int iy = 0; iy < dims[1]; ++iy) {
        for (int iz = 0; iz < dims[2]; ++iz) {
          if (cut.rank_of_cell(grid, {ix, iy, iz}) == r) owned.insert(grid.index({ix, iy, iz}));
        }
      }
    }
    for (int ix = 0; ix < dims[0]; ++ix) {
      for (int iy = 0; iy < dims[1]; ++iy) {
        for (int iz = 0; iz < dims[2]; ++iz) {
          if (cut.rank_of_cell(grid, {ix, iy, iz}) != r) continue;
          grid.stencil({ix, iy, iz}, stencil);
          for (const auto& nc : stencil) {
            if (!owned.count(nc.index)) reached.insert(nc.index);
          }
        }
      }
    }
    EXPECT_EQ(ghost_set, reached) << "rank " << r << " of " << ranks;
    // each ghost's owner is the rank whose column holds it
    for (const GhostCell& g : ghosts) {
      bool found = false;
      for (int ix = 0; ix < dims[0] && !found; ++ix) {
        for (int iy = 0; iy < dims[1] && !found; ++iy) {
          for (int iz = 0; iz < dims[2] && !found; ++iz) {
            if (grid.index({ix, iy, iz}) == g.index) {
              EXPECT_EQ(cut.rank_of_cell(grid, {ix, iy, iz}), g.owner);
              found = true;
            }
          }
        }
      }
      EXPECT_TRUE(found);
    }
    if (ranks == 1) {
      EXPECT_TRUE(ghosts.empty());
    }
  }
}

INSTANTIATE_TEST_SUITE_P(RanksAndSides, Cuts,
                         ::testing::Combine(::testing::Values(1, 2, 3, 4, 6, 8), ::testing::Values(true, false)));

TEST(Cuts, FourRanksOnASquareBoxAreTwoByTwo) {
  Domain d = box(true, true);
  d.hi = {0.03, 0.03, 0.01};
  const ColumnCut cut = even_column_cut(CellGrid(d, kCell), {0.03, 0.03}, 4);
  EXPECT_EQ(cut.x_parts(), 2);
  EXPECT_EQ(cut.y_parts(), 2);
}

// Worked by hand: the cut falls where the running load comes nearest each equal share.
TEST(Cuts, ABalancedCutGivesEachPartAnEqualShareOfTheLoadAsWholeSlabsAllow) {
  const ColumnCut even{{0, 2, 4}, {0, 5, 10}};
  const std::vector<double> slabs{10.0, 1.0, 1.0, 1.0};  // total 13: the share 6.5 is nearest 10 (slab 0 alone)
  const std::vector<double> rows{1, 1, 1, 1, 1, 1, 1, 1, 4, 4};  // total 16: 8 is reached after the eighth row
  const ColumnCut cut = balanced_column_cut(even, slabs, rows);
  EXPECT_EQ(cut.slab_cuts, (std::vector<int>{0, 1, 4}));
  EXPECT_EQ(cut.row_cuts, (std::vector<int>{0, 8, 10}));
  // Every part keeps at least one slab, even where the load is all in the last one.
  const ColumnCut three{{0, 1, 2, 4}, {0, 10}};
  EXPECT_EQ(balanced_column_cut(three, std::vector<double>{0, 0, 0, 10}, std::vector<double>(10, 1.0)).slab_cuts,
            (std::vector<int>{0, 1, 2, 4}));
  // No load: the cut as it was.
  EXPECT_EQ(balanced_column_cut(even, std::vector<double>(4, 0.0), std::vector<double>(10, 0.0)).row_cuts, even.row_cuts);
}

TEST(Cuts, MoreRanksThanSlabsTimesRowsAreRefusedNamingTheRanks) {
  const Domain d = box(true, true);
  try {
    even_column_cut(CellGrid(d, kCell), {d.length().x, d.length().y}, 41);  // 4 slabs x 10 rows = 40; 41 is prime
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "ranks");
    EXPECT_EQ(e.value(), "41");
  }
}

}  // namespace
}  // namespace intrude

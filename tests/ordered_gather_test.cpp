// Records merged into the one-rank order (engine/ordered_gather.hpp): a fold over the merged
// records gives the one-rank sum's bits for any split, where the sum of per-rank partial sums
// does not.
#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include "core/error.hpp"
#include "engine/ordered_gather.hpp"
#include "engine/thread_exchange.hpp"

namespace intrude {
namespace {

struct Load {
  std::uint64_t key;
  double force;
};
auto key_of = [](const Load& l) { return l.key; };

// Forces of very different sizes, so that the order of a sum shows in its bits.
std::vector<Load> loads() {
  std::vector<Load> v;
  for (std::uint64_t k = 0; k < 60; ++k) v.push_back({k * 3 + 1, (k % 3 == 0 ? 1e16 : 1.0) * (k % 2 == 0 ? 1.0 : -1.0) + 0.1 * static_cast<double>(k)});
  return v;
}

double serial_sum(const std::vector<Load>& v) {
  double s = 0.0;
  for (const Load& l : v) s += l.force;
  return s;
}

TEST(OrderedGather, MergesAscendingListsIntoOneOrder) {
  const std::vector<Load> all = loads();
  std::vector<std::vector<Load>> lists(3);
  for (std::size_t k = 0; k < all.size(); ++k) lists[(k * 7 / 5) % 3].push_back(all[k]);
  const std::vector<Load> merged = merge_in_key_order(lists, key_of);
  ASSERT_EQ(merged.size(), all.size());
  for (std::size_t k = 0; k < all.size(); ++k) EXPECT_EQ(merged[k].key, all[k].key);
}

TEST(OrderedGather, RefusesUnsortedListsAndSharedKeys) {
  EXPECT_THROW(merge_in_key_order(std::vector<std::vector<Load>>{{{2, 0.0}, {1, 0.0}}}, key_of), RunError);
  EXPECT_THROW(merge_in_key_order(std::vector<std::vector<Load>>{{{1, 0.0}}, {{1, 0.0}}}, key_of), RunError);
}

TEST(OrderedGather, TheFoldOverVirtualRanksHasTheSerialBitsWherePartialSumsDoNot) {
  const std::vector<Load> all = loads();
  const double serial = serial_sum(all);
  bool partial_sums_differ = false;
  for (int n : {2, 3, 4}) {
    // rank r holds every record whose index mod n is r: each rank's records ascend by key
    std::vector<double> folded(static_cast<std::size_t>(n)), partial(static_cast<std::size_t>(n));
    run_virtual_ranks(n, [&](Exchange& ex) {
      std::vector<Load> mine;
      for (std::size_t k = 0; k < all.size(); ++k) {
        if (static_cast<int>(k % static_cast<std::size_t>(n)) == ex.rank()) mine.push_back(all[k]);
      }
      const std::vector<Load> merged = gather_in_key_order(ex, 0, std::span<const Load>(mine), key_of);
      double sum = ex.rank() == 0 ? serial_sum(merged) : -1.0;
      broadcast_value(ex, 0, sum);
      folded[static_cast<std::size_t>(ex.rank())] = sum;
      partial[static_cast<std::size_t>(ex.rank())] = serial_sum(mine);
    });
    for (double f : folded) EXPECT_EQ(f, serial) << n << " ranks";
    double of_partials = 0.0;
    for (double p : partial) of_partials += p;
    partial_sums_differ |= of_partials != serial;
  }
  // The data must be able to tell the two apart, or the test above shows nothing.
  EXPECT_TRUE(partial_sums_differ);
}

}  // namespace
}  // namespace intrude

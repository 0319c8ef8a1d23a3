// The slab claims hand out every index of a range exactly once, from either end, also when two
// threads take from the two ends at the same time.
#include <gtest/gtest.h>

#include <thread>
#include <vector>

#include "engine/slab_claims.hpp"

namespace intrude {
namespace {

TEST(SlabClaims, FrontAndBackMeetWithoutOverlap) {
  SlabClaims claims;
  claims.reset(3, 8);
  std::size_t k = 0;
  ASSERT_TRUE(claims.take_front(k));
  EXPECT_EQ(k, 3u);
  ASSERT_TRUE(claims.take_back(k));
  EXPECT_EQ(k, 7u);
  ASSERT_TRUE(claims.take_front(k));
  EXPECT_EQ(k, 4u);
  ASSERT_TRUE(claims.take_back(k));
  EXPECT_EQ(k, 6u);
  ASSERT_TRUE(claims.take_front(k));
  EXPECT_EQ(k, 5u);
  EXPECT_FALSE(claims.take_front(k));
  EXPECT_FALSE(claims.take_back(k));
  claims.reset(2, 2);
  EXPECT_FALSE(claims.take_front(k));
}

TEST(SlabClaims, TwoThreadsTakeEachIndexOnce) {
  constexpr std::size_t kCount = 200000;
  SlabClaims claims;
  claims.reset(0, kCount);
  std::vector<int> taken_by_front(kCount, 0), taken_by_back(kCount, 0);
  std::thread back([&] {
    for (std::size_t k; claims.take_back(k);) ++taken_by_back[k];
  });
  for (std::size_t k; claims.take_front(k);) ++taken_by_front[k];
  back.join();
  std::size_t front_count = 0;
  for (std::size_t k = 0; k < kCount; ++k) {
    ASSERT_EQ(taken_by_front[k] + taken_by_back[k], 1) << "index " << k;
    front_count += static_cast<std::size_t>(taken_by_front[k]);
  }
  // The front's indices are a prefix and the back's the rest: they met once.
  for (std::size_t k = 0; k < kCount; ++k) EXPECT_EQ(taken_by_front[k], k < front_count ? 1 : 0);
}

}  // namespace
}  // namespace intrude

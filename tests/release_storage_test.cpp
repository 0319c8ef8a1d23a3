// release_storage gives a vector's memory back; `v = {}` would only empty it.
#include <gtest/gtest.h>

#include <vector>

#include "core/release_storage.hpp"

namespace intrude {
namespace {

TEST(ReleaseStorage, LeavesNoCapacity) {
  std::vector<double> v(1000, 1.0);
  release_storage(v);
  EXPECT_TRUE(v.empty());
  EXPECT_EQ(v.capacity(), 0u);
}

}  // namespace
}  // namespace intrude

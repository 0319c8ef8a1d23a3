// The ranks' exchange (engine/exchange.hpp, engine/thread_exchange.hpp): what each collective
// delivers, that every rank gets the same bits of a maximum, and that a failing rank brings
// the others down instead of leaving them waiting.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstring>
#include <limits>

#include "core/error.hpp"
#include "engine/exchange.hpp"
#include "engine/thread_exchange.hpp"

namespace intrude {
namespace {

Bytes message(int from, int to, int round) {
  Bytes b(static_cast<std::size_t>(1 + (from + to + round) % 5));
  for (std::size_t k = 0; k < b.size(); ++k) b[k] = static_cast<std::byte>(from * 31 + to * 7 + round + static_cast<int>(k));
  return b;
}

TEST(SoloExchange, IsOneRankThatHearsItself) {
  SoloExchange solo;
  EXPECT_EQ(solo.rank(), 0);
  EXPECT_EQ(solo.size(), 1);
  std::vector<Bytes> out{message(0, 0, 3)};
  EXPECT_EQ(solo.all_to_all(out), out);
  EXPECT_EQ(solo.gather(0, message(0, 0, 1)), std::vector<Bytes>{message(0, 0, 1)});
  double v[2] = {-1.0, 2.0};
  solo.max_in_place(v);
  EXPECT_EQ(v[0], -1.0);
  EXPECT_EQ(v[1], 2.0);
}

class VirtualRanks : public ::testing::TestWithParam<int> {};

TEST_P(VirtualRanks, AllToAllDeliversEachMessageToItsRankOverManyRounds) {
  const int n = GetParam();
  std::atomic<int> wrong{0};
  run_virtual_ranks(n, [&](Exchange& ex) {
    for (int round = 0; round < 200; ++round) {
      std::vector<Bytes> out(static_cast<std::size_t>(n));
      for (int to = 0; to < n; ++to) out[static_cast<std::size_t>(to)] = message(ex.rank(), to, round);
      const std::vector<Bytes> in = ex.all_to_all(out);
      for (int from = 0; from < n; ++from) {
        if (in[static_cast<std::size_t>(from)] != message(from, ex.rank(), round)) ++wrong;
      }
    }
  });
  EXPECT_EQ(wrong.load(), 0);
}

TEST_P(VirtualRanks, GatherAndBroadcastReachTheirRanks) {
  const int n = GetParam();
  const int root = n - 1;
  std::atomic<int> wrong{0};
  run_virtual_ranks(n, [&](Exchange& ex) {
    const std::vector<Bytes> all = ex.gather(root, message(ex.rank(), root, 9));
    if (ex.rank() == root) {
      if (static_cast<int>(all.size()) != n) ++wrong;
      for (int from = 0; from < n && from < static_cast<int>(all.size()); ++from) {
        if (all[static_cast<std::size_t>(from)] != message(from, root, 9)) ++wrong;
      }
    } else if (!all.empty()) {
      ++wrong;
    }
    Bytes b = ex.rank() == root ? message(root, 0, 4) : message(ex.rank(), 1, 0);
    ex.broadcast(root, b);
    if (b != message(root, 0, 4)) ++wrong;
  });
  EXPECT_EQ(wrong.load(), 0);
}

TEST_P(VirtualRanks, EveryRankGetsTheSameBitsOfTheMaximum) {
  const int n = GetParam();
  std::vector<std::array<double, 4>> results(static_cast<std::size_t>(n));
  run_virtual_ranks(n, [&](Exchange& ex) {
    const int r = ex.rank();
    // the largest on the last rank; +0 on even ranks and -0 on odd ones; a NaN on rank 1 only
    std::array<double, 4> v{static_cast<double>(r), r % 2 == 0 ? 0.0 : -0.0, r == 1 ? std::nan("") : -1.0, -static_cast<double>(r)};
    ex.max_in_place(v);
    results[static_cast<std::size_t>(r)] = v;
  });
  for (int r = 0; r < n; ++r) {
    const auto& v = results[static_cast<std::size_t>(r)];
    EXPECT_EQ(v[0], n - 1.0);
    EXPECT_EQ(std::memcmp(&v[1], &results[0][1], sizeof(double)), 0) << "rank " << r << " got other bits of max(+0, -0)";
    EXPECT_EQ(std::isnan(v[2]), n > 1) << "rank " << r;
    EXPECT_EQ(v[3], 0.0);
  }
}

TEST_P(VirtualRanks, AFailingRankStopsTheOthersAndItsErrorIsTheOneRethrown) {
  const int n = GetParam();
  const int failing = n / 2;
  try {
    run_virtual_ranks(n, [&](Exchange& ex) {
      double v[1] = {1.0};
      ex.max_in_place(v);
      if (ex.rank() == failing) throw InputError("intruder.speeds", "[-1]", "each > 0");
      for (int round = 0; round < 3; ++round) ex.max_in_place(v);  // the others wait here for it
    });
    FAIL() << "no error came back";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "intruder.speeds");
  }
}

INSTANTIATE_TEST_SUITE_P(Ranks, VirtualRanks, ::testing::Values(1, 2, 3, 4));

}  // namespace
}  // namespace intrude

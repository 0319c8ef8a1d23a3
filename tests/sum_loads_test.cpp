// The force loop's sums (engine/sum_loads.hpp): each pair's force added to its owner and taken
// from its partner, each torque -R (n x F_t) on both, in batch order, where one grain may
// appear many times; checked against the sums written out here, and the AVX-512 version
// against the portable one bit for bit.
#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "engine/sum_loads.hpp"

namespace intrude {
namespace {

struct Batch {
  std::vector<double> fx, fy, fz, tx, ty, tz, radius_i, radius_j;
  std::vector<std::uint32_t> owner, partner;
  PairLoads in() const {
    return {fx.data(), fy.data(), fz.data(), tx.data(), ty.data(), tz.data(), owner.data(), partner.data(), radius_i.data(), radius_j.data()};
  }
};

// 40 grains, so owners and partners repeat within a group of eight pairs; the arrays have the
// batch's 8 entries of slack.
Batch make_batch(std::uint32_t m, unsigned seed) {
  Batch b;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::uniform_int_distribution<std::uint32_t> grain(0, 39);
  for (std::uint32_t c = 0; c < m + 8; ++c) {
    for (auto* v : {&b.fx, &b.fy, &b.fz, &b.tx, &b.ty, &b.tz}) v->push_back(u(rng) * 1e-2);
    b.radius_i.push_back(1e-3 * (1.0 + 0.1 * u(rng)));
    b.radius_j.push_back(1e-3 * (1.0 + 0.1 * u(rng)));
    const std::uint32_t i = grain(rng);
    std::uint32_t j = grain(rng);
    if (j == i) j = (i + 1) % 40;
    b.owner.push_back(i);
    b.partner.push_back(j);
  }
  return b;
}

std::vector<GrainLoad> start_loads(unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<GrainLoad> load(40);
  for (GrainLoad& l : load) l = {u(rng), u(rng), u(rng), u(rng) * 1e-5, u(rng) * 1e-5, u(rng) * 1e-5, 0.0, 0.0};
  return load;
}

TEST(SumLoads, AddsEachPairToBothGrainsInBatchOrder) {
  for (std::uint32_t m : {0u, 1u, 7u, 8u, 9u, 61u}) {
    const Batch b = make_batch(m, 7 + m);
    std::vector<GrainLoad> expected = start_loads(3);
    for (std::uint32_t c = 0; c < m; ++c) {
      GrainLoad& a = expected[b.owner[c]];
      GrainLoad& o = expected[b.partner[c]];
      a.fx = a.fx + b.fx[c]; a.fy = a.fy + b.fy[c]; a.fz = a.fz + b.fz[c];
      a.tx = a.tx - b.radius_i[c] * b.tx[c]; a.ty = a.ty - b.radius_i[c] * b.ty[c]; a.tz = a.tz - b.radius_i[c] * b.tz[c];
      o.fx = o.fx - b.fx[c]; o.fy = o.fy - b.fy[c]; o.fz = o.fz - b.fz[c];
      o.tx = o.tx - b.radius_j[c] * b.tx[c]; o.ty = o.ty - b.radius_j[c] * b.ty[c]; o.tz = o.tz - b.radius_j[c] * b.tz[c];
    }
    for (auto how : {sum_loads_portable, sum_loads}) {
      std::vector<GrainLoad> load = start_loads(3);
      how(load.data(), b.in(), m);
      for (std::size_t g = 0; g < load.size(); ++g) {
        const GrainLoad &x = load[g], &e = expected[g];
        // Bit for bit: the same operations in the same order.
        EXPECT_TRUE(x.fx == e.fx && x.fy == e.fy && x.fz == e.fz && x.tx == e.tx && x.ty == e.ty && x.tz == e.tz)
            << "m = " << m << ", grain " << g;
        EXPECT_EQ(x.unused0, 0.0);
        EXPECT_EQ(x.unused1, 0.0);
      }
    }
  }
}

TEST(SumLoads, VectorAndPortableVersionsAgreeBitForBit) {
#ifndef INTRUDE_TRANSPOSE8_AVX512
  GTEST_SKIP() << "built without AVX-512";
#else
  for (std::uint32_t m : {5u, 64u, 77u}) {
    const Batch b = make_batch(m, 11 + m);
    std::vector<GrainLoad> a = start_loads(5), v = start_loads(5);
    sum_loads_portable(a.data(), b.in(), m);
    sum_loads_avx512(v.data(), b.in(), m);
    for (std::size_t g = 0; g < a.size(); ++g) {
      EXPECT_TRUE(a[g].fx == v[g].fx && a[g].fy == v[g].fy && a[g].fz == v[g].fz && a[g].tx == v[g].tx && a[g].ty == v[g].ty &&
                  a[g].tz == v[g].tz)
          << "m = " << m << ", grain " << g;
    }
  }
#endif
}

}  // namespace
}  // namespace intrude

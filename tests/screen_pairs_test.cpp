// The force loop's screening keeps exactly the touching list entries, in list order, with the
// minimum-image separation; the AVX-512 and portable versions give the same batch. The
// reference is a direct check of |x_i - x_j| < r_i + r_j on each entry, written here.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "engine/screen_pairs.hpp"

namespace intrude {
namespace {

struct Case {
  std::vector<PositionRadius> packed;
  std::vector<std::uint32_t> other;
  std::vector<std::uint8_t> owner_in_chunk;
  std::uint32_t chunk = 0;
  double length = 0.0;  // periodic along x and y, m
};

// Grains on a jittered lattice near contact, so that about half the entries touch.
Case make_case(std::uint32_t n_grains, std::uint32_t chunk, unsigned seed) {
  Case c;
  c.chunk = chunk;
  c.length = 0.02;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (std::uint32_t g = 0; g < n_grains; ++g) {
    c.packed.push_back({c.length * u(rng), c.length * u(rng), 0.01 * u(rng), 0.001 * (0.9 + 0.2 * u(rng))});
  }
  for (std::uint32_t owner = chunk; owner < std::min(n_grains, chunk + 200); ++owner) {
    const std::uint32_t entries = static_cast<std::uint32_t>(u(rng) * 7);
    for (std::uint32_t e = 0; e < entries; ++e) {
      std::uint32_t j = static_cast<std::uint32_t>(u(rng) * n_grains) % n_grains;
      if (j == owner) j = (j + 1) % n_grains;
      // Place the partner near contact, sometimes across the periodic seam.
      const double d = (c.packed[owner].radius + c.packed[j].radius) * (0.97 + 0.06 * u(rng));
      const double theta = 3.14159 * u(rng), phi = 6.28318 * u(rng);
      PositionRadius& pj = c.packed[j];
      pj.x = std::fmod(c.packed[owner].x + d * std::sin(theta) * std::cos(phi) + c.length, c.length);
      pj.y = std::fmod(c.packed[owner].y + d * std::sin(theta) * std::sin(phi) + c.length, c.length);
      pj.z = c.packed[owner].z + d * std::cos(theta);
      c.other.push_back(j);
      c.owner_in_chunk.push_back(static_cast<std::uint8_t>(owner - chunk));
    }
  }
  return c;
}

struct Batch {
  std::vector<std::uint32_t> owner, partner, entry;
  std::vector<double> dx, dy, dz;
  ScreenResult result;
};

template <class Screen>
Batch screen(const Case& c, std::uint32_t begin, std::uint32_t end, double deep_pair, Screen&& how) {
  Batch b;
  const std::size_t room = end - begin + kScreenSlack;
  for (auto* v : {&b.owner, &b.partner, &b.entry}) v->assign(room, 0);
  for (auto* v : {&b.dx, &b.dy, &b.dz}) v->assign(room, 0.0);
  const double l = c.length;
  b.result = how(ScreenInput{c.packed.data(), c.other.data(), c.owner_in_chunk.data(), c.chunk, begin, end,
                             MinimumImage{l, l, 0.0, 1.0 / l, 1.0 / l, 0.0}, deep_pair},
                 ScreenOutput{b.owner.data(), b.partner.data(), b.entry.data(), b.dx.data(), b.dy.data(), b.dz.data()});
  for (auto* v : {&b.owner, &b.partner, &b.entry}) v->resize(b.result.touching);
  for (auto* v : {&b.dx, &b.dy, &b.dz}) v->resize(b.result.touching);
  return b;
}

void expect_matches_direct_check(const Case& c, std::uint32_t begin, std::uint32_t end, const Batch& b) {
  std::size_t kept = 0;
  for (std::uint32_t k = begin; k < end; ++k) {
    const std::uint32_t i = c.chunk + c.owner_in_chunk[k], j = c.other[k];
    double dx = c.packed[i].x - c.packed[j].x, dy = c.packed[i].y - c.packed[j].y;
    const double dz = c.packed[i].z - c.packed[j].z;
    if (dx > c.length / 2) dx -= c.length;
    if (dx < -c.length / 2) dx += c.length;
    if (dy > c.length / 2) dy -= c.length;
    if (dy < -c.length / 2) dy += c.length;
    const double r = std::sqrt(dx * dx + dy * dy + dz * dz);
    const double sum = c.packed[i].radius + c.packed[j].radius;
    // Pairs within rounding of contact may go either way.
    if (std::abs(r - sum) < 1e-12 * sum) {
      if (kept < b.entry.size() && b.entry[kept] == k) ++kept;
      continue;
    }
    if (r >= sum) continue;
    ASSERT_LT(kept, b.entry.size()) << "entry " << k << " touches but was not kept";
    ASSERT_EQ(b.entry[kept], k) << "entry " << k << " touches but was not kept";
    EXPECT_EQ(b.owner[kept], i);
    EXPECT_EQ(b.partner[kept], j);
    EXPECT_NEAR(b.dx[kept], dx, 1e-15);
    EXPECT_NEAR(b.dy[kept], dy, 1e-15);
    EXPECT_NEAR(b.dz[kept], dz, 1e-15);
    ++kept;
  }
  EXPECT_EQ(kept, b.entry.size()) << "entries kept that do not touch";
}

TEST(ScreenPairs, KeepsExactlyTheTouchingEntriesInListOrder) {
  const Case c = make_case(600, 256, 7);
  const auto n = static_cast<std::uint32_t>(c.other.size());
  ASSERT_GT(n, 300u);
  for (auto how : {screen_pairs_portable, screen_pairs}) {
    // Ranges of every length modulo 8, so that the vector version's partial groups are covered.
    for (std::uint32_t begin : {0u, 3u, 8u}) {
      for (std::uint32_t end = begin; end <= begin + 41 && end <= n; ++end) {
        expect_matches_direct_check(c, begin, end, screen(c, begin, end, 0.0, how));
      }
    }
    const Batch all = screen(c, 0, n, 0.0, how);
    expect_matches_direct_check(c, 0, n, all);
    EXPECT_GT(all.result.touching, n / 5);
    EXPECT_LT(all.result.touching, 4 * n / 5);
  }
}

TEST(ScreenPairs, VectorAndPortableVersionsGiveTheSameBatch) {
#ifndef INTRUDE_SCREEN_AVX512
  GTEST_SKIP() << "built without AVX-512";
#else
  for (unsigned seed : {1u, 2u, 3u}) {
    const Case c = make_case(500, 0, seed);
    const auto n = static_cast<std::uint32_t>(c.other.size());
    for (std::uint32_t end : {n, n - 1, n - 5, n - 7}) {
      const Batch a = screen(c, 1, end, 0.995 * 0.995, screen_pairs_portable);
      const Batch b = screen(c, 1, end, 0.995 * 0.995, screen_pairs_avx512);
      EXPECT_EQ(a.owner, b.owner);
      EXPECT_EQ(a.partner, b.partner);
      EXPECT_EQ(a.entry, b.entry);
      EXPECT_EQ(a.dx, b.dx);
      EXPECT_EQ(a.dy, b.dy);
      EXPECT_EQ(a.dz, b.dz);
      EXPECT_EQ(a.result.too_deep, b.result.too_deep);
    }
  }
#endif
}

TEST(ScreenPairs, FlagsAPairTooDeep) {
  Case c;
  c.length = 0.02;
  c.packed = {{0.001, 0.001, 0.001, 0.001}, {0.0029, 0.001, 0.001, 0.001}, {0.001, 0.00295, 0.001, 0.001}};
  c.other = {1, 2};
  c.owner_in_chunk = {0, 0};
  // Overlaps of 5 % and 2.5 % of the diameter: with a 4 % guard only the first is too deep.
  const double guard = 0.96 * 0.96;
  for (auto how : {screen_pairs_portable, screen_pairs}) {
    EXPECT_TRUE(screen(c, 0, 2, guard, how).result.too_deep);
    EXPECT_FALSE(screen(c, 1, 2, guard, how).result.too_deep);
    EXPECT_EQ(screen(c, 0, 2, guard, how).result.touching, 2u);
  }
}

}  // namespace
}  // namespace intrude

// The batch's motion pass gives, for each pair, the relative velocity, the summed surface
// spins, the radius sum and the effective radius and mass, computed here directly from the
// two grains' records; the AVX-512 and portable versions agree bit for bit.
#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "engine/batch_motion.hpp"

namespace intrude {
namespace {

struct Columns {
  std::vector<double> dvx, dvy, dvz, sx, sy, sz, radius_i, radius_j, radius_sum, effective_radius, effective_mass;
  explicit Columns(std::size_t n) {
    for (auto* v : {&dvx, &dvy, &dvz, &sx, &sy, &sz, &radius_i, &radius_j, &radius_sum, &effective_radius, &effective_mass}) {
      v->assign(n + 8, -1.0);
    }
  }
  PairMotion out() {
    return {dvx.data(), dvy.data(), dvz.data(), sx.data(), sy.data(), sz.data(), radius_i.data(), radius_j.data(),
            radius_sum.data(), effective_radius.data(), effective_mass.data()};
  }
};

struct Grains {
  std::vector<GrainMotion> motion;
  std::vector<std::uint32_t> owner, partner;
};

Grains make_grains(unsigned seed) {
  Grains g;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int k = 0; k < 300; ++k) {
    const double r = 0.001 * (1.0 + 0.2 * u(rng));
    g.motion.push_back({u(rng), u(rng), u(rng), u(rng) * 100.0, u(rng) * 100.0, u(rng) * 100.0, r, 3000.0 * 4.19 * r * r * r});
  }
  for (int c = 0; c < 77; ++c) {
    g.owner.push_back(static_cast<std::uint32_t>(c));
    g.partner.push_back(static_cast<std::uint32_t>((c * 37 + 11) % 300));
  }
  return g;
}

TEST(BatchMotion, GivesEachPairsRelativeMotionAndEffectiveRadiusAndMass) {
  const Grains g = make_grains(3);
  for (auto how : {batch_motion_portable, batch_motion}) {
    for (std::uint32_t n : {0u, 1u, 7u, 8u, 9u, 77u}) {
      Columns c(n);
      how(g.motion.data(), g.owner.data(), g.partner.data(), n, c.out());
      for (std::uint32_t k = 0; k < n; ++k) {
        const GrainMotion& a = g.motion[g.owner[k]];
        const GrainMotion& b = g.motion[g.partner[k]];
        EXPECT_DOUBLE_EQ(c.dvx[k], a.vx - b.vx);
        EXPECT_DOUBLE_EQ(c.dvy[k], a.vy - b.vy);
        EXPECT_DOUBLE_EQ(c.dvz[k], a.vz - b.vz);
        EXPECT_DOUBLE_EQ(c.sx[k], a.wx * a.radius + b.wx * b.radius);
        EXPECT_DOUBLE_EQ(c.sy[k], a.wy * a.radius + b.wy * b.radius);
        EXPECT_DOUBLE_EQ(c.sz[k], a.wz * a.radius + b.wz * b.radius);
        EXPECT_EQ(c.radius_i[k], a.radius);
        EXPECT_EQ(c.radius_j[k], b.radius);
        EXPECT_DOUBLE_EQ(c.radius_sum[k], a.radius + b.radius);
        EXPECT_DOUBLE_EQ(c.effective_radius[k], 1.0 / (1.0 / a.radius + 1.0 / b.radius));
        EXPECT_DOUBLE_EQ(c.effective_mass[k], 1.0 / (1.0 / a.mass + 1.0 / b.mass));
      }
      if (n > 0) {
        EXPECT_EQ(c.dvx[n + 7], -1.0) << "wrote past the slack";
      }
    }
  }
}

TEST(BatchMotion, VectorAndPortableVersionsAgreeBitForBit) {
#ifndef INTRUDE_BATCH_MOTION_AVX512
  GTEST_SKIP() << "built without AVX-512";
#else
  const Grains g = make_grains(5);
  for (std::uint32_t n : {5u, 64u, 77u}) {
    Columns a(n), b(n);
    batch_motion_portable(g.motion.data(), g.owner.data(), g.partner.data(), n, a.out());
    batch_motion_avx512(g.motion.data(), g.owner.data(), g.partner.data(), n, b.out());
    for (std::uint32_t k = 0; k < n; ++k) {
      EXPECT_EQ(a.dvx[k], b.dvx[k]); EXPECT_EQ(a.dvy[k], b.dvy[k]); EXPECT_EQ(a.dvz[k], b.dvz[k]);
      EXPECT_EQ(a.sx[k], b.sx[k]); EXPECT_EQ(a.sy[k], b.sy[k]); EXPECT_EQ(a.sz[k], b.sz[k]);
      EXPECT_EQ(a.radius_i[k], b.radius_i[k]);
      EXPECT_EQ(a.radius_j[k], b.radius_j[k]);
      EXPECT_EQ(a.radius_sum[k], b.radius_sum[k]);
      EXPECT_EQ(a.effective_radius[k], b.effective_radius[k]);
      EXPECT_EQ(a.effective_mass[k], b.effective_mass[k]);
    }
  }
#endif
}

}  // namespace
}  // namespace intrude

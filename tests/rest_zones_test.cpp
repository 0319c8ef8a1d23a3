// Resting grains (engine/rest_zones.hpp, run.rest_speed). The classification keeps its
// promise (every grain within the buffer of a lively cube or of an intruder moves, grains far
// from both rest with zero velocity), across a periodic side too; grains that rest leave the
// moving ones' physics exactly as without rest when no resting grain touches them; and a run
// with rest on is the same bytes on 1 and 2 threads and after a checkpoint's restore.
#include <gtest/gtest.h>
#include <omp.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <vector>

#include "contact/hertz_history.hpp"
#include "contact/law_table.hpp"
#include "core/rng.hpp"
#include "engine/engine.hpp"
#include "engine/rest_zones.hpp"

namespace intrude {
namespace {

using Eng = Engine<HertzHistoryLaw>;

constexpr double kSide = 0.03;     // a periodic 3 cm box
constexpr double kRadius = 5e-4;
constexpr double kSpacing = 1.5e-3;  // lattice spacing: the grains do not touch

// A simple-cubic lattice of still grains filling the box (20 x 20 x 20).
Particles lattice() {
  Particles p;
  const int n = static_cast<int>(std::lround(kSide / kSpacing));
  for (int k = 0; k < n; ++k) {
    for (int j = 0; j < n; ++j) {
      for (int i = 0; i < n; ++i) p.add({{(i + 0.5) * kSpacing, (j + 0.5) * kSpacing, (k + 0.5) * kSpacing}, {}, {}, kRadius, 2500.0, 0});
    }
  }
  return p;
}

Domain periodic_box() { return {{0.0, 0.0, 0.0}, {kSide, kSide, kSide}, {true, true, true}}; }

// The periodic distance between two points of the box.
double distance(const Domain& d, const Vec3& a, const Vec3& b) { return norm(d.displacement(a, b)); }

TEST(RestZones, GrainsNearAMovingGrainMoveAndFarOnesRestWithZeroVelocity) {
  Particles p = lattice();
  const Domain domain = periodic_box();
  // The fast grain sits one spacing from the x = 0 side: its buffer reaches across it.
  const std::size_t fast = 0;
  p.set_velocity(fast, {0.5, 0.0, 0.0});
  // A slow grain far away: below the threshold, it rests and is stopped.
  const std::size_t slow = p.size() / 2 + 10;
  p.set_velocity(slow, {1e-4, 0.0, 0.0});
  // A grain in flight far away (touching nothing): it moves, however slowly.
  const std::size_t flying = p.size() / 2 + 20;
  p.set_velocity(flying, {0.0, 0.0, -1e-4});
  std::vector<std::uint8_t> touching(p.size(), 1);
  touching[flying] = 0;
  const RestSettings rest{0.01, 3e-3};
  RestCubes cubes;
  std::vector<std::uint8_t> resting;
  // One fast grain among the ~7 of its cube gives a mean |v|^2 far above the threshold's.
  const std::size_t count = classify_resting(p, {}, domain, rest, touching, cubes, resting);
  const Vec3 at = p.position(fast);
  std::size_t near = 0, across = 0, far_resting = 0, far = 0;
  const double cube = kSide / std::floor(kSide / rest.buffer_m);
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double r = distance(domain, p.position(i), at);
    if (r < rest.buffer_m) {
      ++near;
      EXPECT_EQ(resting[i], 0) << "grain " << i << " at " << r << " m from the moving grain rests";
      if (p.x[i] > 0.5 * kSide) ++across;
    }
    // Beyond two cubes' diagonals no neighbouring cube of a lively one can hold the grain.
    if (r > 2.0 * std::sqrt(3.0) * cube) {
      ++far;
      far_resting += resting[i];
      if (resting[i]) {
        EXPECT_EQ(norm2(p.velocity(i)), 0.0);
      }
    }
  }
  EXPECT_GT(near, 20u);
  EXPECT_GT(across, 5u) << "the buffer must reach across the periodic side";
  EXPECT_EQ(far_resting + 1, far) << "every far grain but the one in flight rests";
  EXPECT_EQ(resting[flying], 0);
  EXPECT_EQ(p.velocity(flying).z, -1e-4);
  EXPECT_EQ(resting[slow], 1);
  EXPECT_EQ(norm2(p.velocity(slow)), 0.0);
  EXPECT_EQ(norm2(p.velocity(fast)), 0.25);
  std::size_t total = 0;
  for (std::uint8_t r : resting) total += r;
  EXPECT_EQ(count, total);
}

TEST(RestZones, GrainsNearAnIntruderMoveEvenWhenAllAreStill) {
  Particles p = lattice();
  const Domain domain = periodic_box();
  const Vec3 tip{0.5 * kSide, 0.5 * kSide, 0.6 * kSide};
  std::vector<Body> bodies{Body::plane({0.0, 0.0, 0.0}, {0.0, 0.0, 1.0}), Body::rod(tip, {0.0, 0.0, 1.0}, 3e-3)};
  const RestSettings rest{0.01, 3e-3};
  RestCubes cubes;
  std::vector<std::uint8_t> resting;
  classify_resting(p, bodies, domain, rest, std::vector<std::uint8_t>(p.size(), 1), cubes, resting);
  std::size_t near = 0, resting_total = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    resting_total += resting[i];
    const double d = bodies[1].closest(p.position(i)).distance;
    if (d < rest.buffer_m) {
      ++near;
      EXPECT_EQ(resting[i], 0) << "grain " << i << " " << d << " m from the rod rests";
    }
  }
  EXPECT_GT(near, 50u);
  // The floor is a wall, not an intruder: the bottom layers far from the rod rest.
  EXPECT_GT(resting_total, p.size() / 2);
}

// Two grains colliding head-on in the middle of a still lattice, without gravity: no lattice
// grain is near enough to touch them, so with rest on they collide exactly as with it off,
// while the lattice far from them rests. The lattice's grains touch (1 nm overlaps, whose
// forces are below 1e-6 N), so they may rest.
TEST(RestZones, ACollisionAwayFromRestingGrainsIsTheSameBytesAsWithoutRest) {
  auto build = [](bool rest_on) {
    Particles p;
    const int n = 30;
    const double spacing = kSide / n;  // 1 mm: grains of 0.5 mm + 0.5 nm
    for (int k = 0; k < n; ++k) {
      for (int j = 0; j < n; ++j) {
        for (int i = 0; i < n; ++i) {
          const Vec3 c{(i + 0.5) * spacing, (j + 0.5) * spacing, (k + 0.5) * spacing};
          if (distance(periodic_box(), c, {0.5 * kSide, 0.5 * kSide, 0.5 * kSide}) < 4e-3) continue;  // room for the pair
          p.add({c, {}, {}, kRadius + 0.5e-9, 2500.0, 0});
        }
      }
    }
    p.add({{0.5 * kSide - 0.6e-3, 0.5 * kSide, 0.5 * kSide}, {0.3, 0.0, 0.0}, {}, kRadius, 2500.0, 0});
    p.add({{0.5 * kSide + 0.6e-3, 0.5 * kSide, 0.5 * kSide}, {-0.3, 0.0, 0.0}, {}, kRadius, 2500.0, 0});
    const HertzHistoryLaw law{1e9, 2.0 / 7.0 * 1e9, 3e8, 1.5e8, 0.3, false};
    EngineSettings s;
    s.timestep_s = 1e-7;
    s.gravity = {};
    s.skin_m = 2e-4;
    if (rest_on) s.rest = {0.01, 1.5e-3};
    return Eng(std::move(p), periodic_box(), {}, LawTable<HertzHistoryLaw>::uniform(law, 1), s);
  };
  Eng off = build(false), on = build(true);
  off.run(6000);  // they meet after 3,300 steps and part within 200
  on.run(6000);
  const Particles& a = off.particles();
  const Particles& b = on.particles();
  const GrainId first = static_cast<GrainId>(a.size() - 2);
  for (GrainId g : {first, first + 1}) {
    const std::size_t i = a.index_of(g), j = b.index_of(g);
    EXPECT_EQ(std::bit_cast<std::uint64_t>(a.motion[i].vx), std::bit_cast<std::uint64_t>(b.motion[j].vx)) << "grain " << g;
    EXPECT_EQ(std::bit_cast<std::uint64_t>(a.x[i]), std::bit_cast<std::uint64_t>(b.x[j])) << "grain " << g;
    // They did collide and part: the velocities turned round (the law's damping keeps them below 0.3).
    EXPECT_LT(a.motion[i].vx * (g == first ? 1.0 : -1.0), -0.05);
  }
  EXPECT_GT(on.resting_grains(), b.size() * 9 / 10);
  EXPECT_EQ(off.resting_grains(), 0u);
}

// A bed in motion, with a threshold that rests part of it: a touching lattice at rest (1 nm
// overlaps, no gravity) with a corner of smaller grains thrown at it at 0.5 m/s rms, which
// set the lattice beside them moving. 14^3 grains (above the force loop's threshold for
// threads), 2 mm apart in a periodic 28 mm box.
constexpr int kMovingSide = 14;
constexpr double kMovingSpacing = 2e-3;

Particles moving_bed(std::uint64_t seed) {
  Rng rng(seed);
  Particles p;
  for (int k = 0; k < kMovingSide; ++k) {
    for (int j = 0; j < kMovingSide; ++j) {
      for (int i = 0; i < kMovingSide; ++i) {
        const Vec3 c{(i + 0.5) * kMovingSpacing, (j + 0.5) * kMovingSpacing, (k + 0.5) * kMovingSpacing};
        const bool thrown = i < 4 && j < 4 && k < 4;
        const Vec3 v = thrown ? Vec3{0.5 * rng.normal(), 0.5 * rng.normal(), 0.5 * rng.normal()} : Vec3{};
        p.add({c, v, {}, thrown ? 0.8e-3 : 1e-3 + 0.5e-9, 2500.0, 0});
      }
    }
  }
  return p;
}

Eng moving_engine(Particles p, int threads) {
  const HertzHistoryLaw law{1e9, 2.0 / 7.0 * 1e9, 3e8, 1.5e8, 0.3, false};
  EngineSettings s;
  s.timestep_s = 1e-6;
  s.gravity = {};
  s.skin_m = 4e-4;
  s.threads = threads;
  s.rest = {0.05, 3e-3};
  const double side = kMovingSide * kMovingSpacing;
  const Domain d{{0.0, 0.0, 0.0}, {side, side, side}, {true, true, true}};
  return Eng(std::move(p), d, {}, LawTable<HertzHistoryLaw>::uniform(law, 1), s);
}

std::vector<std::uint64_t> bits_by_id(const Particles& p) {
  std::vector<std::uint64_t> out(p.size() * 9);
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double v[9] = {p.x[i], p.y[i], p.z[i], p.motion[i].vx, p.motion[i].vy, p.motion[i].vz,
                         p.motion[i].wx, p.motion[i].wy, p.motion[i].wz};
    for (int k = 0; k < 9; ++k) out[p.id[i] * 9 + static_cast<std::size_t>(k)] = std::bit_cast<std::uint64_t>(v[k]);
  }
  return out;
}

TEST(RestZones, TheSameBytesOnOneAndTwoThreads) {
  Eng one = moving_engine(moving_bed(3), 1), two = moving_engine(moving_bed(3), 2);
  one.run(800);
  two.run(800);
  EXPECT_GT(one.resting_grains(), 0u);
  EXPECT_LT(one.resting_grains(), one.particles().size());
  EXPECT_EQ(one.resting_grains(), two.resting_grains());
  EXPECT_TRUE(bits_by_id(one.particles()) == bits_by_id(two.particles()));
}

TEST(RestZones, ARestoredRunContinuesBitForBit) {
  Eng original = moving_engine(moving_bed(4), 2);
  original.run(400);
  const Particles saved_grains = original.particles();
  const auto saved = original.saved_contacts();
  const std::uint64_t step = original.step_count();
  original.renew_lists();  // what every protocol loop does at a checkpoint boundary
  original.run(400);
  Eng restored = moving_engine(saved_grains, 2);
  restored.restore(saved, step);
  restored.run(400);
  EXPECT_GT(original.resting_grains(), 0u);
  EXPECT_TRUE(bits_by_id(original.particles()) == bits_by_id(restored.particles()));
}

}  // namespace
}  // namespace intrude

// Neighbour lists and contact memory (neighbor/neighbor_lists.hpp, neighbor/contact_memory.hpp):
//  - the half list holds every pair closer than r_i + r_j + skin exactly once and nothing else,
//    checked against an O(N^2) minimum-image search, for the serial and the parallel build (which
//    also give identical lists); ownership follows the documented slab rule;
//    body lists hold exactly the bodies within r_i + skin;
//  - contact histories survive a rebuild that re-sorts the grains, oriented from the new owner;
//  - the engine rebuilds exactly when a grain (or a body) has moved more than half the skin, and
//    a static tangential spring is carried across those rebuilds.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <numeric>
#include <utility>
#include <vector>

#include "contact/hertz_history.hpp"
#include "contact/hertz_mindlin.hpp"
#include "contact/law_table.hpp"
#include "core/rng.hpp"
#include "engine/engine.hpp"
#include "neighbor/contact_memory.hpp"
#include "engine/body_lists.hpp"
#include "neighbor/neighbor_lists.hpp"

namespace intrude {
namespace {

constexpr double skin = 4e-4;

using PairKey = std::pair<GrainId, GrainId>;  // (lower id, higher id)

PairKey key(GrainId a, GrainId b) { return a < b ? PairKey{a, b} : PairKey{b, a}; }

// Grains with radii uniform in [0.5, 1.5] mm (ratio 3) at uniform random positions in
// [lo - margin, hi + margin] (outside the box: wrapped along periodic axes, clamped into the
// edge cells along the others). Overlaps are allowed: the lists do not care.
Particles random_grains(std::size_t n, const Domain& d, double margin, std::uint64_t seed) {
  Rng rng(seed);
  Particles p;
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 x{rng.uniform(d.lo.x - margin, d.hi.x + margin), rng.uniform(d.lo.y - margin, d.hi.y + margin),
                 rng.uniform(d.lo.z - margin, d.hi.z + margin)};
    p.add({x, {}, {}, rng.uniform(0.5e-3, 1.5e-3), 2500.0, 0});
  }
  return p;
}

double max_radius(const Particles& p) { return *std::max_element(p.radius.begin(), p.radius.end()); }

int slab_of(const NeighborLists& l, std::uint32_t i) {
  const auto it = std::upper_bound(l.slab_begin.begin(), l.slab_begin.end(), i);
  return static_cast<int>(it - l.slab_begin.begin()) - 1;
}

// `lists` is what the build starts from: by default none, as for a first build.
void check_lists(Particles p, const Domain& domain, const std::vector<Body>& bodies, const char* label,
                 int threads = 1, NeighborLists lists = {}) {
  SCOPED_TRACE(label);
  SCOPED_TRACE(threads);
  const Particles before = p;
  const std::vector<std::uint32_t> order =
      rebuild_neighbor_lists(p, domain, {skin, max_radius(p), threads}, lists);
  rebuild_body_lists(p, bodies, skin, lists);
  const std::size_t n = p.size();

  // The returned order is a permutation and describes the re-sort; periodic axes are wrapped.
  ASSERT_EQ(order.size(), n);
  {
    std::vector<std::uint32_t> sorted = order;
    std::sort(sorted.begin(), sorted.end());
    for (std::uint32_t k = 0; k < n; ++k) ASSERT_EQ(sorted[k], k);
  }
  const Vec3 len = domain.length();
  for (std::size_t k = 0; k < n; ++k) {
    ASSERT_EQ(p.id[k], before.id[order[k]]);
    ASSERT_EQ(p.radius[k], before.radius[order[k]]);
    const double lo[3] = {domain.lo.x, domain.lo.y, domain.lo.z}, hi[3] = {domain.hi.x, domain.hi.y, domain.hi.z};
    const double now[3] = {p.x[k], p.y[k], p.z[k]};
    const Vec3 old = before.position(order[k]);
    const double was[3] = {old.x, old.y, old.z};
    const double l[3] = {len.x, len.y, len.z};
    for (int a = 0; a < 3; ++a) {
      if (domain.periodic[a]) {
        EXPECT_GE(now[a], lo[a]);
        EXPECT_LT(now[a], hi[a]);
        // Same point modulo the period.
        const double shift = (was[a] - now[a]) / l[a];
        EXPECT_NEAR(shift, std::round(shift), 1e-9);
      } else {
        EXPECT_EQ(now[a], was[a]);
      }
    }
  }

  // Brute force: every pair within reach, by id.
  std::map<PairKey, int> expected;
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i + 1; j < n; ++j) {
      const double reach = p.radius[i] + p.radius[j] + skin;
      if (norm2(domain.displacement(p.position(i), p.position(j))) < reach * reach) expected[key(p.id[i], p.id[j])] = 0;
    }
  }
  ASSERT_GT(expected.size(), n) << "test set-up: too few neighbour pairs to be meaningful";

  // Slab ranges partition the grains.
  ASSERT_EQ(lists.slab_begin.size(), static_cast<std::size_t>(lists.n_slabs) + 1);
  EXPECT_EQ(lists.slab_begin.front(), 0u);
  EXPECT_EQ(lists.slab_begin.back(), n);
  EXPECT_TRUE(std::is_sorted(lists.slab_begin.begin(), lists.slab_begin.end()));

  ASSERT_EQ(lists.pair_offsets.size(), n + 1);
  std::size_t extra = 0;
  for (std::uint32_t i = 0; i < n; ++i) {
    const int si = slab_of(lists, i);
    for (std::uint32_t k = lists.pair_offsets[i]; k < lists.pair_offsets[i + 1]; ++k) {
      const std::uint32_t j = lists.pair_other[k];
      ASSERT_LT(j, n);
      ASSERT_NE(j, i);
      auto it = expected.find(key(p.id[i], p.id[j]));
      if (it == expected.end()) {
        ++extra;
        ADD_FAILURE() << "listed pair beyond reach: ids " << p.id[i] << ", " << p.id[j];
      } else {
        ++it->second;
      }
      // Ownership (neighbor_lists.hpp): same slab -> lower index owns; otherwise the partner is
      // in the next slab (cyclically across a periodic x seam).
      const int sj = slab_of(lists, j);
      if (si == sj) {
        EXPECT_LT(i, j) << "same-slab pair owned by the higher index";
      } else {
        const int next = domain.periodic[0] ? (si + 1) % lists.n_slabs : si + 1;
        EXPECT_EQ(sj, next) << "pair between slabs " << si << " and " << sj << " owned by " << si;
      }
    }
  }
  std::size_t missing = 0, duplicated = 0;
  for (const auto& [k, count] : expected) {
    if (count == 0) ++missing;
    if (count > 1) ++duplicated;
  }
  EXPECT_EQ(missing, 0u) << "pairs within r_i + r_j + skin absent from the half list (of " << expected.size() << ")";
  EXPECT_EQ(duplicated, 0u) << "pairs listed more than once";
  EXPECT_EQ(extra, 0u);

  // Body lists: exactly the bodies whose surface is closer than r + 1.5 skin (neighbor_lists.hpp).
  ASSERT_EQ(lists.body_offsets.size(), n + 1);
  for (std::uint32_t i = 0; i < n; ++i) {
    std::vector<std::uint16_t> listed(lists.body_index.begin() + lists.body_offsets[i],
                                      lists.body_index.begin() + lists.body_offsets[i + 1]);
    std::sort(listed.begin(), listed.end());
    std::vector<std::uint16_t> want;
    for (std::size_t b = 0; b < bodies.size(); ++b) {
      if (bodies[b].closest(p.position(i)).distance < p.radius[i] + 1.5 * skin) {
        want.push_back(static_cast<std::uint16_t>(b));
      }
    }
    EXPECT_EQ(listed, want) << "grain id " << p.id[i];
  }
}

TEST(NeighborLists, HalfListPeriodicXY) {
  const Domain d{{0.0, 0.0, 0.0}, {20e-3, 16e-3, 12e-3}, {true, true, false}};
  const std::vector<Body> bodies{Body::plane({0.0, 0.0, 0.0}, {0.0, 0.0, 1.0}),
                                 Body::plane({0.0, 0.0, 12e-3}, {0.0, 0.3, -1.0})};
  // The pair lists are built slab by slab on the threads (4 slabs here): the brute-force check
  // holds for the parallel build as well.
  for (int threads : {1, 2}) {
    check_lists(random_grains(700, d, 3e-3, 1), d, bodies, "periodic x, y; non-periodic z with grains outside", threads);
  }
}

TEST(NeighborLists, BuildIntoTheLastListsShares) {
  // A build writes each slab's entries into a share of the pair list sized from the last
  // build's entries per grain; a slab beyond its share keeps the rest aside. Last lists of 100
  // entries per grain give shares that hold every slab; last lists with none give every slab a
  // share of a few entries, which it outgrows. Both must give the brute-force lists.
  const Domain d{{0.0, 0.0, 0.0}, {20e-3, 16e-3, 12e-3}, {true, true, false}};
  const Particles grains = random_grains(700, d, 3e-3, 5);
  for (std::size_t last_per_grain : {std::size_t{100}, std::size_t{0}}) {
    SCOPED_TRACE(last_per_grain);
    for (int threads : {1, 2}) {
      NeighborLists last;
      last.pair_offsets.assign(grains.size() + 1, 0);
      last.pair_other.assign(grains.size() * last_per_grain, 7u);
      check_lists(grains, d, {}, "rebuild into the last lists", threads, last);
    }
  }
}

TEST(NeighborLists, ParallelBuildGivesTheSameLists) {
  const Domain d{{0.0, 0.0, 0.0}, {20e-3, 16e-3, 12e-3}, {true, true, false}};
  Particles serial = random_grains(700, d, 3e-3, 4);
  Particles parallel = serial;
  NeighborLists a, b;
  rebuild_neighbor_lists(serial, d, {skin, max_radius(serial), 1}, a);
  rebuild_body_lists(serial, {}, skin, a);
  rebuild_neighbor_lists(parallel, d, {skin, max_radius(parallel), 2}, b);
  rebuild_body_lists(parallel, {}, skin, b);
  ASSERT_GE(a.n_slabs, 4);
  EXPECT_EQ(serial.id, parallel.id);
  EXPECT_EQ(a.pair_offsets, b.pair_offsets);
  EXPECT_EQ(a.pair_other, b.pair_other);
}

TEST(NeighborLists, HalfListNonPeriodic) {
  const Domain d{{-5e-3, -5e-3, 0.0}, {15e-3, 10e-3, 12e-3}, {false, false, false}};
  const std::vector<Body> bodies{Body::plane({0.0, 0.0, 0.0}, {0.0, 0.0, 1.0}),
                                 Body::cylinder_inside({5e-3, 2.5e-3, 0.0}, {0.0, 0.0, 1.0}, 7e-3)};
  for (int threads : {1, 2}) check_lists(random_grains(700, d, 3e-3, 2), d, bodies, "non-periodic, grains outside the extent", threads);
}

TEST(NeighborLists, HalfListSmallPeriodicBoxes) {
  // Cutoff 2 * 1.5 mm + skin = 3.4 mm. A side of 7.5 mm gives 2 cells (the stencil's -1 and +1
  // neighbours coincide), 11 mm gives 3 cells; 14 mm gives 4 cells and 4 slabs along x.
  for (double side : {7.5e-3, 11e-3, 14e-3}) {
    const Domain d{{0.0, 0.0, 0.0}, {side, side, side}, {true, true, true}};
    Particles p = random_grains(static_cast<std::size_t>(150 * side / 7.5e-3), d, 1e-3, 3);
    // Make sure the largest radius (which sets the cutoff) is 1.5 mm.
    p.radius[0] = 1.5e-3;
    check_lists(p, d, {}, side < 8e-3 ? "2 cells" : side < 12e-3 ? "3 cells" : "4 cells");
  }
}

// ---- contact memory across a re-sort ---------------------------------------------------------

// The history of the pair (lo, hi), seen from lo; from hi it is reversed().
HertzHistoryLaw::History canonical(HertzHistoryLaw::History*, GrainId lo, GrainId hi) {
  return {Vec3{lo * 1000.0 + hi, lo + 0.5, -(hi + 0.25)}};
}
HertzMindlinLaw::History canonical(HertzMindlinLaw::History*, GrainId lo, GrainId hi) {
  return {Vec3{lo * 1000.0 + hi, lo + 0.5, -(hi + 0.25)}, 1e-6 * (lo + hi + 1)};
}
HertzHistoryLaw::History body_value(HertzHistoryLaw::History*, GrainId g, std::uint16_t b) {
  return {Vec3{g * 10.0 + b + 1, -1.0 * b, 0.5}};
}
HertzMindlinLaw::History body_value(HertzMindlinLaw::History*, GrainId g, std::uint16_t b) {
  return {Vec3{g * 10.0 + b + 1, -1.0 * b, 0.5}, 1e-6 * (g + 1)};
}
bool same(const HertzHistoryLaw::History& a, const HertzHistoryLaw::History& b) { return a.spring == b.spring; }
bool same(const HertzMindlinLaw::History& a, const HertzMindlinLaw::History& b) {
  return a.elastic_force == b.elastic_force && a.contact_radius == b.contact_radius;
}
// Some pairs carry no history (inactive), to check they stay empty.
bool inactive_pair(GrainId lo, GrainId hi) { return (lo + hi) % 5 == 0; }

template <class History>
void check_memory_across_resort() {
  const Domain d{{0.0, 0.0, 0.0}, {16e-3, 16e-3, 10e-3}, {true, true, false}};
  const std::vector<Body> bodies{Body::plane({0.0, 0.0, 0.0}, {0.0, 0.0, 1.0}),
                                 Body::plane({0.0, 0.0, 10e-3}, {0.0, 0.0, -1.0})};
  Particles p = random_grains(500, d, 0.0, 11);
  const NeighborSettings ns{skin, max_radius(p)};
  NeighborLists lists;
  rebuild_neighbor_lists(p, d, ns, lists);
  rebuild_body_lists(p, bodies, ns.skin, lists);

  auto expected_pair = [](GrainId owner, GrainId other) {
    const GrainId lo = std::min(owner, other), hi = std::max(owner, other);
    if (inactive_pair(lo, hi)) return History{};
    const History h = canonical(static_cast<History*>(nullptr), lo, hi);
    return owner == lo ? h : h.reversed();
  };
  std::map<PairKey, GrainId> first_owner;
  std::vector<History> pair_history(lists.pair_other.size()), body_history(lists.body_index.size());
  std::map<std::pair<GrainId, std::uint16_t>, bool> first_bodies;
  for (std::uint32_t i = 0; i < p.size(); ++i) {
    for (std::uint32_t k = lists.pair_offsets[i]; k < lists.pair_offsets[i + 1]; ++k) {
      const GrainId a = p.id[i], b = p.id[lists.pair_other[k]];
      pair_history[k] = expected_pair(a, b);
      first_owner[key(a, b)] = a;
    }
    for (std::uint32_t k = lists.body_offsets[i]; k < lists.body_offsets[i + 1]; ++k) {
      const bool active = p.id[i] % 3 != 0;
      if (active) body_history[k] = body_value(static_cast<History*>(nullptr), p.id[i], lists.body_index[k]);
      first_bodies[{p.id[i], lists.body_index[k]}] = active;
    }
  }
  ASSERT_GT(first_owner.size(), 500u);

  ContactMemory<History> memory;
  memory.remember(p, lists, pair_history, body_history);

  // Shuffle the storage order and jitter the positions by up to skin/8 (some grains change
  // cell, some cross the periodic seam), so that the re-sort differs and owners change.
  Rng rng(99);
  std::vector<std::uint32_t> shuffle(p.size());
  std::iota(shuffle.begin(), shuffle.end(), 0u);
  for (std::size_t k = shuffle.size() - 1; k > 0; --k) {
    std::swap(shuffle[k], shuffle[static_cast<std::size_t>(rng.uniform() * static_cast<double>(k + 1))]);
  }
  p.permute(shuffle);
  for (std::size_t i = 0; i < p.size(); ++i) {
    p.x[i] += rng.uniform(-skin / 8, skin / 8);
    p.y[i] += rng.uniform(-skin / 8, skin / 8);
    p.z[i] += rng.uniform(-skin / 8, skin / 8);
  }
  rebuild_neighbor_lists(p, d, ns, lists);
  rebuild_body_lists(p, bodies, ns.skin, lists);
  std::vector<History> restored_pairs, restored_bodies;
  memory.restore(p, lists, restored_pairs, restored_bodies);
  ASSERT_EQ(restored_pairs.size(), lists.pair_other.size());
  ASSERT_EQ(restored_bodies.size(), lists.body_index.size());

  std::size_t carried = 0, flipped = 0, fresh = 0, wrong = 0;
  for (std::uint32_t i = 0; i < p.size(); ++i) {
    for (std::uint32_t k = lists.pair_offsets[i]; k < lists.pair_offsets[i + 1]; ++k) {
      const GrainId a = p.id[i], b = p.id[lists.pair_other[k]];
      const auto it = first_owner.find(key(a, b));
      const History want = it == first_owner.end() ? History{} : expected_pair(a, b);
      if (it == first_owner.end()) ++fresh;
      else if (want.active()) {
        ++carried;
        if (it->second != a) ++flipped;
      }
      if (!same(restored_pairs[k], want)) {
        ++wrong;
        if (wrong < 5) ADD_FAILURE() << "pair owner id " << a << ", other id " << b << ": history not restored "
                                     << (it != first_owner.end() && it->second != a ? "(owner flipped)" : "");
      }
    }
    for (std::uint32_t k = lists.body_offsets[i]; k < lists.body_offsets[i + 1]; ++k) {
      const auto it = first_bodies.find({p.id[i], lists.body_index[k]});
      const History want = it != first_bodies.end() && it->second
                               ? body_value(static_cast<History*>(nullptr), p.id[i], lists.body_index[k])
                               : History{};
      EXPECT_TRUE(same(restored_bodies[k], want)) << "grain id " << p.id[i] << " body " << lists.body_index[k];
    }
  }
  EXPECT_EQ(wrong, 0u);
  // The scenario must exercise both orientations and new pairs.
  EXPECT_GT(carried, 300u);
  EXPECT_GT(flipped, 50u);
  EXPECT_GT(fresh, 0u);
}

TEST(ContactMemory, HertzHistorySpringFollowsOwnerAcrossResort) {
  check_memory_across_resort<HertzHistoryLaw::History>();
}

TEST(ContactMemory, HertzMindlinHistoryFollowsOwnerAcrossResort) {
  check_memory_across_resort<HertzMindlinLaw::History>();
}

// ---- engine-level ------------------------------------------------------------------------------

TEST(EngineRebuild, RebuildsExactlyWhenAGrainMovesHalfTheSkin) {
  // One grain in free flight (no gravity, no bodies): the lists must be rebuilt in exactly the
  // steps where its displacement since the last rebuild first exceeds skin/2.
  Particles p;
  p.add({{0.0, 0.0, 0.0}, {0.6, -0.7, 0.3}, {}, 1e-3, 2500.0, 0});
  const Domain d{{-5e-3, -5e-3, -5e-3}, {5e-3, 5e-3, 5e-3}, {false, false, false}};
  EngineSettings settings;
  settings.timestep_s = 1e-6;
  settings.gravity = {};
  settings.skin_m = skin;
  const HertzHistoryLaw law{1e9, 0.0, 0.0, 0.0, 0.0, false};
  Engine<HertzHistoryLaw> engine(std::move(p), d, {}, LawTable<HertzHistoryLaw>::uniform(law, 0), settings);
  engine.compute_forces();
  ASSERT_EQ(engine.rebuild_count(), 1u);
  Vec3 at_build = engine.particles().position(0);
  std::uint64_t expected_rebuilds = 1;
  for (int s = 0; s < 3000; ++s) {
    engine.step();
    const Vec3 x = engine.particles().position(0);
    if (norm(x - at_build) > skin / 2) {
      ++expected_rebuilds;
      at_build = x;
    }
    ASSERT_EQ(engine.rebuild_count(), expected_rebuilds) << "step " << s + 1;
  }
  EXPECT_GE(expected_rebuilds, 10u);  // 3 mm travelled, a rebuild every 0.2 mm
}

TEST(EngineRebuild, RenewsTheBodyListsAloneWhenABodyMovesHalfTheSkin) {
  Particles p;
  p.add({{0.0, 0.0, 3e-3}, {}, {}, 1e-3, 2500.0, 0});
  const Domain d{{-5e-3, -5e-3, -5e-3}, {5e-3, 5e-3, 5e-3}, {false, false, false}};
  std::vector<Body> bodies{Body::plane({0.0, 0.0, -4e-3}, {0.0, 0.0, 1.0})};
  bodies[0].velocity = {0.0, 0.0, 0.5};
  EngineSettings settings;
  settings.timestep_s = 1e-6;
  settings.gravity = {};
  settings.skin_m = skin;
  const HertzHistoryLaw law{1e9, 0.0, 0.0, 0.0, 0.0, false};
  Engine<HertzHistoryLaw> engine(std::move(p), d, bodies, LawTable<HertzHistoryLaw>::uniform(law, 1), settings);
  engine.compute_forces();
  Vec3 at_build = engine.bodies()[0].origin;
  const std::uint64_t full_rebuilds = engine.rebuild_count();
  std::uint64_t expected_rebuilds = engine.body_rebuild_count();
  for (int s = 0; s < 2500; ++s) {
    engine.step();
    const Vec3 o = engine.bodies()[0].origin;
    if (norm(o - at_build) > skin / 2) {
      ++expected_rebuilds;
      at_build = o;
    }
    ASSERT_EQ(engine.body_rebuild_count(), expected_rebuilds) << "step " << s + 1;
    // The grain is at rest: its pair lists never go stale.
    ASSERT_EQ(engine.rebuild_count(), full_rebuilds) << "step " << s + 1;
  }
  EXPECT_GE(expected_rebuilds, 5u);
}

TEST(EngineRebuild, StaticTangentialSpringSurvivesRebuilds) {
  // A sphere rolling without slip on a floor under gravity tilted by 20 deg (mu = 0.5, so
  // tan 20 < 3.5 mu). The floor's static friction is F = 2/7 m g sin(theta), held entirely by the
  // spring: kt sqrt(delta R) |xi| = F with delta = (m g cos(theta) / (kn sqrt R))^(2/3). If a
  // rebuild lost the spring it would restart near zero (slip * dt), so after each rebuild the
  // spring must still match both the analytic value and its value one step earlier.
  const double r = 1e-3, rho = 3000.0, g = 9.81, kn = 1e9, theta = 20.0 * M_PI / 180.0;
  Particles p;
  p.add({{0.0, 0.0, r}, {}, {}, r, rho, 0});
  const double m = p.mass[0];
  const HertzHistoryLaw law{kn, 2.0 / 7.0 * kn, 3e8, 1.5e8, 0.5, false};
  const Domain d{{-5e-3, -5e-3, -2e-3}, {5e-3, 5e-3, 5e-3}, {false, false, false}};
  std::vector<Body> bodies{Body::plane({0.0, 0.0, 0.0}, {0.0, 0.0, 1.0})};
  EngineSettings settings;
  settings.timestep_s = 1e-6;
  settings.gravity = {g * std::sin(theta), 0.0, -g * std::cos(theta)};
  settings.skin_m = skin;
  Engine<HertzHistoryLaw> engine(std::move(p), d, bodies, LawTable<HertzHistoryLaw>::uniform(law, 1), settings);

  const double delta = std::pow(m * g * std::cos(theta) / (kn * std::sqrt(r)), 2.0 / 3.0);
  const double expected_spring = 2.0 / 7.0 * m * g * std::sin(theta) / (law.kt * std::sqrt(delta * r));

  auto floor_spring = [&]() {
    Vec3 spring;
    int found = 0;
    engine.for_each_contact([&](const auto& c) {
      if (c.other.is_body(0)) { spring = c.history.spring; ++found; }
    });
    EXPECT_EQ(found, 1);
    return spring;
  };

  Vec3 previous;
  int rebuilds_checked = 0;
  for (int s = 0; s < 30000; ++s) {
    const std::uint64_t before = engine.rebuild_count();
    engine.step();
    const Vec3 spring = floor_spring();
    // Check after the release transient has decayed (about 10 ms at gamma_n = 3e8).
    if (engine.time() > 10e-3 && engine.rebuild_count() != before) {
      ++rebuilds_checked;
      EXPECT_NEAR(norm(spring) / expected_spring, 1.0, 0.01) << "t = " << engine.time();
      EXPECT_NEAR(norm(spring - previous) / norm(previous), 0.0, 1e-3) << "t = " << engine.time();
      // The spring opposes the slope-wise pull: friction on the sphere points uphill (-x),
      // F_t = -kt sqrt(delta R) xi, so xi points downhill (+x).
      EXPECT_GT(spring.x, 0.0);
    }
    previous = spring;
  }
  EXPECT_GE(rebuilds_checked, 3) << "the scenario must rebuild several times while rolling";
}

// ---- known engine defect (disabled until fixed; see the note) --------------------------------
// Engine::mutable_particles() (engine/engine.hpp) only clears lists_valid_. The next rebuild
// then skips ContactMemory::remember/restore, so every tangential spring in the system is
// dropped, and forces_valid_ stays true, so the next step's first half kick uses forces of the
// configuration before the change. Enable these two tests once mutable_particles() remembers the
// histories and invalidates the forces.

// Rolling sphere as in StaticTangentialSpringSurvivesRebuilds; returns the engine after 15 ms.
Engine<HertzHistoryLaw> rolling_sphere() {
  const double r = 1e-3, g = 9.81, theta = 20.0 * M_PI / 180.0;
  Particles p;
  p.add({{0.0, 0.0, r}, {}, {}, r, 3000.0, 0});
  const HertzHistoryLaw law{1e9, 2.0 / 7.0 * 1e9, 3e8, 1.5e8, 0.5, false};
  const Domain d{{-5e-3, -5e-3, -2e-3}, {5e-3, 5e-3, 5e-3}, {false, false, false}};
  std::vector<Body> bodies{Body::plane({0.0, 0.0, 0.0}, {0.0, 0.0, 1.0})};
  EngineSettings settings;
  settings.timestep_s = 1e-6;
  settings.gravity = {g * std::sin(theta), 0.0, -g * std::cos(theta)};
  settings.skin_m = skin;
  Engine<HertzHistoryLaw> engine(std::move(p), d, bodies, LawTable<HertzHistoryLaw>::uniform(law, 1), settings);
  engine.run(15000);
  return engine;
}

TEST(EngineRebuild, MutableParticlesAccessKeepsContactHistory) {
  // Touching the particles without changing them must not change the trajectory: compare with
  // an identical engine left alone.
  Engine<HertzHistoryLaw> untouched = rolling_sphere();
  Engine<HertzHistoryLaw> touched = rolling_sphere();
  (void)touched.mutable_particles();
  untouched.run(1000);
  touched.run(1000);
  auto spring = [](const Engine<HertzHistoryLaw>& e) {
    Vec3 s;
    e.for_each_contact([&](const auto& c) { s = c.history.spring; });
    return s;
  };
  // Not bitwise: recomputing the forces at the same state advances the spring once more by
  // slip * dt (slip ~ 0 while rolling), a ~1e-9 relative change; a dropped spring is O(1).
  EXPECT_NEAR(norm(spring(touched) - spring(untouched)) / norm(spring(untouched)), 0.0, 1e-6);
  EXPECT_NEAR(touched.particles().motion[0].vx, untouched.particles().motion[0].vx, 1e-12);
  EXPECT_NEAR(touched.particles().motion[0].wy, untouched.particles().motion[0].wy, 1e-9);
}

TEST(EngineRebuild, MutableParticlesChangeInvalidatesForces) {
  // A sphere resting on the floor is lifted 1 mm through mutable_particles(): it is now in free
  // fall, and one velocity-Verlet step from rest gives v_z = -g dt exactly (both half kicks see
  // gravity only). Stale forces (floor reaction = m g) give -g dt / 2.
  const double r = 1e-3, g = 9.81, kn = 1e9, dt = 1e-6;
  Particles p;
  p.add({{0.0, 0.0, r}, {}, {}, r, 3000.0, 0});
  p.z[0] = r - std::pow(p.mass[0] * g / (kn * std::sqrt(r)), 2.0 / 3.0);
  const HertzHistoryLaw law{kn, 2.0 / 7.0 * kn, 3e8, 1.5e8, 0.5, false};
  const Domain d{{-5e-3, -5e-3, -2e-3}, {5e-3, 5e-3, 5e-3}, {false, false, false}};
  std::vector<Body> bodies{Body::plane({0.0, 0.0, 0.0}, {0.0, 0.0, 1.0})};
  EngineSettings settings;
  settings.timestep_s = dt;
  settings.gravity = {0.0, 0.0, -g};
  Engine<HertzHistoryLaw> engine(std::move(p), d, bodies, LawTable<HertzHistoryLaw>::uniform(law, 1), settings);
  engine.run(100);
  Particles& q = engine.mutable_particles();
  q.z[0] += 1e-3;
  q.motion[0].vz = 0.0;
  engine.step();
  EXPECT_NEAR(engine.particles().motion[0].vz / (-g * dt), 1.0, 1e-9);
}

}  // namespace
}  // namespace intrude

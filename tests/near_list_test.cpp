// The near list (neighbor/near_list.hpp), against a direct distance check written here:
//  - it holds exactly the Verlet entries whose grains are closer than r_i + r_j + gap, in the
//    Verlet list's order, on one thread and on two;
//  - a rebuild carries each surviving pair's history over and starts new pairs empty;
//  - in the engine, every touching pair of a moving bed is in the force loop: the contacts the
//    engine visits are those a search over all pairs finds, while the near list is rebuilt
//    between Verlet rebuilds.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <set>
#include <utility>
#include <vector>

#include "contact/hertz_history.hpp"
#include "contact/law_table.hpp"
#include "core/rng.hpp"
#include "engine/engine.hpp"
#include "neighbor/near_list.hpp"
#include "engine/body_lists.hpp"
#include "neighbor/neighbor_lists.hpp"

namespace intrude {
namespace {

constexpr double skin = 4e-4;
constexpr double gap = 5e-5;

// A history that says which pair it belongs to: (lower id, higher id) of the pair, 0 if empty.
struct Tag {
  std::uint64_t pair = 0;
};

std::uint64_t pair_tag(GrainId a, GrainId b) {
  return (std::uint64_t{std::min(a, b)} << 32 | std::max(a, b)) + 1;
}

// 1500 grains of radius 0.9-1.1 mm at random in a 2 x 2 x 2 cm box periodic in x and y
// (overlaps allowed: the lists do not care), sorted by the Verlet build.
struct Bed {
  Particles p;
  Domain domain{{0, 0, 0}, {0.02, 0.02, 0.02}, {true, true, false}};
  NeighborLists verlet;
};

Bed make_setup(std::uint64_t seed) {
  Bed s;
  Rng rng(seed);
  for (int i = 0; i < 1500; ++i) {
    s.p.add({{rng.uniform(0.0, 0.02), rng.uniform(0.0, 0.02), rng.uniform(0.0, 0.02)}, {}, {}, rng.uniform(0.9e-3, 1.1e-3), 2500.0, 0});
  }
  rebuild_neighbor_lists(s.p, s.domain, {skin, 1.1e-3, 1}, s.verlet);
  rebuild_body_lists(s.p, {}, skin, s.verlet);
  return s;
}

// The grains' records as the builder reads them.
struct Record {
  double x, y, z, radius;
};

// Builds with the test's records of the grains as they are now.
void build(const Bed& s, int threads, const NearList* previous, const std::vector<Tag>* previous_history, NearList& out,
           std::vector<Tag>& history) {
  std::vector<Record> records;
  for (std::size_t i = 0; i < s.p.size(); ++i) records.push_back({s.p.x[i], s.p.y[i], s.p.z[i], s.p.radius[i]});
  std::vector<std::uint8_t> scratch;
  build_near_list<Tag, Record>(records, s.domain, s.verlet, gap, threads, previous, previous_history, out, history, scratch);
}

// The Verlet entries of owner i closer than r_i + r_j + gap, in list order, by a direct check.
std::vector<std::uint32_t> expected_near(const Bed& s, std::uint32_t i) {
  std::vector<std::uint32_t> out;
  for (std::uint32_t k = s.verlet.pair_offsets[i]; k < s.verlet.pair_offsets[i + 1]; ++k) {
    const std::uint32_t j = s.verlet.pair_other[k];
    const double r = norm(s.domain.displacement(s.p.position(i), s.p.position(j)));
    if (r < s.p.radius[i] + s.p.radius[j] + gap) out.push_back(j);
  }
  return out;
}

void expect_exact(const Bed& s, const NearList& near) {
  ASSERT_EQ(near.offsets.size(), s.p.size() + 1);
  std::size_t total = 0;
  for (std::uint32_t i = 0; i < s.p.size(); ++i) {
    const std::vector<std::uint32_t> want = expected_near(s, i);
    const std::vector<std::uint32_t> got(near.other.begin() + near.offsets[i], near.other.begin() + near.offsets[i + 1]);
    ASSERT_EQ(got, want) << "owner " << i;
    total += want.size();
  }
  EXPECT_EQ(near.size(), total);
}

// Moves every grain by a random displacement of at most `step` along each axis.
void jostle(Bed& s, double step, std::uint64_t seed) {
  Rng rng(seed);
  for (std::size_t i = 0; i < s.p.size(); ++i) {
    s.p.x[i] += rng.uniform(-step, step);
    s.p.y[i] += rng.uniform(-step, step);
    s.p.z[i] += rng.uniform(-step, step);
  }
}

TEST(NearList, HoldsExactlyTheVerletEntriesWithinTheGapInListOrder) {
  Bed s = make_setup(5);
  for (int threads : {1, 2}) {
    NearList near;
    std::vector<Tag> history;
    build(s, threads, nullptr, nullptr, near, history);
    expect_exact(s, near);
    // A real selection: fewer entries than the Verlet list, and some.
    EXPECT_LT(near.size(), s.verlet.pair_other.size());
    EXPECT_GT(near.size(), s.p.size() / 4);
    for (const Tag& t : history) EXPECT_EQ(t.pair, 0u);
  }
  // Again after the grains have moved (as between near-list builds).
  jostle(s, 6e-5, 11);
  NearList one, two;
  std::vector<Tag> h1, h2;
  build(s, 1, nullptr, nullptr, one, h1);
  build(s, 2, nullptr, nullptr, two, h2);
  expect_exact(s, one);
  EXPECT_EQ(one.offsets, two.offsets);
  EXPECT_EQ(one.other, two.other);
}

TEST(NearList, RebuildCarriesEachPairsHistoryAndStartsNewPairsEmpty) {
  Bed s = make_setup(8);
  NearList first;
  std::vector<Tag> first_history;
  build(s, 1, nullptr, nullptr, first, first_history);
  // Every second entry gets its pair's tag (the others are pairs without history).
  std::set<std::uint64_t> tagged;
  std::size_t e = 0;
  for (std::uint32_t i = 0; i < s.p.size(); ++i) {
    for (std::uint32_t k = first.offsets[i]; k < first.offsets[i + 1]; ++k, ++e) {
      if (e % 2 == 0) {
        first_history[k].pair = pair_tag(s.p.id[i], s.p.id[first.other[k]]);
        tagged.insert(first_history[k].pair);
      }
    }
  }
  jostle(s, 6e-5, 21);  // some pairs leave the gap, others enter it
  for (int threads : {1, 2}) {
    NearList second;
    std::vector<Tag> second_history;
    build(s, threads, &first, &first_history, second, second_history);
    expect_exact(s, second);
    std::size_t carried = 0, entered = 0;
    std::set<std::uint64_t> first_pairs;
    for (std::uint32_t i = 0; i < s.p.size(); ++i) {
      for (std::uint32_t k = first.offsets[i]; k < first.offsets[i + 1]; ++k) first_pairs.insert(pair_tag(s.p.id[i], s.p.id[first.other[k]]));
    }
    for (std::uint32_t i = 0; i < s.p.size(); ++i) {
      for (std::uint32_t k = second.offsets[i]; k < second.offsets[i + 1]; ++k) {
        const std::uint64_t pair = pair_tag(s.p.id[i], s.p.id[second.other[k]]);
        const std::uint64_t want = tagged.count(pair) ? pair : 0;
        EXPECT_EQ(second_history[k].pair, want) << "owner " << i << " partner " << second.other[k];
        carried += want != 0 ? 1 : 0;
        entered += first_pairs.count(pair) ? 0 : 1;
      }
    }
    // The jostle changed the membership both ways, and most tagged pairs stayed.
    EXPECT_GT(carried, tagged.size() / 2);
    EXPECT_GT(entered, 0u);
    EXPECT_LT(second.size() - entered, first.size());
  }
}

// 2000 grains in a periodic 2.4 x 2.4 cm box on a floor, with random velocities of 0.5 m/s rms:
// they collide and the near list is rebuilt many times between Verlet rebuilds.
TEST(NearList, EngineVisitsEveryTouchingPairOfAMovingBed) {
  Rng rng(3);
  Particles p;
  const double spacing = 2.4e-3;
  for (int k = 0; k < 20; ++k) {
    for (int j = 0; j < 10; ++j) {
      for (int i = 0; i < 10; ++i) {
        const Vec3 at{(i + 0.5) * spacing, (j + 0.5) * spacing, (k + 0.5) * spacing};
        p.add({at, {0.5 * rng.normal(), 0.5 * rng.normal(), 0.5 * rng.normal()}, {}, rng.uniform(0.9e-3, 1.1e-3), 2500.0, 0});
      }
    }
  }
  const Domain domain{{0, 0, 0}, {10 * spacing, 10 * spacing, 21 * spacing}, {true, true, false}};
  EngineSettings settings;
  settings.timestep_s = 1e-6;
  settings.skin_m = skin;
  const HertzHistoryLaw law{1e9, 2.0 / 7.0 * 1e9, 3e8, 1.5e8, 0.3, false};
  Engine<HertzHistoryLaw> engine(p, domain, {Body::plane({0, 0, 0}, {0, 0, 1})}, LawTable<HertzHistoryLaw>::uniform(law, 1), settings);
  std::size_t checked = 0;
  for (int chunk = 0; chunk < 20; ++chunk) {
    engine.run(50);
    const Particles& g = engine.particles();
    std::set<std::pair<GrainId, GrainId>> want, got;
    for (std::uint32_t a = 0; a < g.size(); ++a) {
      for (std::uint32_t b = a + 1; b < g.size(); ++b) {
        if (norm(domain.displacement(g.position(a), g.position(b))) < g.radius[a] + g.radius[b]) {
          want.insert({std::min(g.id[a], g.id[b]), std::max(g.id[a], g.id[b])});
        }
      }
    }
    engine.for_each_contact([&](const auto& c) {
      if (c.other.is_grain()) got.insert({std::min(g.id[c.i], g.id[c.other.index()]), std::max(g.id[c.i], g.id[c.other.index()])});
    });
    EXPECT_EQ(got, want) << "after " << engine.step_count() << " steps";
    checked += want.size();
  }
  EXPECT_GT(checked, 200u);
  // The near list was rebuilt between Verlet rebuilds, so the check covered its travel bound.
  EXPECT_GT(engine.near_rebuild_count(), 2 * engine.rebuild_count());
}

}  // namespace
}  // namespace intrude

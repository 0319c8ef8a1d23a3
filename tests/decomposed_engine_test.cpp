// The grains split over virtual ranks (Engine::decompose, issue 30): every grain moves as in the
// one-rank, one-thread run to the bit, for 1 to 4 ranks and 2 ranks of 2 threads, while grains cross from column to column and the
// lists are rebuilt several times: a stirred packing on a floor in a periodic box, with a free
// ball falling onto it, whose load and motion are the one-rank run's on every rank.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <mutex>
#include <set>
#include <string>

#include "core/error.hpp"

#include "engine/thread_exchange.hpp"
#include "stirred_packing.hpp"

namespace intrude {
namespace {

using namespace stirred_packing;

// (ranks, threads per rank, grains along x and y, layers)
class DecomposedEngine : public ::testing::TestWithParam<std::tuple<int, int, int, int>> {};

TEST_P(DecomposedEngine, EveryGrainMovesAsInTheOneRankRunToTheBit) {
  const auto [ranks, threads, nx, layers] = GetParam();
  constexpr int kChunk = 100;
  Engine<HertzHistoryLaw> reference = colliding_grains(1, nx, layers);
  reference.compute_forces();
  std::vector<std::vector<double>> expected_bodies;
  std::uint32_t most_ball_contacts = 0;
  reference.record_contacts_of(1);
  std::vector<std::vector<BodyContactRecord>> expected_contacts;
  for (int s = 0; s < kSteps; s += kChunk) {
    reference.run(kChunk);
    expected_bodies.push_back(bodies_state(reference));
    expected_contacts.emplace_back(reference.recorded_contacts().begin(), reference.recorded_contacts().end());
    most_ball_contacts = std::max(most_ball_contacts, reference.body_loads()[1].contacts);
  }
  const std::map<GrainId, GrainState> expected = own_grains(reference);
  ASSERT_GE(reference.rebuild_count(), 4u) << "the grains must rebuild the lists several times";
  ASSERT_GE(most_ball_contacts, 3u) << "the ball must land on several grains";

  std::mutex mutex;
  std::map<GrainId, GrainState> got;
  std::size_t duplicates = 0, moved_between_ranks = 0, ghosts = 0, chunks_bodies_differ = 0;
  run_virtual_ranks(ranks, [&](Exchange& exchange) {
    Engine<HertzHistoryLaw> engine = colliding_grains(threads, nx, layers);
    engine.decompose(exchange);
    engine.record_contacts_of(1);
    engine.compute_forces();
    std::set<GrainId> first;
    for (const auto& [id, s] : own_grains(engine)) first.insert(id);
    std::size_t bodies_differ = 0;
    for (int s = 0, chunk = 0; s < kSteps; s += kChunk, ++chunk) {
      engine.run(kChunk);
      bodies_differ += bodies_state(engine) != expected_bodies[static_cast<std::size_t>(chunk)] ? 1 : 0;
      const auto& want = expected_contacts[static_cast<std::size_t>(chunk)];
      const auto got_contacts = engine.recorded_contacts();
      bodies_differ += got_contacts.size() != want.size() ||
                               (!want.empty() && std::memcmp(got_contacts.data(), want.data(), want.size() * sizeof(BodyContactRecord)) != 0)
                           ? 1
                           : 0;
    }
    const std::map<GrainId, GrainState> mine = own_grains(engine);
    std::lock_guard lock(mutex);
    ghosts += engine.particles().size() - mine.size();
    if (threads > 1) {
      EXPECT_GT(engine.particles().size(), 2048u) << "too few grains on rank " << exchange.rank() << " for its threads to run";
    }
    chunks_bodies_differ += bodies_differ;
    for (const auto& [id, s] : mine) {
      duplicates += got.count(id);
      got[id] = s;
      moved_between_ranks += first.count(id) == 0 ? 1 : 0;
    }
  });
  EXPECT_EQ(duplicates, 0u);
  ASSERT_EQ(got.size(), expected.size());
  std::size_t differ = 0;
  for (const auto& [id, s] : expected) differ += same_bits(s, got.at(id)) ? 0 : 1;
  EXPECT_EQ(differ, 0u) << "of " << expected.size() << " grains on " << ranks << " ranks of " << threads << " threads";
  // compared as doubles: the same values, and none is a NaN or a signed zero that could hide
  EXPECT_EQ(chunks_bodies_differ, 0u) << "chunks (of " << kSteps / kChunk << " on each rank) where the ball, a body load or the ball's recorded contacts differ";
  if (ranks > 1) {
    EXPECT_GT(moved_between_ranks, 0u) << "no grain changed rank: the test would not see migration";
    EXPECT_GT(ghosts, 0u) << "no rank held a ghost";
  } else {
    EXPECT_EQ(ghosts, 0u);
  }
}

INSTANTIATE_TEST_SUITE_P(Ranks, DecomposedEngine,
                         ::testing::Values(std::tuple(1, 1, 10, 6), std::tuple(2, 1, 10, 6), std::tuple(3, 1, 10, 6),
                                           std::tuple(4, 1, 10, 6)));
// 4,800 grains: 2,400 and their ghosts a rank, so that each rank's team has 2 threads.
INSTANTIATE_TEST_SUITE_P(RanksOfTwoThreads, DecomposedEngine,
                         ::testing::Values(std::tuple(1, 2, 20, 12), std::tuple(2, 2, 20, 12)));

}  // namespace
}  // namespace intrude

namespace intrude {
namespace {

using namespace stirred_packing;

bool same_particles(const Particles& a, const Particles& b) {
  auto same = [](const auto& u, const auto& v) {
    return u.size() == v.size() && (u.empty() || std::memcmp(u.data(), v.data(), u.size() * sizeof(u[0])) == 0);
  };
  return same(a.x, b.x) && same(a.y, b.y) && same(a.z, b.z) && same(a.motion, b.motion) && same(a.load, b.load) &&
         same(a.radius, b.radius) && same(a.mass, b.mass) && same(a.inv_mass, b.inv_mass) && same(a.inv_inertia, b.inv_inertia) &&
         same(a.id, b.id) && same(a.material, b.material) && a.next_id() == b.next_id();
}

template <class History>
bool same_contacts(const SavedContacts<History>& a, const SavedContacts<History>& b) {
  auto same = [](const auto& u, const auto& v) {
    return u.size() == v.size() && (u.empty() || std::memcmp(u.data(), v.data(), u.size() * sizeof(u[0])) == 0);
  };
  return same(a.pair_low, b.pair_low) && same(a.pair_high, b.pair_high) && same(a.pair_history, b.pair_history) &&
         same(a.body_grain, b.body_grain) && same(a.body_index, b.body_index) && same(a.body_history, b.body_history);
}

// A checkpoint as the protocol takes one: the lists renewed at the boundary, then the grains,
// their contacts and the bodies saved; an uninterrupted run renews them there too.
TEST(DecomposedCheckpoint, ThreeRanksSaveTheOneRankCheckpointWhichTwoAndFourRanksResumeToTheSameBits) {
  constexpr int kHalf = 1000, nx = 10, layers = 6;
  Engine<HertzHistoryLaw> reference = colliding_grains(1, nx, layers);
  reference.compute_forces();
  reference.run(kHalf);
  reference.renew_lists();
  const Particles saved_grains = reference.particles();
  const SavedContacts<HertzHistoryLaw::History> saved_contacts = reference.saved_contacts();
  const std::vector<Body> saved_bodies(reference.bodies().begin(), reference.bodies().end());
  ASSERT_GT(saved_contacts.pair_low.size(), 1000u);
  ASSERT_GE(saved_contacts.body_grain.size(), 3u);
  reference.run(kHalf);
  const std::map<GrainId, GrainState> expected = own_grains(reference);
  const std::vector<double> expected_bodies = bodies_state(reference);

  Engine<HertzHistoryLaw>::WholeBed bed;
  run_virtual_ranks(3, [&](Exchange& exchange) {
    Engine<HertzHistoryLaw> engine = colliding_grains(1, nx, layers);
    engine.decompose(exchange);
    engine.compute_forces();
    engine.run(kHalf);
    engine.renew_lists();
    Engine<HertzHistoryLaw>::WholeBed mine = engine.whole_bed(0);
    if (exchange.rank() == 0) bed = std::move(mine);
  });
  EXPECT_TRUE(same_particles(bed.particles, saved_grains)) << "the grains of 3 ranks, gathered, are not the one-rank run's";
  EXPECT_TRUE(same_contacts(bed.contacts, saved_contacts)) << "the contacts of 3 ranks, gathered, are not the one-rank run's";

  for (int ranks : {2, 4}) {
    std::mutex mutex;
    std::map<GrainId, GrainState> got;
    std::size_t bodies_differ = 0;
    run_virtual_ranks(ranks, [&](Exchange& exchange) {
      Engine<HertzHistoryLaw> engine = packing_engine(bed.particles, saved_bodies, 1, nx);
      engine.decompose(exchange);
      engine.restore(bed.contacts, kHalf);
      engine.run(kHalf);
      const std::map<GrainId, GrainState> mine = own_grains(engine);
      std::lock_guard lock(mutex);
      got.insert(mine.begin(), mine.end());
      bodies_differ += bodies_state(engine) != expected_bodies ? 1 : 0;
    });
    ASSERT_EQ(got.size(), expected.size());
    std::size_t differ = 0;
    for (const auto& [id, s] : expected) differ += same_bits(s, got.at(id)) ? 0 : 1;
    EXPECT_EQ(differ, 0u) << "grains resumed on " << ranks << " ranks";
    EXPECT_EQ(bodies_differ, 0u) << "ranks whose ball or body loads differ, resumed on " << ranks;
  }
}

}  // namespace
}  // namespace intrude

namespace intrude {
namespace {

using namespace stirred_packing;

// A grain whose velocity turns non-finite stops every rank with the one-rank run's message.
TEST(DecomposedErrors, ANonFiniteGrainStopsEveryRankWithTheOneRankMessage) {
  auto poisoned = [](int threads) {
    Engine<HertzHistoryLaw> e = colliding_grains(threads, 10, 6);
    Particles& p = e.mutable_particles();
    p.motion[p.index_of(417)].vy = std::nan("");
    return e;
  };
  std::string expected;
  try {
    Engine<HertzHistoryLaw> reference = poisoned(1);
    reference.compute_forces();
    reference.run(10);
  } catch (const RunError& e) {
    expected = e.what();
  }
  // (the NaN reaches 417's partners through the first force evaluation: the lowest id is named)
  ASSERT_NE(expected.find("has a non-finite position or velocity"), std::string::npos) << expected;
  for (int ranks : {2, 3}) {
    std::vector<std::string> messages(static_cast<std::size_t>(ranks));
    try {
      run_virtual_ranks(ranks, [&](Exchange& exchange) {
        Engine<HertzHistoryLaw> engine = poisoned(1);
        engine.decompose(exchange);
        try {
          engine.compute_forces();
          engine.run(10);
        } catch (const RunError& e) {
          messages[static_cast<std::size_t>(exchange.rank())] = e.what();
          throw;
        }
      });
      FAIL() << "no error on " << ranks << " ranks";
    } catch (const RunError& e) {
      EXPECT_EQ(std::string(e.what()), expected) << ranks << " ranks";
    }
    for (const std::string& m : messages) EXPECT_EQ(m, expected) << "a rank's own message, " << ranks << " ranks";
  }
}

}  // namespace
}  // namespace intrude

namespace intrude {
namespace {

using namespace stirred_packing;

// Keeps the grains a probe sees, every time it samples.
class GrainCopies final : public Probe {
 public:
  ProbeReads reads() const override { return ProbeReads::grains; }
  void sample(const StateView& state) override { copies.push_back(state.particles()); }
  std::vector<Particles> copies;
};

// A probe that reads the grains sees the one-rank run's grains, in its order, on every rank.
TEST(DecomposedProbes, AProbeOfTheGrainsSeesTheOneRankBedOnEveryRank) {
  constexpr int kSteps = 600;
  GrainCopies expected;
  Engine<HertzHistoryLaw> reference = colliding_grains(1, 10, 6);
  reference.compute_forces();
  const ProbeSchedule every_200{&expected, 200};
  reference.run(kSteps, std::span(&every_200, 1));
  ASSERT_EQ(expected.copies.size(), 3u);
  for (int ranks : {2, 3}) {
    std::vector<std::size_t> differ(static_cast<std::size_t>(ranks), 99);
    run_virtual_ranks(ranks, [&](Exchange& exchange) {
      Engine<HertzHistoryLaw> engine = colliding_grains(1, 10, 6);
      engine.decompose(exchange);
      engine.compute_forces();
      GrainCopies got;
      const ProbeSchedule schedule{&got, 200};
      engine.run(kSteps, std::span(&schedule, 1));
      std::size_t n = got.copies.size() == expected.copies.size() ? 0 : 1;
      for (std::size_t k = 0; k < std::min(got.copies.size(), expected.copies.size()); ++k) {
        const Particles& a = got.copies[k];
        const Particles& b = expected.copies[k];
        const bool same = a.id == b.id && a.x.size() == b.x.size() && std::memcmp(a.x.data(), b.x.data(), a.x.size() * sizeof(double)) == 0 &&
                          std::memcmp(a.y.data(), b.y.data(), a.y.size() * sizeof(double)) == 0 &&
                          std::memcmp(a.z.data(), b.z.data(), a.z.size() * sizeof(double)) == 0 &&
                          std::memcmp(a.motion.data(), b.motion.data(), a.motion.size() * sizeof(GrainMotion)) == 0 &&
                          std::memcmp(a.load.data(), b.load.data(), a.load.size() * sizeof(GrainLoad)) == 0;
        n += same ? 0 : 1;
      }
      differ[static_cast<std::size_t>(exchange.rank())] = n;
    });
    for (int r = 0; r < ranks; ++r) EXPECT_EQ(differ[static_cast<std::size_t>(r)], 0u) << "rank " << r << " of " << ranks;
  }
}

}  // namespace
}  // namespace intrude

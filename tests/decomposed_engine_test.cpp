// The grains split over virtual ranks (Engine::decompose, issue 30): every grain moves as in the
// one-rank, one-thread run to the bit, for 1 to 4 ranks and 2 ranks of 2 threads, while grains cross from column to column and the
// lists are rebuilt several times: a stirred packing on a floor in a periodic box, with a free
// ball falling onto it, whose load and motion are the one-rank run's on every rank.
#include <gtest/gtest.h>

#include <cstring>
#include <map>
#include <mutex>
#include <random>
#include <set>

#include "contact/hertz_history.hpp"
#include "engine/engine.hpp"
#include "engine/thread_exchange.hpp"

namespace intrude {
namespace {

constexpr int kSteps = 2000;

struct GrainState {
  double x, y, z;
  GrainMotion motion;
  GrainLoad load;
};

// nx x nx x layers grains; a rank runs threads of its own only above 2,048 grains.
Engine<HertzHistoryLaw> colliding_grains(int threads, int nx, int layers) {
  std::mt19937_64 rng(30);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Particles p;
  // A simple cubic packing whose neighbours overlap by about 2 um: six contacts a grain, so
  // that the order of each grain's sum shows in its bits; stirred, so that grains cross
  // between ranks and the lists are rebuilt.
  const double spacing = 1.998e-3;
  for (int k = 0; k < layers; ++k) {
    for (int j = 0; j < nx; ++j) {
      for (int i = 0; i < nx; ++i) {
        GrainInit g;
        // rows on the periodic seams and on the cuts at half the box, to within the 2 um jitter
        g.position = {i * spacing + 2e-6 * u(rng), j * spacing + 2e-6 * u(rng), 1e-3 + k * spacing};
        g.velocity = {0.3 * u(rng), 0.3 * u(rng), 0.3 * u(rng)};
        g.angular_velocity = {50.0 * u(rng), 50.0 * u(rng), 50.0 * u(rng)};
        g.radius = 1e-3 * (1.0 + 0.002 * u(rng));
        g.density = 3000.0;
        p.add(g);
      }
    }
  }
  const Domain d{{0.0, 0.0, 0.0}, {nx * spacing, nx * spacing, 0.05}, {true, true, false}};
  // A free ball falls onto the packing where the cuts meet, so that its load comes from the
  // grains of several ranks.
  const double top_m = 1e-3 + (layers - 1) * spacing + 1e-3;
  Body ball = Body::solid_sphere({(nx / 2 + 0.5) * spacing, (nx / 2 + 0.5) * spacing, top_m + 0.0032}, 0.003);
  ball.dynamics.mass_kg = 50.0 * 3000.0 * 4.0 / 3.0 * M_PI * 1e-9;
  ball.dynamics.inertia_kg_m2 = 0.4 * ball.dynamics.mass_kg * 0.003 * 0.003;
  ball.dynamics.guided = 0;
  ball.velocity = {0.05, 0.0, -1.0};
  std::vector<Body> bodies{Body::plane({0.0, 0.0, 0.0}, {0.0, 0.0, 1.0}), ball};
  EngineSettings settings;
  settings.timestep_s = 1e-6;
  settings.gravity = {0.0, 0.0, -9.81};
  settings.skin_m = 4e-4;
  settings.threads = threads;
  const HertzHistoryLaw law{1e9, 2.0 / 7.0 * 1e9, 3e8, 1.5e8, 0.3, false};
  return Engine<HertzHistoryLaw>(std::move(p), d, bodies, LawTable<HertzHistoryLaw>::uniform(law, 2), settings);
}

std::map<GrainId, GrainState> own_grains(const Engine<HertzHistoryLaw>& e) {
  std::map<GrainId, GrainState> out;
  const Particles& p = e.particles();
  for (const auto& [begin, end] : e.own_grain_ranges()) {
    for (std::size_t i = begin; i < end; ++i) out[p.id[i]] = {p.x[i], p.y[i], p.z[i], p.motion[i], p.load[i]};
  }
  return out;
}

bool same_bits(const GrainState& a, const GrainState& b) {
  const double ua[] = {a.x, a.y, a.z, a.motion.vx, a.motion.vy, a.motion.vz, a.motion.wx, a.motion.wy, a.motion.wz,
                       a.load.fx, a.load.fy, a.load.fz, a.load.tx, a.load.ty, a.load.tz};
  const double ub[] = {b.x, b.y, b.z, b.motion.vx, b.motion.vy, b.motion.vz, b.motion.wx, b.motion.wy, b.motion.wz,
                       b.load.fx, b.load.fy, b.load.fz, b.load.tx, b.load.ty, b.load.tz};
  return std::memcmp(ua, ub, sizeof ua) == 0;
}

// (ranks, threads per rank, grains along x and y, layers)
class DecomposedEngine : public ::testing::TestWithParam<std::tuple<int, int, int, int>> {};

// The free ball's state and both bodies' loads, as bits.
std::vector<double> bodies_state(const Engine<HertzHistoryLaw>& e) {
  const Body& b = e.bodies()[1];
  std::vector<double> v{b.origin.x, b.origin.y, b.origin.z, b.velocity.x, b.velocity.y, b.velocity.z,
                        b.angular_velocity.x, b.angular_velocity.y, b.angular_velocity.z};
  for (const BodyLoad& l : e.body_loads()) {
    for (double x : {l.force.x, l.force.y, l.force.z, l.torque.x, l.torque.y, l.torque.z, static_cast<double>(l.contacts)}) v.push_back(x);
  }
  return v;
}

TEST_P(DecomposedEngine, EveryGrainMovesAsInTheOneRankRunToTheBit) {
  const auto [ranks, threads, nx, layers] = GetParam();
  constexpr int kChunk = 100;
  Engine<HertzHistoryLaw> reference = colliding_grains(1, nx, layers);
  reference.compute_forces();
  std::vector<std::vector<double>> expected_bodies;
  std::uint32_t most_ball_contacts = 0;
  for (int s = 0; s < kSteps; s += kChunk) {
    reference.run(kChunk);
    expected_bodies.push_back(bodies_state(reference));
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
    engine.compute_forces();
    std::set<GrainId> first;
    for (const auto& [id, s] : own_grains(engine)) first.insert(id);
    std::size_t bodies_differ = 0;
    for (int s = 0, chunk = 0; s < kSteps; s += kChunk, ++chunk) {
      engine.run(kChunk);
      bodies_differ += bodies_state(engine) != expected_bodies[static_cast<std::size_t>(chunk)] ? 1 : 0;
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
  EXPECT_EQ(chunks_bodies_differ, 0u) << "chunks (of " << kSteps / kChunk << " on each rank) where the ball or a body load differs";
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

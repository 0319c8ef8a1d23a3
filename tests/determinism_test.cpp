// Reproducibility of the engine (the design claim in engine/engine.hpp and
// neighbor/neighbor_lists.hpp): the same run repeated gives bitwise the same state, and the
// trajectory does not depend on the thread count, because grains are re-sorted by cell and
// slabs of one colour write disjoint grains in a fixed order.
//
// 3000 polydisperse grains (+-10 %) in a box periodic in x and y with a floor, with
// random velocities so that collisions, friction history and list rebuilds (re-sorts) all
// happen within the 1000 steps compared. Grains are matched by id, since indices are re-sorted.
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
#include "neighbor/cell_grid.hpp"

namespace intrude {
namespace {

using Eng = Engine<HertzHistoryLaw>;

constexpr std::size_t n_grains = 3000;
constexpr double mean_radius = 1e-3;
constexpr double r_min = 0.9 * mean_radius, r_max = 1.1 * mean_radius;
constexpr double side_xy = 24e-3;  // >= 8 neighbour cutoffs (2 r_max + skin = 2.6 mm): 8 slabs
constexpr double skin = 4e-4;

struct Bed {
  Particles particles;
  Domain domain;
};

// A jittered simple-cubic lattice (spacing 2.4 mm > 2 r_max, jitter +-0.05 mm, so no two grains
// overlap; packing fraction ~0.3) of 10 x 10 x 30 grains above a floor at z = 0 (the bottom
// layer touching it), with Gaussian
// velocities (0.5 m/s rms per component) so that grains collide within a fraction of a ms.
Bed make_bed(std::uint64_t seed) {
  constexpr int per_side = 10, layers = 30;
  static_assert(per_side * per_side * layers == n_grains);
  constexpr double spacing = side_xy / per_side;
  static_assert(spacing - 2 * r_max > 2 * 0.05e-3 * 1.7320508075688772);
  Rng rng(seed);
  Bed b;
  b.domain = {{0.0, 0.0, 0.0}, {side_xy, side_xy, (layers + 1) * spacing}, {true, true, false}};
  for (int k = 0; k < layers; ++k) {
    for (int j = 0; j < per_side; ++j) {
      for (int i = 0; i < per_side; ++i) {
        const Vec3 jitter{rng.uniform(-0.05e-3, 0.05e-3), rng.uniform(-0.05e-3, 0.05e-3),
                          rng.uniform(-0.05e-3, 0.05e-3)};
        Vec3 centre = Vec3{(i + 0.5) * spacing, (j + 0.5) * spacing, (k + 0.5) * spacing} + jitter;
        const Vec3 v{0.5 * rng.normal(), 0.5 * rng.normal(), 0.5 * rng.normal()};
        const double r = rng.uniform(r_min, r_max);
        if (k == 0) centre.z = r;  // the bottom layer starts touching the floor
        b.particles.add({centre, v, {}, r, 2500.0, 0});
      }
    }
  }
  return b;
}

Eng make_engine(const Bed& bed, int threads) {
  const HertzHistoryLaw law{1e9, 2.0 / 7.0 * 1e9, 3e8, 1.5e8, 0.3, false};
  std::vector<Body> bodies{Body::plane({0.0, 0.0, 0.0}, {0.0, 0.0, 1.0})};
  EngineSettings settings;
  settings.timestep_s = 1e-6;
  settings.skin_m = skin;
  settings.threads = threads;
  return Eng(bed.particles, bed.domain, bodies, LawTable<HertzHistoryLaw>::uniform(law, 1), settings);
}

// The full dynamic state of one grain, bit patterns.
struct GrainState {
  std::uint64_t bits[9];
  bool operator==(const GrainState&) const = default;
};

std::vector<GrainState> state_by_id(const Particles& p) {
  std::vector<GrainState> out(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double v[9] = {p.x[i], p.y[i], p.z[i], p.motion[i].vx, p.motion[i].vy, p.motion[i].vz, p.motion[i].wx, p.motion[i].wy, p.motion[i].wz};
    GrainState& s = out.at(p.id[i]);
    for (int k = 0; k < 9; ++k) s.bits[k] = std::bit_cast<std::uint64_t>(v[k]);
  }
  return out;
}

std::size_t count_differences(const std::vector<GrainState>& a, const std::vector<GrainState>& b) {
  std::size_t n = 0;
  for (std::size_t g = 0; g < a.size(); ++g) n += a[g] == b[g] ? 0 : 1;
  return n;
}

struct Outcome {
  std::vector<GrainState> state;
  std::uint64_t rebuilds = 0;
  std::size_t contacts = 0;  // touching contacts summed over every 100th step
  std::size_t sliding_or_spinning = 0;  // grains with spin (friction acted)
  std::uint64_t floor_force_bits[3] = {0, 0, 0};
  std::uint32_t floor_contacts = 0;  // summed over every 100th step
};

Outcome run(const Bed& bed, int threads) {
  Eng engine = make_engine(bed, threads);
  Outcome o;
  for (int chunk = 0; chunk < 10; ++chunk) {
    engine.run(100);
    engine.for_each_contact([&](const auto&) { ++o.contacts; });
    o.floor_contacts += engine.body_loads()[0].contacts;
  }
  o.state = state_by_id(engine.particles());
  o.rebuilds = engine.rebuild_count();
  const BodyLoad& floor = engine.body_loads()[0];
  o.floor_force_bits[0] = std::bit_cast<std::uint64_t>(floor.force.x);
  o.floor_force_bits[1] = std::bit_cast<std::uint64_t>(floor.force.y);
  o.floor_force_bits[2] = std::bit_cast<std::uint64_t>(floor.force.z);
  const Particles& p = engine.particles();
  for (std::size_t i = 0; i < p.size(); ++i) o.sliding_or_spinning += norm2(p.angular_velocity(i)) > 0.0 ? 1 : 0;
  return o;
}

class Determinism : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { bed_ = new Bed(make_bed(77)); }
  static void TearDownTestSuite() { delete bed_; }
  static inline Bed* bed_ = nullptr;
};

TEST_F(Determinism, SetupExercisesParallelPath) {
  // > 2048 grains (the force loop's OpenMP threshold) and >= 4 slabs.
  EXPECT_GT(bed_->particles.size(), 2048u);
  const CellGrid grid(bed_->domain, 2.0 * r_max + skin);
  EXPECT_GE(grid.n_slabs(), 4);
  // Two threads are really available to a parallel region.
  int team = 0;
#pragma omp parallel num_threads(2)
  {
#pragma omp single
    team = omp_get_num_threads();
  }
  EXPECT_EQ(team, 2);
}

TEST_F(Determinism, SameRunTwiceIsBitwiseIdentical) {
  const Outcome a = run(*bed_, 1);
  const Outcome b = run(*bed_, 1);
  // The run must be non-trivial: contacts, friction and several rebuilds (re-sorts).
  EXPECT_GT(a.contacts, 500u);
  EXPECT_GT(a.sliding_or_spinning, 100u);
  EXPECT_GE(a.rebuilds, 3u);
  EXPECT_EQ(a.rebuilds, b.rebuilds);
  EXPECT_GT(a.floor_contacts, 0u);
  EXPECT_EQ(count_differences(a.state, b.state), 0u);
  for (int k = 0; k < 3; ++k) EXPECT_EQ(a.floor_force_bits[k], b.floor_force_bits[k]);
}

TEST_F(Determinism, ThreadCountDoesNotChangeTrajectory) {
  const Outcome serial = run(*bed_, 1);
  for (int threads : {2, 3}) {
    const Outcome parallel = run(*bed_, threads);
    EXPECT_EQ(serial.rebuilds, parallel.rebuilds) << threads << " threads";
    EXPECT_EQ(count_differences(serial.state, parallel.state), 0u)
        << threads << " threads: grains whose position, velocity or spin differ bitwise from 1 thread";
    // The load on the floor is summed over slabs in a fixed order too.
    for (int k = 0; k < 3; ++k) EXPECT_EQ(serial.floor_force_bits[k], parallel.floor_force_bits[k]) << threads;
  }
}

// Within run() a step's second half kick is carried into the next step (engine.hpp). That must
// not show: a probe reading the grains sees each step completed, and the state matches steps
// taken one at a time with step(), which completes every kick on its own, bit for bit. A probe
// that reads only the loads leaves the kick carried over, and the end state is the same again.
TEST_F(Determinism, CarriedHalfKickIsInvisibleToProbesAndCallers) {
  struct GrainRecorder : Probe {
    std::vector<std::vector<GrainState>> states;
    ProbeReads reads() const override { return ProbeReads::grains; }
    void sample(const StateView& s) override { states.push_back(state_by_id(s.particles())); }
  };
  struct LoadRecorder : Probe {
    std::vector<std::uint64_t> floor_force_z_bits;
    ProbeReads reads() const override { return ProbeReads::bodies; }
    void sample(const StateView& s) override {
      floor_force_z_bits.push_back(std::bit_cast<std::uint64_t>(s.body_loads[0].force.z));
    }
  };
  for (int threads : {1, 2}) {
    Eng stepped = make_engine(*bed_, threads);
    std::vector<std::vector<GrainState>> stepped_states;
    std::vector<std::uint64_t> stepped_loads;
    for (int s = 1; s <= 600; ++s) {
      stepped.step();
      if (s % 7 == 0) stepped_loads.push_back(std::bit_cast<std::uint64_t>(stepped.body_loads()[0].force.z));
      if (s % 50 == 0) stepped_states.push_back(state_by_id(stepped.particles()));
    }
    Eng carried = make_engine(*bed_, threads);
    GrainRecorder grains;
    LoadRecorder loads;
    const ProbeSchedule schedule[] = {{&grains, 50}, {&loads, 7}};
    carried.run(600, schedule);
    ASSERT_EQ(grains.states.size(), stepped_states.size());
    for (std::size_t k = 0; k < stepped_states.size(); ++k) {
      EXPECT_EQ(count_differences(grains.states[k], stepped_states[k]), 0u) << threads << " threads, sample " << k;
    }
    EXPECT_EQ(loads.floor_force_z_bits, stepped_loads) << threads << " threads";
    EXPECT_EQ(count_differences(state_by_id(carried.particles()), state_by_id(stepped.particles())), 0u) << threads;
    EXPECT_GE(carried.rebuild_count(), 2u);
  }
}

}  // namespace
}  // namespace intrude

// A bed written to a checkpoint and read back continues the trajectory it came from: the
// grains, their contact histories (pairs and walls) and the step counter all survive.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "engine/engine.hpp"
#include "io/bed_checkpoint.hpp"
#include "io/scenario.hpp"
#include "protocol/laws.hpp"
#include "protocol/pour.hpp"

namespace intrude {
namespace {

TEST(BedCheckpoint, RestoredBedContinuesTheSameTrajectory) {
  toml::table t = toml::parse(R"(
threads = 1
[container]
length_x = 0.016
length_y = 0.016
height = 0.04
[preparation]
bed_height = 0.008
insertion_packing = 0.35
max_time = 1.0
settled_kinetic_energy = 1e-5
[intruder]
diameter = 0.004
max_depth = 0.001
[run]
timestep = 2e-6
)");
  const Scenario sc = parse_scenario(t);
  const Container container = make_container(sc);
  // A settled bed: its static friction lives in the tangential springs.
  SettledBed<HertzHistoryLaw> bed = pour_and_settle<HertzHistoryLaw>(sc, container, container.walls, {});
  Engine<HertzHistoryLaw>& original = bed.engine;
  const auto saved = original.saved_contacts();
  ASSERT_GT(saved.pair_low.size(), 100u);
  ASSERT_GT(saved.body_grain.size(), 10u);

  const std::string path = (std::filesystem::temp_directory_path() / "intrude_checkpoint_test.bin").string();
  write_bed_checkpoint<HertzHistoryLaw::History>(path, {"fingerprint", original.particles(), saved, original.step_count(), 0.6, 0.008, 0.1});
  const auto back = read_bed_checkpoint<HertzHistoryLaw::History>(path);
  EXPECT_EQ(back.fingerprint, "fingerprint");
  EXPECT_EQ(back.contacts.pair_history.size(), saved.pair_history.size());
  EXPECT_EQ(back.particles.x, original.particles().x);

  Engine<HertzHistoryLaw> restored(back.particles, container.domain, container.walls,
                                   grain_laws<HertzHistoryLaw>(sc, container.walls.size()), original.settings());
  restored.restore(back.contacts, back.step);
  // Without its histories the restored bed would relax differently at once (every tangential
  // spring let go); with them the two runs differ only by rounding.
  Engine<HertzHistoryLaw> forgetful(back.particles, container.domain, container.walls,
                                    grain_laws<HertzHistoryLaw>(sc, container.walls.size()), original.settings());
  original.run(500);
  restored.run(500);
  forgetful.run(500);
  EXPECT_EQ(restored.step_count(), original.step_count());
  double worst_restored = 0.0, worst_forgetful = 0.0;
  const Particles& a = original.particles();
  for (std::size_t i = 0; i < a.size(); ++i) {
    const std::size_t j = restored.particles().index_of(a.id[i]);
    const std::size_t k = forgetful.particles().index_of(a.id[i]);
    worst_restored = std::max(worst_restored, norm(a.position(i) - restored.particles().position(j)));
    worst_forgetful = std::max(worst_forgetful, norm(a.position(i) - forgetful.particles().position(k)));
  }
  // The restart differs by rounding (re-sorted sums), one extra spring increment and the first
  // forces taken at full-step velocities: far below the ~1e-7 m contact overlaps.
  EXPECT_LT(worst_restored, 1e-8);
  EXPECT_GT(worst_forgetful, 100.0 * worst_restored) << worst_forgetful << " vs " << worst_restored;
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace intrude

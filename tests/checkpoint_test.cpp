// A bed written to a checkpoint and read back continues the trajectory it came from bit for bit:
// the grains with their forces, their contact histories (pairs and walls) and the step counter
// all survive, and the restored engine's list rebuild is the one the original makes at the same
// boundary (Engine::renew_lists).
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
method = "lattice"
insertion_packing = 0.35
max_time = 1.0
settled_speed = 6e-4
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
  // spring let go).
  Engine<HertzHistoryLaw> forgetful(back.particles, container.domain, container.walls,
                                    grain_laws<HertzHistoryLaw>(sc, container.walls.size()), original.settings());
  original.renew_lists();  // what every protocol loop does at a checkpoint boundary
  original.run(500);
  restored.run(500);
  forgetful.run(500);
  EXPECT_EQ(restored.step_count(), original.step_count());
  double worst_forgetful = 0.0;
  const Particles& a = original.particles();
  const Particles& b = restored.particles();
  ASSERT_EQ(a.id, b.id);  // the same sort
  for (auto member : {&Particles::x, &Particles::y, &Particles::z}) {
    EXPECT_EQ(a.*member, b.*member);  // bit for bit
  }
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_TRUE(a.velocity(i) == b.velocity(i) && a.angular_velocity(i) == b.angular_velocity(i) && a.force(i) == b.force(i) &&
                a.torque(i) == b.torque(i))
        << "grain " << i;
  }
  const auto sa = original.saved_contacts(), sb = restored.saved_contacts();
  ASSERT_EQ(sa.pair_history.size(), sb.pair_history.size());
  for (std::size_t k = 0; k < sa.pair_history.size(); ++k) {
    ASSERT_EQ(norm(sa.pair_history[k].spring - sb.pair_history[k].spring), 0.0);
  }
  for (std::size_t i = 0; i < a.size(); ++i) {
    const std::size_t k = forgetful.particles().index_of(a.id[i]);
    worst_forgetful = std::max(worst_forgetful, norm(a.position(i) - forgetful.particles().position(k)));
  }
  EXPECT_GT(worst_forgetful, 1e-12);
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace intrude

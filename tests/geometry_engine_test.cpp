// Walls and the container against hand computations, the time-step guard, and body loads.
#include <gtest/gtest.h>

#include <cmath>

#include "core/error.hpp"
#include "engine/engine.hpp"

namespace intrude {
namespace {

TEST(Body, PlaneClosestPointAndNormal) {
  const Body floor = Body::plane({0, 0, 1}, {0, 0, 2});  // normal is normalised
  const SurfacePoint s = floor.closest({0.3, -0.2, 1.5});
  EXPECT_DOUBLE_EQ(s.distance, 0.5);
  EXPECT_EQ(s.normal, (Vec3{0, 0, 1}));
  EXPECT_EQ(s.point, (Vec3{0.3, -0.2, 1.0}));
  const Body tilted = Body::plane({0, 0, 0}, {1, 0, 1});
  const SurfacePoint t = tilted.closest({1, 0, 1});
  EXPECT_NEAR(t.distance, std::sqrt(2.0), 1e-15);
  EXPECT_NEAR(t.point.x, 0.0, 1e-15);
  EXPECT_NEAR(t.point.z, 0.0, 1e-15);
}

TEST(Body, CylinderInsideClosestPointAndNormal) {
  const Body drum = Body::cylinder_inside({1, 1, 0}, {0, 0, 1}, 0.5);
  // A grain centre 0.3 from the axis along +x: 0.2 from the wall, normal pointing to the axis.
  const SurfacePoint s = drum.closest({1.3, 1.0, 7.0});
  EXPECT_NEAR(s.distance, 0.2, 1e-15);
  EXPECT_NEAR(s.normal.x, -1.0, 1e-15);
  EXPECT_NEAR(s.normal.y, 0.0, 1e-15);
  EXPECT_NEAR(s.point.x, 1.5, 1e-15);
  EXPECT_NEAR(s.point.z, 7.0, 1e-15);
  // Off-axis diagonal: distance 0.5 - 0.3*sqrt(2).
  const SurfacePoint d = drum.closest({1.3, 1.3, 0.0});
  EXPECT_NEAR(d.distance, 0.5 - 0.3 * std::sqrt(2.0), 1e-15);
  EXPECT_NEAR(d.normal.x, -std::sqrt(0.5), 1e-15);
}

TEST(Body, SurfaceVelocityOfSpinningBody) {
  Body drum = Body::cylinder_inside({0, 0, 0}, {0, 0, 1}, 0.5);
  drum.angular_velocity = {0, 0, 2.0};
  drum.velocity = {0, 0, -1.0};
  const Vec3 v = drum.surface_velocity({0.5, 0, 0.3});
  EXPECT_DOUBLE_EQ(v.x, 0.0);
  EXPECT_DOUBLE_EQ(v.y, 1.0);
  EXPECT_DOUBLE_EQ(v.z, -1.0);
}

Particles one_grain(const Vec3& at, double radius = 1e-3) {
  Particles p;
  p.add({at, {}, {}, radius, 3000.0, 0});
  return p;
}

const HertzHistoryLaw paper_law{1e9, 2.0 / 7.0 * 1e9, 3e8, 1.5e8, 0.3, false};

TEST(Engine, RefusesTimeStepAboveTenthOfContactTime) {
  // 2 mm grain at 2 m/s: t_c ~ 27 us, so 1 us is fine and 5 us is refused.
  EngineSettings ok;
  ok.timestep_s = 1e-6;
  ok.max_impact_speed_m_s = 2.0;
  auto make = [&](const EngineSettings& s) {
    return Engine<HertzHistoryLaw>(one_grain({0, 0, 0.01}), Domain{{-0.01, -0.01, 0}, {0.01, 0.01, 0.02}},
                                   {Body::plane({0, 0, 0}, {0, 0, 1})}, LawTable<HertzHistoryLaw>::uniform(paper_law, 1), s);
  };
  EXPECT_NO_THROW(make(ok));
  EngineSettings bad = ok;
  bad.timestep_s = 5e-6;
  try {
    make(bad);
    FAIL() << "a time step above t_c/10 was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "timestep");
  }
}

TEST(Engine, GrainInsideCylinderFeelsTheWallAndTheWallFeelsTheGrain) {
  // A grain pressed against the inside of a drum, no gravity: the load on the drum is equal and
  // opposite to the force on the grain, and points outwards.
  Particles p = one_grain({0.0095, 0, 0.005});
  EngineSettings s;
  s.gravity = {};
  s.timestep_s = 1e-7;
  Engine<HertzHistoryLaw> engine(std::move(p), Domain{{-0.01, -0.01, 0}, {0.01, 0.01, 0.01}},
                                 {Body::cylinder_inside({0, 0, 0}, {0, 0, 1}, 0.0104)},
                                 LawTable<HertzHistoryLaw>::uniform(paper_law, 1), s);
  engine.compute_forces();
  const double overlap = 1e-3 - (0.0104 - 0.0095);
  const double expected = std::sqrt(overlap * 1e-3) * 1e9 * overlap;
  EXPECT_NEAR(engine.particles().load[0].fx, -expected, 1e-12 * expected);
  ASSERT_EQ(engine.body_loads().size(), 1u);
  EXPECT_NEAR(engine.body_loads()[0].force.x, expected, 1e-12 * expected);
  EXPECT_EQ(engine.body_loads()[0].contacts, 1u);
}

// A probe sampling every 5 steps sees the steps it asked for, and the floor's load on a grain
// resting on it settles to the grain's weight.
TEST(Engine, ProbesSampleEveryKStepsAndSeeBodyLoads) {
  struct Recorder : Probe {
    std::vector<std::uint64_t> steps;
    double last_floor_force_z = 0.0;
    ProbeReads reads() const override { return ProbeReads::bodies; }
    void sample(const StateView& s) override {
      steps.push_back(s.step);
      last_floor_force_z = s.body_loads[0].force.z;
    }
  } recorder;
  const double r = 1e-3;
  EngineSettings s;
  s.timestep_s = 1e-6;
  HertzHistoryLaw heavy_damping = paper_law;
  heavy_damping.gamma_n = 3e9;
  Engine<HertzHistoryLaw> engine(one_grain({0, 0, r}, r), Domain{{-0.01, -0.01, 0}, {0.01, 0.01, 0.01}},
                                 {Body::plane({0, 0, 0}, {0, 0, 1})},
                                 LawTable<HertzHistoryLaw>::uniform(heavy_damping, 1), s);
  const ProbeSchedule schedule[] = {{&recorder, 5}};
  engine.run(20000, schedule);
  ASSERT_EQ(recorder.steps.size(), 4000u);
  EXPECT_EQ(recorder.steps.front(), 5u);
  EXPECT_EQ(recorder.steps.back(), 20000u);
  const double weight = engine.particles().mass[0] * 9.81;
  EXPECT_NEAR(recorder.last_floor_force_z, -weight, 1e-3 * weight);  // the grain pushes the floor down
}

// A probe sees the grains only if it declared that it reads them: one that said it reads only
// the bodies and reads the grains anyway is stopped, rather than seeing a step half kicked.
TEST(Engine, ProbeThatDeclaredBodiesOnlyCannotReadGrains) {
  struct Reader : Probe {
    ProbeReads declared = ProbeReads::bodies;
    double z = 0.0;
    ProbeReads reads() const override { return declared; }
    void sample(const StateView& s) override { z = s.particles().z[0]; }
  } reader;
  const double r = 1e-3;
  EngineSettings s;
  s.timestep_s = 1e-6;
  Engine<HertzHistoryLaw> engine(one_grain({0, 0, 2 * r}, r), Domain{{-0.01, -0.01, 0}, {0.01, 0.01, 0.01}},
                                 {Body::plane({0, 0, 0}, {0, 0, 1})}, LawTable<HertzHistoryLaw>::uniform(paper_law, 1), s);
  const ProbeSchedule schedule[] = {{&reader, 1}};
  EXPECT_THROW(engine.run(1, schedule), std::logic_error);
  reader.declared = ProbeReads::grains;
  engine.run(1, schedule);
  EXPECT_EQ(reader.z, engine.particles().z[0]);
  EXPECT_LT(reader.z, 2 * r);  // it fell
}

}  // namespace
}  // namespace intrude

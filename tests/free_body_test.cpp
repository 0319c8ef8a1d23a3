// A body that the grains move (BodyDynamics), against mechanics worked out by hand: free fall
// under gravity and an applied force (velocity Verlet is exact for a constant force), and a
// collision with one grain that keeps the total momentum (Newton's third law between the
// grain's and the body's integrators; the contact law dissipates energy, not momentum) and the
// angular momentum (to the contact law's lever-arm convention).
#include <gtest/gtest.h>

#include <cmath>

#include "engine/engine.hpp"

namespace intrude {
namespace {

const HertzHistoryLaw paper_law{1e9, 2.0 / 7.0 * 1e9, 3e8, 1.5e8, 0.3, false};

Engine<HertzHistoryLaw> engine_with(Particles p, Body body, const Vec3& gravity) {
  EngineSettings s;
  s.gravity = gravity;
  s.timestep_s = 1e-6;
  return Engine<HertzHistoryLaw>(std::move(p), Domain{{-0.05, -0.05, -0.05}, {0.05, 0.05, 0.05}}, {body},
                                 LawTable<HertzHistoryLaw>::uniform(paper_law, 1), s);
}

Particles one_grain(const Vec3& at, const Vec3& velocity = {}) {
  Particles p;
  p.add({at, velocity, {}, 1e-3, 3000.0, 0});
  return p;
}

TEST(FreeBody, FallsAsTheParabolaUnderGravityAndAnAppliedForce) {
  Body rod = Body::rod({0, 0, 0.03}, {0, 0, 1}, 0.005);
  rod.velocity = {0, 0, -1.0};
  rod.dynamics.mass_kg = 2.0;
  rod.dynamics.applied_force_N = {0, 0, -4.0};  // a = -9.81 - 2
  Engine<HertzHistoryLaw> e = engine_with(one_grain({0.04, 0.04, -0.04}), rod, {0, 0, -9.81});
  e.run(20000);
  const double t = 0.02, a = -11.81;
  EXPECT_NEAR(e.bodies()[0].origin.z, 0.03 - 1.0 * t + 0.5 * a * t * t, 1e-12);
  EXPECT_NEAR(e.bodies()[0].velocity.z, -1.0 + a * t, 1e-10);  // 40,000 rounded half kicks
  EXPECT_EQ(e.bodies()[0].origin.x, 0.0);  // guided: along z only
}

TEST(FreeBody, PrescribedBodyKeepsItsVelocity) {
  Body rod = Body::rod({0, 0, 0.03}, {0, 0, 1}, 0.005);
  rod.velocity = {0, 0, -1.0};
  Engine<HertzHistoryLaw> e = engine_with(one_grain({0.04, 0.04, -0.04}), rod, {0, 0, -9.81});
  e.run(1000);
  EXPECT_EQ(e.bodies()[0].velocity.z, -1.0);
}

double grain_mass() { return 3000.0 * 4.0 / 3.0 * M_PI * 1e-9; }

TEST(FreeBody, GuidedRodStruckByAGrainKeepsTheMomentumAlongZ) {
  Body rod = Body::rod({0, 0, 0}, {0, 0, 1}, 0.005);
  rod.dynamics.mass_kg = 10.0 * grain_mass();
  Engine<HertzHistoryLaw> e = engine_with(one_grain({0.001, 0, -0.0015}, {0, 0, 1.0}), rod, {});
  const double before = grain_mass() * 1.0;
  e.run(3000);  // the grain meets the bottom after 0.5 ms and leaves again
  const double after = grain_mass() * e.particles().motion[0].vz + rod.dynamics.mass_kg * e.bodies()[0].velocity.z;
  ASSERT_GT(e.bodies()[0].velocity.z, 0.0) << "no collision happened";
  EXPECT_LT(e.particles().motion[0].vz, 1.0);
  EXPECT_NEAR(after, before, 1e-9 * before);
}

TEST(FreeBody, FreeSphereStruckObliquelyKeepsMomentumAndAngularMomentum) {
  const double R = 0.004, M = 5.0 * grain_mass(), I = 0.4 * M * R * R;
  Body ball = Body::solid_sphere({0, 0, 0}, R);
  ball.dynamics.mass_kg = M;
  ball.dynamics.inertia_kg_m2 = I;
  ball.dynamics.guided = 0;
  // The grain comes in off centre and spinning, so that friction acts at the contact.
  Particles p;
  p.add({{-0.0065, 0.002, 0}, {1.5, 0, 0}, {0, 0, 300.0}, 1e-3, 3000.0, 0});
  Engine<HertzHistoryLaw> e = engine_with(std::move(p), ball, {});
  const double m = grain_mass(), i_g = 0.4 * m * 1e-6;
  auto momentum = [&] {
    const Particles& q = e.particles();
    return Vec3{m * q.motion[0].vx, m * q.motion[0].vy, m * q.motion[0].vz} + e.bodies()[0].velocity * M;
  };
  auto angular = [&] {
    const Particles& q = e.particles();
    const Vec3 r{q.x[0], q.y[0], q.z[0]}, v{q.motion[0].vx, q.motion[0].vy, q.motion[0].vz}, w{q.motion[0].wx, q.motion[0].wy, q.motion[0].wz};
    const Body& b = e.bodies()[0];
    return cross(r, v * m) + w * i_g + cross(b.origin, b.velocity * M) + b.angular_velocity * I;
  };
  const Vec3 p0 = momentum(), l0 = angular();
  e.run(4000);
  ASSERT_GT(norm(e.bodies()[0].velocity), 0.1) << "no collision happened";
  ASSERT_GT(norm(e.bodies()[0].angular_velocity), 0.0) << "no friction at the contact";
  const Vec3 p1 = momentum(), l1 = angular();
  EXPECT_NEAR(norm(p1 - p0), 0.0, 1e-9 * norm(p0));
  // The contact law puts the grain's friction torque at the grain's full radius and the body's at
  // the surface point, so the two arms add up to the centre distance plus the overlap: L moves by
  // O(overlap / radius) of the angular impulse. Without the body's rotation the change would be
  // its whole spin, I w; it is held to 1 % of that.
  EXPECT_LT(norm(l1 - l0), 0.01 * norm(e.bodies()[0].angular_velocity) * I);
}

// A free rod meeting one free grain head on, without damping or gravity, is Hertz's elastic
// impact: F = K delta^(3/2), K = kn sqrt(R) for a grain on a flat face. With the reduced mass
// mu = M m / (M + m): delta_max = (5 mu v^2 / (4 K))^(2/5), duration 2.94316 delta_max / v (2 times
// the integral of 1/sqrt(1 - x^(5/2)) over [0, 1]), and the velocities of an elastic collision.
TEST(FreeBody, RodStrikingAGrainIsHertzsElasticImpact) {
  const double R = 1e-3, m = grain_mass(), M = 4.0 * m, v = 1.0, kn = 1e9;
  const HertzHistoryLaw elastic{kn, 2.0 / 7.0 * kn, 0.0, 0.0, 0.3, false};
  Body rod = Body::rod({0, 0, 0}, {0, 0, 1}, 0.005);
  rod.velocity = {0, 0, -v};
  rod.dynamics.mass_kg = M;
  Particles p;
  p.add({{0, 0, -R - 1e-6}, {}, {}, R, 3000.0, 0});
  EngineSettings s;
  s.gravity = {};
  s.timestep_s = 2e-9;
  Engine<HertzHistoryLaw> e(std::move(p), Domain{{-0.05, -0.05, -0.05}, {0.05, 0.05, 0.05}}, {rod},
                            LawTable<HertzHistoryLaw>::uniform(elastic, 1), s);
  double overlap_max = 0.0, touching_s = 0.0;
  for (int k = 0; k < 100000 && (touching_s == 0.0 || e.body_loads()[0].contacts > 0); ++k) {
    e.step();
    const double overlap = R - (e.bodies()[0].origin.z - e.particles().z[0]);
    overlap_max = std::max(overlap_max, overlap);
    if (e.body_loads()[0].contacts > 0) touching_s += s.timestep_s;
  }
  const double mu = M * m / (M + m), K = kn * std::sqrt(R);
  const double overlap_expected = std::pow(5.0 * mu * v * v / (4.0 * K), 0.4);
  EXPECT_NEAR(overlap_max, overlap_expected, 2e-3 * overlap_expected);
  EXPECT_NEAR(touching_s, 2.94316 * overlap_expected / v, 2e-3 * 2.94316 * overlap_expected / v);
  EXPECT_NEAR(-e.bodies()[0].velocity.z, (M - m) / (M + m) * v, 1e-3 * v);
  EXPECT_NEAR(-e.particles().motion[0].vz, 2.0 * M / (M + m) * v, 1e-3 * v);
}

// A rod under its weight and a constant force, released on a grain that rests on a rigid floor,
// comes to rest where each contact carries what lies above it: K delta_top^(3/2) = F + M g and
// K delta_floor^(3/2) = F + M g + m g, so the rod's bottom rests at 2R - delta_top - delta_floor.
TEST(FreeBody, ConstantForceRodOnAGrainOnTheFloorRestsAtTheStaticOverlap) {
  const double R = 1e-3, m = grain_mass(), M = 1e-4, F = 1.0, g = 9.81, kn = 1e9;
  Body rod = Body::rod({0, 0, 2.0 * R}, {0, 0, 1}, 0.005);
  rod.dynamics.mass_kg = M;
  rod.dynamics.applied_force_N = {0, 0, -F};
  Particles p;
  p.add({{0, 0, R}, {}, {}, R, 3000.0, 0});
  EngineSettings s;
  s.gravity = {0, 0, -g};
  s.timestep_s = 1e-7;
  Engine<HertzHistoryLaw> e(std::move(p), Domain{{-0.05, -0.05, -0.05}, {0.05, 0.05, 0.05}},
                            {rod, Body::plane({0, 0, 0}, {0, 0, 1})}, LawTable<HertzHistoryLaw>::uniform(paper_law, 2), s);
  e.run(200000);  // 20 ms: the bounce of the rod on the grain dies away within about 1 ms
  const double K = kn * std::sqrt(R);
  const double top = std::pow((F + M * g) / K, 2.0 / 3.0), floor = std::pow((F + M * g + m * g) / K, 2.0 / 3.0);
  EXPECT_NEAR(e.bodies()[0].origin.z, 2.0 * R - top - floor, 1e-3 * top);
  EXPECT_LT(std::fabs(e.bodies()[0].velocity.z), 1e-4);
}

}  // namespace
}  // namespace intrude

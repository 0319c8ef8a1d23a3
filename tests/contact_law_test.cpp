// The contact laws as value types, without an engine, against hand computations of the
// equations in docs/model.md.
#include <gtest/gtest.h>

#include <cmath>

#include "contact/hertz_history.hpp"
#include "contact/hertz_mindlin.hpp"
#include "contact/materials.hpp"

namespace intrude {
namespace {

constexpr double kn = 1e9, gamma_n = 3e8, dt = 1e-6;
const HertzHistoryLaw paper_law{kn, 2.0 / 7.0 * kn, gamma_n, 0.5 * gamma_n, 0.3, false};

ContactKinematics head_on(double overlap, double approach_speed) {
  return {{0, 0, 1}, overlap, {0, 0, -approach_speed}, {}, 0.5e-3, 6.283e-6};
}

TEST(HertzHistoryLaw, NormalForceIsHertzPlusDashpot) {
  HertzHistoryLaw::History h;
  const auto c = head_on(1e-6, 0.5);
  const ContactForce f = paper_law.evaluate(c, dt, h);
  const double a = std::sqrt(1e-6 * 0.5e-3);
  EXPECT_DOUBLE_EQ(f.normal, a * (kn * 1e-6 + 6.283e-6 * gamma_n * 0.5));
  EXPECT_DOUBLE_EQ(f.on_i.z, f.normal);
  EXPECT_EQ(norm(f.tangential), 0.0);
}

TEST(HertzHistoryLaw, AttractionOnlyWithoutClip) {
  HertzHistoryLaw::History h;
  const auto separating_fast = head_on(1e-9, -5.0);
  EXPECT_LT(paper_law.evaluate(separating_fast, dt, h).normal, 0.0);
  HertzHistoryLaw clipped = paper_law;
  clipped.no_attraction = true;
  EXPECT_EQ(clipped.evaluate(separating_fast, dt, h).normal, 0.0);
}

TEST(HertzHistoryLaw, SpringGrowsWithSlipAndSpinAndStaysInTangentPlane) {
  HertzHistoryLaw law = paper_law;
  law.gamma_t = 0.0;
  HertzHistoryLaw::History h;
  // Slip from translation (+x) and from spin: n = z, spin_sum = (0, 0.1, 0) gives n x s = (-0.1, 0, 0).
  ContactKinematics c{{0, 0, 1}, 1e-6, {0.3, 0, 0}, {0, 0.1, 0}, 0.5e-3, 6.283e-6};
  const ContactForce f = law.evaluate(c, dt, h);
  EXPECT_NEAR(h.spring.x, 0.2 * dt, 1e-20);
  const double a = std::sqrt(1e-6 * 0.5e-3);
  EXPECT_NEAR(f.tangential.x, -a * law.kt * 0.2 * dt, 1e-18);
  // Tilt the normal: the stored spring loses its normal component.
  c.normal = Vec3{0.6, 0, 0.8};
  c.v_rel = {};
  c.spin_sum = {};
  law.evaluate(c, dt, h);
  EXPECT_NEAR(dot(h.spring, c.normal), 0.0, 1e-12 * norm(h.spring));
}

TEST(HertzHistoryLaw, CoulombCapRescalesSpringToHoldTheCappedForce) {
  HertzHistoryLaw::History h;
  h.spring = {1e-3, 0, 0};  // far beyond the sliding limit
  const ContactKinematics c{{0, 0, 1}, 1e-6, {0.2, 0, 0}, {}, 0.5e-3, 6.283e-6};
  const ContactForce f = paper_law.evaluate(c, dt, h);
  EXPECT_NEAR(norm(f.tangential), 0.3 * std::fabs(f.normal), 1e-12 * std::fabs(f.normal));
  // Re-evaluating the capped spring (without a new increment) gives the capped force.
  const double a = std::sqrt(1e-6 * 0.5e-3);
  const Vec3 from_spring = -a * (h.spring * paper_law.kt + c.v_rel * (c.m_eff * paper_law.gamma_t));
  EXPECT_NEAR(from_spring.x, f.tangential.x, 1e-12 * std::fabs(f.tangential.x));
}

TEST(Materials, EffectiveModuliAndRestitutionAlpha) {
  const Material glass{48e9, 0.2};
  EXPECT_DOUBLE_EQ(effective_young_modulus(glass, glass), 48e9 / (2.0 * (1.0 - 0.04)));
  EXPECT_DOUBLE_EQ(effective_young_modulus(glass, std::nullopt), 48e9 / (1.0 - 0.04));
  const double g = 48e9 / 2.4;
  EXPECT_DOUBLE_EQ(effective_shear_modulus(glass, std::nullopt), g / 1.8);
  // verification/spec.md B: alpha(0.1) = 1.3219, alpha(0.5) = 0.4818.
  EXPECT_NEAR(restitution_damping_alpha(0.1), 1.3218628408155206, 1e-12);
  EXPECT_NEAR(restitution_damping_alpha(0.5), 0.4817692577645866, 1e-12);
  EXPECT_EQ(restitution_damping_alpha(1.0), 0.0);
}

TEST(Materials, ContactTimeMatchesChungOoiTest1) {
  // Glass, two spheres at 20 m/s relative (verification A1): t_c = 40.339 us, delta = 274.11 um.
  const double kn_glass = 4.0 / 3.0 * 25e9;
  EXPECT_NEAR(hertz_contact_time(kn_glass, 0.005, 0.005864306286700948, 20.0), 4.033945590321857e-05, 1e-10);
  EXPECT_NEAR(hertz_max_overlap(kn_glass, 0.005, 0.005864306286700948, 20.0), 0.00027411270208928186, 1e-12);
}

TEST(HertzMindlinLaw, IncrementalStiffnessAndUnloadingScale) {
  const Material m{70e9, 0.3};
  HertzMindlinLaw law = make_hertz_mindlin(m, std::nullopt, {1.0, 0.5, 0.0, false});
  HertzMindlinLaw::History h;
  const double r = 0.1, overlap = 1e-6;
  ContactKinematics c{{0, 0, 1}, overlap, {1e-3, 0, 0}, {}, r, 1.0};
  law.evaluate(c, dt, h);
  const double a = std::sqrt(r * overlap);
  EXPECT_NEAR(h.elastic_force.x, -law.shear_stiffness * a * 1e-3 * dt, 1e-15);
  // Unloading to a quarter of the overlap halves a, and so the stored force, before the increment.
  const Vec3 before = h.elastic_force;
  c.overlap = 0.25 * overlap;
  c.v_rel = {};
  law.evaluate(c, dt, h);
  EXPECT_NEAR(h.elastic_force.x, 0.5 * before.x, 1e-12 * std::fabs(before.x));
  // Rotation into a tilted tangent plane keeps the magnitude.
  const double mag = norm(h.elastic_force);
  c.normal = Vec3{0.6, 0, 0.8};
  law.evaluate(c, dt, h);
  EXPECT_NEAR(norm(h.elastic_force), mag, 1e-12 * mag);
  EXPECT_NEAR(dot(h.elastic_force, c.normal), 0.0, 1e-12 * mag);
}

TEST(ContactHistory, ReversedIsTheOtherGrainsView) {
  const HertzHistoryLaw::History h{{1, -2, 3}};
  EXPECT_EQ(h.reversed().spring, (Vec3{-1, 2, -3}));
  EXPECT_TRUE(h.active());
  EXPECT_FALSE(HertzHistoryLaw::History{}.active());
  const HertzMindlinLaw::History m{{1, 0, 0}, 0.5};
  EXPECT_EQ(m.reversed().elastic_force, (Vec3{-1, 0, 0}));
  EXPECT_EQ(m.reversed().contact_radius, 0.5);
}

}  // namespace
}  // namespace intrude

// Chung & Ooi (2011) tests 4-8, oblique and spinning impacts, in the gross-sliding regime,
// where impulse mechanics gives a closed form for any Coulomb tangential law: the normal
// impulse is J_n = m* (1 + e) v_n, and if the contact point slips in one direction throughout,
// the friction impulse is J_t = mu J_n against the initial slip. For solid spheres the slip
// changes by 7/2 J_t (1/m_i + 1/m_j), so sliding lasts the whole contact when
// |u_0| >= 3.5 mu (1 + e) v_n. Also: no tangential law may create energy, at any incidence.
#include <gtest/gtest.h>

#include <cmath>

#include "protocol/impact.hpp"
#include "test_support.hpp"

namespace intrude {
namespace {

constexpr double kAluminaE = 3.8e11, kAluminaNu = 0.23, kAluminaRho = 4000.0;

struct Body {
  double mass, inertia, radius;
  Vec3 v, w;
};

Body body_of(const ImpactSphereSpec& s) {
  const double m = 4.0 / 3.0 * M_PI * std::pow(s.radius, 3) * s.density;
  return {m, 0.4 * m * s.radius * s.radius, s.radius, s.velocity, s.angular_velocity};
}

// Predicted final velocities of sphere i (and j, absent for a plane) after a gross-sliding
// impact with restitution e, n pointing from j (or the plane) to i at contact.
std::pair<Body, Body> gross_sliding_prediction(Body i, Body j, bool j_is_plane, const Vec3& n, double mu, double e) {
  const double inv_m = 1.0 / i.mass + (j_is_plane ? 0.0 : 1.0 / j.mass);
  const Vec3 v_rel = i.v - (j_is_plane ? Vec3{} : j.v);
  const double v_n = -dot(v_rel, n);  // approach speed
  const Vec3 spin_sum = i.w * i.radius + (j_is_plane ? Vec3{} : j.w * j.radius);
  const Vec3 slip = v_rel - n * dot(v_rel, n) + cross(n, spin_sum);
  EXPECT_GE(norm(slip), 3.5 * mu * (1.0 + e) * v_n) << "case is not in the gross-sliding regime";
  const double j_n = (1.0 + e) * v_n / inv_m;
  const Vec3 j_t = slip * (-mu * j_n / norm(slip));
  const Vec3 impulse_on_i = n * j_n + j_t;
  i.v += impulse_on_i * (1.0 / i.mass);
  i.w -= cross(n, j_t) * (i.radius / i.inertia);
  if (!j_is_plane) {
    j.v -= impulse_on_i * (1.0 / j.mass);
    j.w -= cross(n, j_t) * (j.radius / j.inertia);
  }
  return {i, j};
}

void expect_vec_near(const Vec3& got, const Vec3& want, double tol, const char* what) {
  EXPECT_NEAR(got.x, want.x, tol) << what;
  EXPECT_NEAR(got.y, want.y, tol) << what;
  EXPECT_NEAR(got.z, want.z, tol) << what;
}

// Kinetic energy before (after = nullptr) or after the impact; `normal` selects the part
// carried by velocity along n, the rest (tangential velocity and spin) otherwise.
double kinetic_energy(const ImpactSpec& spec, const std::vector<ImpactSphereResult>* after,
                      const Vec3& n, bool normal) {
  double e = 0.0;
  for (std::size_t k = 0; k < spec.spheres.size(); ++k) {
    const Body b = body_of(spec.spheres[k]);
    const Vec3 v = after ? (*after)[k].velocity : b.v;
    const Vec3 w = after ? (*after)[k].angular_velocity : b.w;
    const double vn = dot(v, n);
    e += normal ? 0.5 * b.mass * vn * vn : 0.5 * b.mass * (norm2(v) - vn * vn) + 0.5 * b.inertia * norm2(w);
  }
  return e;
}

// The tangential motion (sliding and spin) must not gain energy beyond the integration error,
// and the total may only gain what velocity Verlet's error gives an elastic normal impact.
// Run at dt = t_c/1000, where that error is below 1e-8 (it falls as dt^2: a model that makes
// energy would not).
void expect_no_energy_gain(const ImpactSpec& spec, const ImpactResult& r, const Vec3& n) {
  const double tangential_before = kinetic_energy(spec, nullptr, n, false);
  const double normal_before = kinetic_energy(spec, nullptr, n, true);
  const double total_before = tangential_before + normal_before;
  const double tangential_after = kinetic_energy(spec, &r.spheres, n, false);
  const double total_after = tangential_after + kinetic_energy(spec, &r.spheres, n, true);
  EXPECT_LE(tangential_after, tangential_before + 1e-8 * total_before);
  EXPECT_LE(total_after, total_before * (1.0 + 1e-7));
}

// Runs the impact and compares every sphere's final velocity and spin with the prediction.
void check_gross_sliding(const ImpactSpec& spec, double rel_tol) {
  const bool plane = spec.spheres.size() == 1;
  const Body i = body_of(spec.spheres[0]);
  const Body j = plane ? Body{} : body_of(spec.spheres[1]);
  const Vec3 d = plane ? spec.plane->normal : spec.spheres[0].position - spec.spheres[1].position;
  const Vec3 n = d * (1.0 / norm(d));
  const ImpactResult r = run_impact(spec);
  ASSERT_TRUE(r.normal_restitution.has_value());
  const auto [pi, pj] = gross_sliding_prediction(i, j, plane, n, spec.contact.friction, *r.normal_restitution);
  const double v_scale = norm(i.v - j.v) + 1e-300;
  const double w_scale = std::max({norm(pi.w - i.w), norm(pj.w - j.w), 1e-300});
  expect_vec_near(r.spheres[0].velocity, pi.v, rel_tol * v_scale, "sphere 0 velocity");
  expect_vec_near(r.spheres[0].angular_velocity, pi.w, rel_tol * w_scale, "sphere 0 spin");
  if (!plane) {
    expect_vec_near(r.spheres[1].velocity, pj.v, rel_tol * v_scale, "sphere 1 velocity");
    expect_vec_near(r.spheres[1].angular_velocity, pj.w, rel_tol * w_scale, "sphere 1 spin");
  }
}

std::vector<ImpactContactSpec> both_laws(double mu, double e) {
  ImpactContactSpec history = test::hertz_history(4.0 / 3.0 * kAluminaE / (2.0 * (1.0 - kAluminaNu * kAluminaNu)), 0.0, mu);
  ImpactContactSpec mindlin = test::mindlin(e, mu);
  return {mindlin, history};
}

// Test 4: constant resultant speed 3.9 m/s, incidence from 40 to 85 degrees off the normal.
TEST(ChungOoiTest4, ObliqueSpherePlaneGrossSliding) {
  const double R = 0.0025, v = 3.9, mu = 0.092;
  for (double deg : {40.0, 50.0, 60.0, 70.0, 85.0}) {
    const double th = deg * M_PI / 180.0;
    for (const auto& contact : both_laws(mu, 1.0)) {
      SCOPED_TRACE("theta=" + std::to_string(deg) + (contact.law == ContactLawKind::hertz_mindlin ? " mindlin" : " history"));
      ImpactSpec spec;
      spec.contact = contact;
      spec.spheres = {test::sphere(R, kAluminaRho, kAluminaE, kAluminaNu, {0, 0, R}, {v * std::sin(th), 0, -v * std::cos(th)})};
      spec.plane = test::rigid_floor();
      check_gross_sliding(spec, 0.005);
      // The closed forms as Chung & Ooi state them.
      const ImpactResult r = run_impact(spec);
      ASSERT_TRUE(r.tangential_restitution.has_value());
      EXPECT_NEAR(*r.tangential_restitution, 1.0 - mu * 2.0 / std::tan(th), 0.005);
      const double spin = 5.0 * mu * 2.0 * v * std::cos(th) / (2.0 * R);
      EXPECT_NEAR(r.spheres[0].angular_velocity.y, spin, 0.005 * spin);
    }
  }
}

// Test 5: constant normal speed, growing tangential speed, sphere on a plane. (With two
// spheres a large tangential speed turns the contact normal during the contact, and the
// fixed-normal closed form no longer holds.)
TEST(ChungOoiTest5, ObliqueSpherePlaneConstantNormalSpeed) {
  const double R = 0.0025, vn = 5.0, mu = 0.092;
  for (double vt : {5.0, 10.0, 20.0, 40.0}) {
    for (const auto& contact : both_laws(mu, 1.0)) {
      SCOPED_TRACE("vt=" + std::to_string(vt));
      ImpactSpec spec;
      spec.contact = contact;
      spec.spheres = {test::sphere(R, kAluminaRho, kAluminaE, kAluminaNu, {0, 0, R}, {vt, 0, -vn})};
      spec.plane = test::rigid_floor();
      check_gross_sliding(spec, 0.005);
    }
  }
}

// Test 6: a spinning sphere dropped normally on a plane; its spin drives the slip.
TEST(ChungOoiTest6, SpinningSphereOnPlane) {
  const double R = 0.1, vn = 0.2, mu = 0.4;
  for (double w0 : {10.0, 20.0, -15.0}) {
    for (const auto& contact : both_laws(mu, 1.0)) {
      SCOPED_TRACE("w0=" + std::to_string(w0));
      ImpactSpec spec;
      spec.contact = contact;
      if (contact.law == ContactLawKind::hertz_history) spec.contact.kn = 4.0 / 3.0 * 7e10 / (1.0 - 0.33 * 0.33);
      spec.spheres = {test::sphere(R, 2699.0, 7e10, 0.33, {0, 0, R}, {0, 0, -vn}, {0, w0, 0})};
      spec.plane = test::rigid_floor();
      check_gross_sliding(spec, 0.005);
    }
  }
}

// Test 7: two identical spinning spheres, head-on, spins adding up at the contact.
TEST(ChungOoiTest7, TwoIdenticalSpinningSpheres) {
  const double R = 0.0025, vn = 0.5, mu = 0.3;
  for (double w0 : {1000.0, 2500.0}) {
    SCOPED_TRACE("w0=" + std::to_string(w0));
    ImpactSpec spec;
    spec.contact = test::mindlin(1.0, mu);
    spec.spheres = {test::sphere(R, kAluminaRho, kAluminaE, kAluminaNu, {0, 0, -R}, {0, 0, vn}, {0, w0, 0}),
                    test::sphere(R, kAluminaRho, kAluminaE, kAluminaNu, {0, 0, R}, {0, 0, -vn}, {0, w0, 0})};
    check_gross_sliding(spec, 0.005);
  }
}

// Test 8: spheres of different size and material, spinning, with a small tangential
// velocity out of the plane of the spins, elastic and damped. The damped case clips the
// normal force at zero: an attractive dashpot force would still feed mu |F_n| into friction
// and break J_t = mu J_n. The prediction uses the measured restitution.
TEST(ChungOoiTest8, UnequalSpinningSpheres) {
  const double R1 = 0.0025, R2 = 0.005, mu = 0.2;
  const double c = std::sqrt(0.5);
  const Vec3 n{c, 0.0, c};  // from sphere 1 to sphere 0 at touch
  for (double e : {1.0, 0.6}) {
    SCOPED_TRACE("e=" + std::to_string(e));
    ImpactSpec spec;
    spec.contact = test::mindlin(e, mu);
    spec.contact.no_attraction = e < 1.0;
    spec.spheres = {test::sphere(R1, kAluminaRho, kAluminaE, kAluminaNu, n * (R1 + R2 + 1e-9), {-0.6 * c, 0.1, -0.6 * c}, {0, 2000, 0}),
                    test::sphere(R2, 7000.0, 1e11, 0.25, {0, 0, 0}, {0.4 * c, 0.0, 0.4 * c}, {0, 1000, 0})};
    check_gross_sliding(spec, 0.005);
  }
}

// Grazing and sticking incidences alike: the kinetic energy after the impact never exceeds
// the energy before, for either tangential law.
TEST(ObliqueImpact, NoEnergyGainAtAnyIncidence) {
  const double R = 0.0025, v = 3.9, mu = 0.3;
  for (double deg : {1.0, 5.0, 10.0, 20.0, 30.0, 45.0, 70.0, 85.0, 88.0, 89.0, 89.9}) {
    const double th = deg * M_PI / 180.0;
    for (double e : {1.0, 0.5}) {
      for (auto contact : both_laws(mu, e)) {
        if (contact.law == ContactLawKind::hertz_history) contact.gamma_n = e < 1.0 ? 3e8 : 0.0;
        SCOPED_TRACE("theta=" + std::to_string(deg) + " e=" + std::to_string(e));
        ImpactSpec spec;
        spec.contact = contact;
        spec.spheres = {test::sphere(R, kAluminaRho, kAluminaE, kAluminaNu, {0, 0, R}, {v * std::sin(th), 0, -v * std::cos(th)})};
        spec.plane = test::rigid_floor();
        spec.timestep_s = run_impact(spec).contact_time_estimate_s / 1000.0;
        const ImpactResult r = run_impact(spec);
        expect_no_energy_gain(spec, r, {0, 0, 1});
        if (e < 1.0) {
          EXPECT_LT(kinetic_energy(spec, &r.spheres, {0, 0, 1}, true), kinetic_energy(spec, nullptr, {0, 0, 1}, true));
        }
      }
    }
  }
}

TEST(ObliqueImpact, GrazingTwoSpheresNoEnergyGain) {
  const double R = 0.0025, mu = 0.3;
  for (double offset : {0.5, 0.9, 0.99, 0.999}) {  // impact parameter / (R1 + R2)
    SCOPED_TRACE("offset=" + std::to_string(offset));
    ImpactSpec spec;
    spec.contact = test::mindlin(1.0, mu);
    const double b = offset * 2.0 * R;
    spec.spheres = {test::sphere(R, kAluminaRho, kAluminaE, kAluminaNu, {-3 * R, b, 0}, {2.0, 0, 0}),
                    test::sphere(R, kAluminaRho, kAluminaE, kAluminaNu, {0, 0, 0}, {0, 0, 0})};
    const ImpactResult r = run_impact(spec);
    EXPECT_GT(r.max_overlap_m, 0.0);
    // The contact normal turns during a grazing pass; the sum is what must not grow.
    const double before = kinetic_energy(spec, nullptr, {1, 0, 0}, false) + kinetic_energy(spec, nullptr, {1, 0, 0}, true);
    const double after = kinetic_energy(spec, &r.spheres, {1, 0, 0}, false) + kinetic_energy(spec, &r.spheres, {1, 0, 0}, true);
    EXPECT_LE(after, before * (1.0 + 1e-5));
  }
}

}  // namespace
}  // namespace intrude

// Chung & Ooi (2011) tests 1-3: normal impacts against the Hertz analytic solution
// (tests/data/A1..A3, computed independently of this code).
#include <gtest/gtest.h>

#include <cmath>

#include "protocol/impact.hpp"
#include "test_support.hpp"

namespace intrude {
namespace {

using test::load_verification;

struct Expected {
  double dmax, fmax, tc;
};

void expect_elastic_impact(const ImpactResult& r, const Expected& e, const nlohmann::json& tol) {
  EXPECT_NEAR(r.max_overlap_m, e.dmax, tol["delta_max_rel"].get<double>() * e.dmax);
  EXPECT_NEAR(r.max_normal_force_N, e.fmax, tol["F_max_rel"].get<double>() * e.fmax);
  EXPECT_NEAR(r.contact_duration_s, e.tc, tol["t_c_rel"].get<double>() * e.tc);
  ASSERT_TRUE(r.normal_restitution.has_value());
  EXPECT_NEAR(*r.normal_restitution, 1.0, tol["e_abs"].get<double>());
  // The spec asks for dt <= t_c/50.
  EXPECT_LE(r.timestep_s, e.tc / 50.0);
}

Expected analytic(const nlohmann::json& a) { return {a["dmax"], a["Fmax"], a["tc"]}; }

TEST(ChungOoiTest1, TwoIdenticalSpheresHeadOn) {
  const auto data = load_verification("A1_chung_ooi_test1_two_spheres.json");
  for (const auto& [material, m] : data["cases"].items()) {
    for (const auto& [name, c] : m["cases"].items()) {
      SCOPED_TRACE(material + "/" + name);
      const double R = m["R"], v_rel = c["v_rel"];
      ImpactSpec spec;
      spec.contact = test::mindlin(1.0, 0.0);
      spec.spheres = {test::sphere(R, m["rho"], m["E"], m["nu"], {0, 0, -R}, {0, 0, 0.5 * v_rel}),
                      test::sphere(R, m["rho"], m["E"], m["nu"], {0, 0, R}, {0, 0, -0.5 * v_rel})};
      expect_elastic_impact(run_impact(spec), analytic(c["analytic"]), data["tolerance"]);
    }
  }
}

TEST(ChungOoiTest2, SphereOnPlane) {
  const auto data = load_verification("A2_chung_ooi_test2_sphere_plane.json");
  for (const auto& [name, c] : data["cases"].items()) {
    SCOPED_TRACE(name);
    const double R = c["R"], v = c["v"];
    ImpactSpec spec;
    spec.contact = test::mindlin(1.0, 0.0);
    spec.spheres = {test::sphere(R, c["rho"], c["E"], c["nu"], {0, 0, R}, {0, 0, -v})};
    spec.plane = test::rigid_floor();
    if (name.find("same_material") != std::string::npos) spec.plane->material = Material{c["E"], c["nu"]};
    const ImpactResult r = run_impact(spec);
    expect_elastic_impact(r, analytic(c["analytic"]), data["tolerance"]);
  }
}

ImpactSpec alumina_or_iron_on_plane(const nlohmann::json& m, double restitution) {
  const double R = m["R"], v = m["v"];
  ImpactSpec spec;
  spec.contact = test::mindlin(restitution, 0.0);
  spec.spheres = {test::sphere(R, m["rho"], m["E"], m["nu"], {0, 0, R}, {0, 0, -v})};
  spec.plane = test::rigid_floor();
  return spec;
}

TEST(ChungOoiTest3, ElasticReference) {
  const auto data = load_verification("A3_chung_ooi_test3_restitution.json");
  const auto tol = load_verification("A1_chung_ooi_test1_two_spheres.json")["tolerance"];
  for (const auto& [name, m] : data["elastic_reference"].items()) {
    SCOPED_TRACE(name);
    expect_elastic_impact(run_impact(alumina_or_iron_on_plane(m, 1.0)), analytic(m["analytic"]), tol);
  }
}

TEST(ChungOoiTest3, RestitutionOutEqualsIn) {
  const auto data = load_verification("A3_chung_ooi_test3_restitution.json");
  const double tol = data["expected"]["tol_abs"];
  for (const auto& [name, m] : data["elastic_reference"].items()) {
    for (double e : {0.2, 0.4, 0.6, 0.8, 1.0}) {
      SCOPED_TRACE(name + " e=" + std::to_string(e));
      const ImpactResult r = run_impact(alumina_or_iron_on_plane(m, e));
      ASSERT_TRUE(r.normal_restitution.has_value());
      EXPECT_NEAR(*r.normal_restitution, e, tol);
    }
  }
}

// Table B: restitution of a 2 mm grain on a rigid wall under the LAMMPS hertz/history dashpot,
// with and without the clip that forbids attraction.
TEST(DampingRestitution, HertzHistoryRows) {
  const auto data = load_verification("B_damping_restitution.json");
  const auto& setup = data["data"]["setup"];
  const double R = setup["R"], rho = setup["rho"], kn = setup["kn"];
  const double tol = data["tolerance"]["e_abs"];
  for (const auto& row : data["data"]["hertz_history_viscoelastic"]) {
    const double gamma_n = row["gamma_n"];
    for (const auto& [speed, key] : {std::pair{0.1, "v0.1"}, {1.0, "v1"}, {2.0, "v2"}}) {
      for (bool clip : {false, true}) {
        SCOPED_TRACE("gamma_n=" + std::to_string(gamma_n) + " v=" + std::to_string(speed) + (clip ? " clip" : " noclip"));
        ImpactSpec spec;
        spec.contact = test::hertz_history(kn, gamma_n, 0.0, clip);
        spec.spheres = {test::sphere(R, rho, 1e9, 0.3, {0, 0, R}, {0, 0, -speed})};
        spec.plane = test::rigid_floor();
        const ImpactResult r = run_impact(spec);
        const double expected = row[std::string("e_") + key + (clip ? "_clip" : "_noclip")];
        ASSERT_TRUE(r.normal_restitution.has_value());
        EXPECT_NEAR(*r.normal_restitution, expected, tol);
        EXPECT_LE(r.timestep_s, double(row[std::string("tc_") + key]) / 50.0);
      }
    }
  }
}

TEST(DampingRestitution, CalibratedRows) {
  const auto data = load_verification("B_damping_restitution.json");
  const auto& setup = data["data"]["setup"];
  const double R = setup["R"], rho = setup["rho"], kn = setup["kn"];
  const double tol = data["tolerance"]["e_abs"];
  // hertz-mindlin with E* chosen so that 4/3 E* = kn, as in the table's setup.
  const double poisson = 0.0, young = 0.75 * kn;
  for (const auto& row : data["data"]["tsuji_coeff_restitution"]) {
    const double e_in = row["e_input"];
    const auto& noclip = row["e_coeff_restitution_noclip"];
    const auto& clip = row["e_coeff_restitution_clip"];
    int k = 0;
    for (double speed : {0.1, 1.0, 2.0}) {
      for (bool no_attraction : {false, true}) {
        SCOPED_TRACE("e_in=" + std::to_string(e_in) + " v=" + std::to_string(speed) + (no_attraction ? " clip" : ""));
        ImpactSpec spec;
        spec.contact = test::mindlin(e_in, 0.0);
        spec.contact.no_attraction = no_attraction;
        spec.spheres = {test::sphere(R, rho, young, poisson, {0, 0, R}, {0, 0, -speed})};
        spec.plane = test::rigid_floor();
        const ImpactResult r = run_impact(spec);
        ASSERT_TRUE(r.normal_restitution.has_value());
        EXPECT_NEAR(*r.normal_restitution, double((no_attraction ? clip : noclip)[k]), tol);
        if (!no_attraction) {
          EXPECT_NEAR(*r.normal_restitution, e_in, tol);
        }
      }
      ++k;
    }
  }
}

}  // namespace
}  // namespace intrude

// Verification section C (tests/data/C_rest_and_incline.json, spec section C): a sphere at rest
// on a plane and on an identical sphere (static Hertz overlap), a sphere on an incline (rolling
// without slip or slipping, analytic accelerations) and slip-to-roll on a flat plane.
//
// Every expected value is either read from the JSON or computed from the analytic formulas the
// spec states; none is taken from the engine's own output.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <numbers>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "contact/hertz_history.hpp"
#include "contact/law_table.hpp"
#include "engine/engine.hpp"

namespace intrude {
namespace {

using Json = nlohmann::json;
using Eng = Engine<HertzHistoryLaw>;

Json load_case() {
  std::ifstream in(std::string(INTRUDE_TEST_DATA_DIR) + "/C_rest_and_incline.json");
  EXPECT_TRUE(in.good()) << "cannot open C_rest_and_incline.json";
  return Json::parse(in);
}

struct SphereConstants {
  double radius, density, mass, g, kn;
};

SphereConstants constants(const Json& eq) {
  return {eq.at("R").get<double>(), eq.at("rho").get<double>(), eq.at("m").get<double>(),
          eq.at("g").get<double>(), eq.at("kn").get<double>()};
}

double kinetic_energy(const Particles& p) {
  double ke = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    ke += 0.5 * p.mass[i] * norm2(p.velocity(i));
    ke += 0.5 / p.inv_inertia[i] * norm2(p.angular_velocity(i));
  }
  return ke;
}

// Least-squares slope of y(t).
double fit_slope(const std::vector<double>& t, const std::vector<double>& y) {
  const double n = static_cast<double>(t.size());
  double st = 0.0, sy = 0.0;
  for (std::size_t k = 0; k < t.size(); ++k) { st += t[k]; sy += y[k]; }
  const double mt = st / n, my = sy / n;
  double num = 0.0, den = 0.0;
  for (std::size_t k = 0; k < t.size(); ++k) {
    num += (t[k] - mt) * (y[k] - my);
    den += (t[k] - mt) * (t[k] - mt);
  }
  return num / den;
}

TEST(RestAndIncline, JsonMatchesStatedFormula) {
  // Guards against misreading the data file: the tabulated overlaps follow
  // delta = (m g / (kn sqrt(R*)))^(2/3) with R* = R (wall) and R/2 (identical sphere).
  const Json eq = load_case().at("equilibrium");
  const SphereConstants c = constants(eq);
  EXPECT_NEAR(c.mass, 4.0 / 3.0 * std::numbers::pi * std::pow(c.radius, 3) * c.density, 1e-18);
  const double wall = std::pow(c.mass * c.g / (c.kn * std::sqrt(c.radius)), 2.0 / 3.0);
  const double pair = std::pow(c.mass * c.g / (c.kn * std::sqrt(c.radius / 2)), 2.0 / 3.0);
  EXPECT_NEAR(eq.at("delta_eq_wall").get<double>() / wall, 1.0, 1e-12);
  EXPECT_NEAR(eq.at("delta_eq_on_identical_sphere").get<double>() / pair, 1.0, 1e-12);
}

// Runs until the total kinetic energy is below 1e-12 m g R (the JSON's settling criterion) and
// stays below it for 2000 consecutive steps (several normal-oscillation periods, about 0.26 ms
// each), so that a velocity zero at a turning point of a still-ringing contact does not count.
void settle(Eng& engine, const SphereConstants& c, std::uint64_t max_steps) {
  const double threshold = 1e-12 * c.mass * c.g * c.radius;
  std::uint64_t s = 0, quiet = 0;
  for (; s < max_steps && quiet < 2000; ++s) {
    engine.step();
    quiet = kinetic_energy(engine.particles()) < threshold ? quiet + 1 : 0;
  }
  ASSERT_EQ(quiet, 2000u) << "did not settle: KE = " << kinetic_energy(engine.particles());
}

TEST(RestAndIncline, SphereRestingOnWall) {
  const Json eq = load_case().at("equilibrium");
  const SphereConstants c = constants(eq);
  const double tol = eq.at("tol_rel").get<double>();
  const double r = c.radius;

  Particles p;
  p.add({{0.0, 0.0, r}, {}, {}, r, c.density, 0});  // just touching the floor
  const HertzHistoryLaw law{c.kn, 2.0 / 7.0 * c.kn, 3e8, 1.5e8, 0.5, false};
  std::vector<Body> bodies{Body::plane({0.0, 0.0, 0.0}, {0.0, 0.0, 1.0})};
  const Domain domain{{-5 * r, -5 * r, -r}, {5 * r, 5 * r, 10 * r}, {false, false, false}};
  EngineSettings settings;
  settings.timestep_s = 1e-6;
  settings.gravity = {0.0, 0.0, -c.g};
  Eng engine(std::move(p), domain, bodies, LawTable<HertzHistoryLaw>::uniform(law, 1), settings);
  settle(engine, c, 200000);

  const double overlap = r - engine.particles().z[0];
  const double expected = eq.at("delta_eq_wall").get<double>();
  EXPECT_NEAR(overlap / expected, 1.0, tol) << "overlap " << overlap << " expected " << expected;
  // The wall carries the weight.
  EXPECT_NEAR(engine.body_loads()[0].force.z / (-c.mass * c.g), 1.0, tol);
}

TEST(RestAndIncline, SphereRestingOnIdenticalSphere) {
  const Json eq = load_case().at("equilibrium");
  const SphereConstants c = constants(eq);
  const double tol = eq.at("tol_rel").get<double>();
  const double r = c.radius;

  // A vertical stack of two on the floor: the upper contact carries m g, the floor 2 m g.
  Particles p;
  p.add({{0.0, 0.0, r}, {}, {}, r, c.density, 0});
  p.add({{0.0, 0.0, 3 * r}, {}, {}, r, c.density, 0});
  const HertzHistoryLaw law{c.kn, 2.0 / 7.0 * c.kn, 3e8, 1.5e8, 0.5, false};
  std::vector<Body> bodies{Body::plane({0.0, 0.0, 0.0}, {0.0, 0.0, 1.0})};
  const Domain domain{{-5 * r, -5 * r, -r}, {5 * r, 5 * r, 10 * r}, {false, false, false}};
  EngineSettings settings;
  settings.timestep_s = 1e-6;
  settings.gravity = {0.0, 0.0, -c.g};
  Eng engine(std::move(p), domain, bodies, LawTable<HertzHistoryLaw>::uniform(law, 1), settings);
  settle(engine, c, 400000);

  const Particles& q = engine.particles();
  const std::size_t lower = q.index_of(0), upper = q.index_of(1);
  const double pair_overlap = 2 * r - (q.z[upper] - q.z[lower]);
  const double expected = eq.at("delta_eq_on_identical_sphere").get<double>();
  EXPECT_NEAR(pair_overlap / expected, 1.0, tol) << "overlap " << pair_overlap << " expected " << expected;
  // The floor carries 2 m g: its overlap is (2 m g / (kn sqrt R))^(2/3) = 2^(2/3) delta_eq_wall.
  const double wall_overlap = r - q.z[lower];
  const double expected_wall = std::pow(2.0, 2.0 / 3.0) * eq.at("delta_eq_wall").get<double>();
  EXPECT_NEAR(wall_overlap / expected_wall, 1.0, tol);
}

struct InclineResult {
  double a_com, angular_acc;
  double friction;  // mean force the sphere exerts on the plane along the slope, N
};

// A sphere released at rest touching a plane tilted by theta about y (normal
// (-sin, 0, cos)); gravity along -z. Accelerations from linear fits of the velocity along the
// slope and of the spin about the rolling axis over [t_fit_begin, t_end]; the friction force is
// the plane's load along the slope averaged over the same window.
InclineResult run_incline(const SphereConstants& c, double mu, double theta, double t_fit_begin, double t_end) {
  const double r = c.radius;
  const Vec3 n{-std::sin(theta), 0.0, std::cos(theta)};
  const Vec3 downhill{-std::cos(theta), 0.0, -std::sin(theta)};
  const Vec3 roll_axis = cross(n, downhill);  // rolling without slip: w = (v . s) / R about this

  Particles p;
  p.add({n * r, {}, {}, r, c.density, 0});
  const double gamma_n = 3e8;
  const HertzHistoryLaw law{c.kn, 2.0 / 7.0 * c.kn, gamma_n, gamma_n / 2, mu, false};
  std::vector<Body> bodies{Body::plane({0.0, 0.0, 0.0}, n)};
  const Domain domain{{-10 * r, -10 * r, -10 * r}, {10 * r, 10 * r, 10 * r}, {false, false, false}};
  EngineSettings settings;
  settings.timestep_s = 1e-6;
  settings.gravity = {0.0, 0.0, -c.g};
  Eng engine(std::move(p), domain, bodies, LawTable<HertzHistoryLaw>::uniform(law, 1), settings);

  std::vector<double> t, v, w;
  double friction_sum = 0.0;
  const auto steps = static_cast<std::uint64_t>(std::llround(t_end / settings.timestep_s));
  for (std::uint64_t s = 0; s < steps; ++s) {
    engine.step();
    if (engine.time() < t_fit_begin) continue;
    t.push_back(engine.time());
    v.push_back(dot(engine.particles().velocity(0), downhill));
    w.push_back(dot(engine.particles().angular_velocity(0), roll_axis));
    friction_sum += dot(engine.body_loads()[0].force, downhill);
  }
  return {fit_slope(t, v), fit_slope(t, w), friction_sum / static_cast<double>(t.size())};
}

TEST(RestAndIncline, InclineAccelerationsMatchRollAndSlipRule) {
  const Json data = load_case();
  const SphereConstants c = constants(data.at("equilibrium"));
  const Json& incline = data.at("incline");
  const double tol = incline.at("tol_rel").get<double>();
  for (const Json& row : incline.at("rows")) {
    const double mu = row.at("mu").get<double>();
    const double theta_deg = row.at("theta_deg").get<double>();
    const double theta = theta_deg * std::numbers::pi / 180.0;
    // Independent restatement of the rule, to catch a misread row.
    const bool rolls = std::tan(theta) <= 3.5 * mu;
    ASSERT_EQ(rolls, row.at("regime").get<std::string>() == "roll_no_slip");

    const InclineResult res = run_incline(c, mu, theta, 6e-3, 16e-3);
    const double a = row.at("a_com").get<double>();
    const double alpha = row.at("angular_acc").get<double>();
    EXPECT_NEAR(res.a_com / a, 1.0, tol) << "mu " << mu << " theta " << theta_deg << ": a = " << res.a_com
                                         << " expected " << a;
    EXPECT_NEAR(res.angular_acc / alpha, 1.0, tol)
        << "mu " << mu << " theta " << theta_deg << ": alpha = " << res.angular_acc << " expected " << alpha;
    // Friction on the sphere points uphill, so the plane is pulled downhill by it.
    const double friction = row.at("friction_force_over_mg").get<double>() * c.mass * c.g;
    EXPECT_NEAR(res.friction / friction, 1.0, tol)
        << "mu " << mu << " theta " << theta_deg << ": friction = " << res.friction << " expected " << friction;
  }
}

TEST(RestAndIncline, SlipToRollOnFlatPlane) {
  const Json data = load_case();
  const SphereConstants c = constants(data.at("equilibrium"));
  const double tol = data.at("slip_to_roll_flat").at("tol_rel").get<double>();
  const double r = c.radius, mu = 0.3, v0 = 1.0;
  const double t_star = 2.0 * v0 / (7.0 * mu * c.g);
  // Start at the static overlap (analytic) so that the normal force starts near m g.
  const double delta_eq = std::pow(c.mass * c.g / (c.kn * std::sqrt(r)), 2.0 / 3.0);

  Particles p;
  p.add({{0.0, 0.0, r - delta_eq}, {v0, 0.0, 0.0}, {}, r, c.density, 0});
  const double gamma_n = 3e8;
  const HertzHistoryLaw law{c.kn, 2.0 / 7.0 * c.kn, gamma_n, gamma_n / 2, mu, false};
  std::vector<Body> bodies{Body::plane({0.0, 0.0, 0.0}, {0.0, 0.0, 1.0})};
  const Domain domain{{-5 * r, -5 * r, -r}, {5 * r, 5 * r, 5 * r}, {true, true, false}};
  EngineSettings settings;
  settings.timestep_s = 1e-6;
  settings.gravity = {0.0, 0.0, -c.g};
  Eng engine(std::move(p), domain, bodies, LawTable<HertzHistoryLaw>::uniform(law, 1), settings);

  // Slip velocity of the contact point: v_x - R w_y (positive while sliding forwards).
  double t_roll = -1.0;
  const auto steps = static_cast<std::uint64_t>(std::llround(1.3 * t_star / settings.timestep_s));
  for (std::uint64_t s = 0; s < steps; ++s) {
    engine.step();
    const Particles& q = engine.particles();
    const double slip = q.motion[0].vx - r * q.motion[0].wy;
    if (t_roll < 0.0 && slip < 1e-3 * v0) t_roll = engine.time();
  }
  ASSERT_GT(t_roll, 0.0) << "never started rolling";
  EXPECT_NEAR(t_roll / t_star, 1.0, 0.02) << "t_roll " << t_roll << " t* " << t_star;

  const Particles& q = engine.particles();
  EXPECT_NEAR(q.motion[0].vx / (5.0 / 7.0 * v0), 1.0, tol);
  EXPECT_NEAR(q.motion[0].wy * r / q.motion[0].vx, 1.0, tol);
  EXPECT_NEAR(q.motion[0].wy / (5.0 / 7.0 * v0 / r), 1.0, tol);
}

}  // namespace
}  // namespace intrude

// Verification section D (tests/data/D_energy_conservation.json, spec section D): 64 elastic,
// frictionless Hertz spheres in a periodic cube. Velocity Verlet must keep the total energy
// within the spec's bound at dt = t_c/50, conserve momentum to round-off, and show second-order
// convergence of the energy error in dt.
//
// The energy is computed here from positions and velocities (minimum-image pair distances),
// not from the engine's contact records: E = sum 1/2 m v^2 + 1/2 I w^2
// + sum over touching pairs 2/5 kn sqrt(R*) delta^(5/2).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <numbers>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "contact/hertz_history.hpp"
#include "contact/law_table.hpp"
#include "contact/materials.hpp"
#include "core/rng.hpp"
#include "engine/engine.hpp"

namespace intrude {
namespace {

using Json = nlohmann::json;
using Eng = Engine<HertzHistoryLaw>;

constexpr int n_grains = 64;
constexpr double radius = 1e-3;
constexpr double density = 3000.0;
constexpr double kn = 1e9;
constexpr double packing_fraction = 0.2;
constexpr double rms_speed = 1.0;

Json load_case() {
  std::ifstream in(std::string(INTRUDE_TEST_DATA_DIR) + "/D_energy_conservation.json");
  EXPECT_TRUE(in.good()) << "cannot open D_energy_conservation.json";
  return Json::parse(in);
}

struct Gas {
  Particles particles;
  Domain domain;
  double max_speed = 0.0;
};

// Random non-overlapping positions (sequential addition with minimum image), Gaussian
// velocities shifted to zero total momentum and scaled to the rms speed.
Gas make_gas(std::uint64_t seed) {
  const double grain_volume = 4.0 / 3.0 * std::numbers::pi * radius * radius * radius;
  const double side = std::cbrt(n_grains * grain_volume / packing_fraction);
  Gas s;
  s.domain = {{0.0, 0.0, 0.0}, {side, side, side}, {true, true, true}};
  Rng rng(seed);
  std::vector<Vec3> pos;
  while (pos.size() < static_cast<std::size_t>(n_grains)) {
    const Vec3 trial{rng.uniform(0.0, side), rng.uniform(0.0, side), rng.uniform(0.0, side)};
    bool free = true;
    for (const Vec3& q : pos) free = free && norm2(s.domain.displacement(trial, q)) > 4.0 * radius * radius;
    if (free) pos.push_back(trial);
  }
  std::vector<Vec3> vel(n_grains);
  Vec3 mean;
  for (Vec3& v : vel) {
    v = {rng.normal(), rng.normal(), rng.normal()};
    mean += v;
  }
  mean *= 1.0 / n_grains;
  double sum2 = 0.0;
  for (Vec3& v : vel) {
    v -= mean;
    sum2 += norm2(v);
  }
  const double scale = rms_speed / std::sqrt(sum2 / n_grains);
  for (int i = 0; i < n_grains; ++i) {
    vel[i] *= scale;
    s.max_speed = std::max(s.max_speed, norm(vel[i]));
    s.particles.add({pos[i], vel[i], {}, radius, density, 0});
  }
  return s;
}

double total_energy(const Particles& p, const Domain& domain, std::uint64_t* touching = nullptr) {
  double e = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    e += 0.5 * p.mass[i] * norm2(p.velocity(i)) + 0.5 / p.inv_inertia[i] * norm2(p.angular_velocity(i));
  }
  for (std::size_t i = 0; i < p.size(); ++i) {
    for (std::size_t j = i + 1; j < p.size(); ++j) {
      const double r = norm(domain.displacement(p.position(i), p.position(j)));
      const double delta = p.radius[i] + p.radius[j] - r;
      if (delta <= 0.0) continue;
      if (touching) ++*touching;
      const double r_eff = p.radius[i] * p.radius[j] / (p.radius[i] + p.radius[j]);
      e += 0.4 * kn * std::sqrt(r_eff) * std::pow(delta, 2.5);
    }
  }
  return e;
}

Vec3 total_momentum(const Particles& p) {
  Vec3 m;
  for (std::size_t i = 0; i < p.size(); ++i) m += p.velocity(i) * p.mass[i];
  return m;
}

struct RunResult {
  double max_rel_dev = 0.0;
  double final_rel = 0.0;
  double max_momentum_change = 0.0;  // relative to sum m |v| at t = 0
  std::uint64_t contact_steps = 0;   // touching pairs summed over every 64th step
};

RunResult run(double dt, double duration, std::uint64_t seed) {
  Gas s = make_gas(seed);
  const HertzHistoryLaw law{kn, 0.0, 0.0, 0.0, 0.0, false};
  EngineSettings settings;
  settings.timestep_s = dt;
  settings.gravity = {};
  const Domain domain = s.domain;
  double momentum_scale = 0.0;
  for (std::size_t i = 0; i < s.particles.size(); ++i) momentum_scale += s.particles.mass[i] * norm(s.particles.velocity(i));
  const double e0 = total_energy(s.particles, domain);
  const Vec3 p0 = total_momentum(s.particles);
  Eng engine(std::move(s.particles), domain, {}, LawTable<HertzHistoryLaw>::uniform(law, 0), settings);

  RunResult r;
  const auto steps = static_cast<std::uint64_t>(std::llround(duration / dt));
  for (std::uint64_t k = 0; k < steps; ++k) {
    engine.step();
    const double dev = total_energy(engine.particles(), domain, k % 64 == 0 ? &r.contact_steps : nullptr) / e0 - 1.0;
    r.max_rel_dev = std::max(r.max_rel_dev, std::fabs(dev));
    r.final_rel = dev;
    if (k % 64 == 0) {
      r.max_momentum_change =
          std::max(r.max_momentum_change, norm(total_momentum(engine.particles()) - p0) / momentum_scale);
    }
  }
  r.max_momentum_change = std::max(r.max_momentum_change, norm(total_momentum(engine.particles()) - p0) / momentum_scale);
  return r;
}

std::string sci(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3e", v);
  return buf;
}

class EnergyConservation : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const Json data = load_case();
    const Gas s = make_gas(seed);
    const double grain_mass = s.particles.mass[0];
    // JSON t_c definition: Hertz t_c at the largest initial relative speed, 2 max|v_i|.
    tc_ = hertz_contact_time(kn, radius / 2, grain_mass / 2, 2.0 * s.max_speed);
    // Same duration as the reference (3000 t_c, "~60 collisions/particle").
    duration_ = data.at("observed").at("50").at("T").get<double>() / data.at("observed").at("50").at("tc").get<double>() * tc_;
  }
  // Runs are made on first use and shared by the tests of one process (ctest runs each test
  // in its own process, so a test only pays for the time steps it needs).
  static const RunResult& result(int div) {
    auto it = results_.find(div);
    if (it == results_.end()) it = results_.emplace(div, run(tc_ / div, duration_, seed)).first;
    return it->second;
  }
  static constexpr std::uint64_t seed = 20240611;
  static inline double tc_ = 0.0, duration_ = 0.0;
  static inline std::map<int, RunResult> results_;
};

TEST_F(EnergyConservation, SetupMatchesSpec) {
  const Gas s = make_gas(seed);
  double sum2 = 0.0;
  Vec3 momentum;
  for (std::size_t i = 0; i < s.particles.size(); ++i) {
    sum2 += norm2(s.particles.velocity(i));
    momentum += s.particles.velocity(i) * s.particles.mass[i];
  }
  EXPECT_NEAR(std::sqrt(sum2 / n_grains), rms_speed, 1e-12);
  EXPECT_LT(norm(momentum), 1e-18);
  const double phi = n_grains * 4.0 / 3.0 * std::numbers::pi * std::pow(radius, 3) /
                     (s.domain.length().x * s.domain.length().y * s.domain.length().z);
  EXPECT_NEAR(phi, packing_fraction, 1e-12);
  EXPECT_NEAR(duration_ / tc_, 3000.0, 1.0);
  // The run must actually be collisional: the reference saw ~4000 collisions. Contacts are
  // sampled every 64 steps and one lasts about t_c = 50 steps, so collisions ~ samples * 64/50.
  const double collisions = static_cast<double>(result(50).contact_steps) * 64.0 / 50.0;
  RecordProperty("approx_collisions_tc50", sci(collisions));
  const double reference = load_case().at("observed").at("50").at("approx_collisions").get<double>();
  EXPECT_GT(collisions, 0.5 * reference);
  EXPECT_LT(collisions, 2.0 * reference);
}

TEST_F(EnergyConservation, DriftBoundAtTcOver50) {
  const Json expected = load_case().at("expected");
  const RunResult& r = result(50);
  RecordProperty("tc", sci(tc_));
  RecordProperty("max_rel_dev_tc50", sci(r.max_rel_dev));
  RecordProperty("final_rel_tc50", sci(r.final_rel));
  EXPECT_LT(r.max_rel_dev, expected.at("bound_max_rel_dev").get<double>());
  EXPECT_LT(r.max_rel_dev, expected.at("strict_bound").get<double>());
}

TEST_F(EnergyConservation, MomentumConserved) {
  for (int div : {25, 50, 100}) {
    const RunResult& r = result(div);
    RecordProperty("momentum_change_tc" + std::to_string(div), sci(r.max_momentum_change));
    EXPECT_LT(r.max_momentum_change, 1e-12) << "dt = t_c/" << div;
  }
}

TEST_F(EnergyConservation, SecondOrderInTimestep) {
  const double e25 = result(25).max_rel_dev, e50 = result(50).max_rel_dev,
               e100 = result(100).max_rel_dev;
  RecordProperty("max_rel_dev_tc25", sci(e25));
  RecordProperty("max_rel_dev_tc100", sci(e100));
  // Second order: halving dt should cut the error by ~4x. The maximum over a chaotic run is a
  // statistic, not a clean truncation error, so the criterion is "clearly more than first
  // order": a ratio above 2.8 (a first-order method would give 2).
  EXPECT_GT(e50 / e100, 2.8) << "t_c/50: " << e50 << ", t_c/100: " << e100;
  EXPECT_GT(e25 / e50, 2.8) << "t_c/25: " << e25 << ", t_c/50: " << e50;
}

}  // namespace
}  // namespace intrude

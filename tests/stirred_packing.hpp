#pragma once
// The stirred packing the decomposed engine is checked on (tests/decomposed_engine_test.cpp over
// virtual ranks, tests/mpi/ over MPI ranks): a simple cubic packing of nx x nx x layers grains on
// a floor in a periodic box, overlapping by about 2 um, stirred, with a free ball falling onto it
// where the cuts meet; and the grains' and bodies' state as bits.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <random>
#include <vector>

#include "contact/hertz_history.hpp"
#include "engine/engine.hpp"

namespace intrude::stirred_packing {

constexpr int kSteps = 2000;

struct GrainState {
  double x, y, z;
  GrainMotion motion;
  GrainLoad load;
};

constexpr double kSpacing = 1.998e-3;

// The box, the law and the settings around given grains and bodies (a checkpoint's, say).
inline Engine<HertzHistoryLaw> packing_engine(Particles p, std::vector<Body> bodies, int threads, int nx) {
  const Domain d{{0.0, 0.0, 0.0}, {nx * kSpacing, nx * kSpacing, 0.05}, {true, true, false}};
  EngineSettings settings;
  settings.timestep_s = 1e-6;
  settings.gravity = {0.0, 0.0, -9.81};
  settings.skin_m = 4e-4;
  settings.threads = threads;
  const HertzHistoryLaw law{1e9, 2.0 / 7.0 * 1e9, 3e8, 1.5e8, 0.3, false};
  return Engine<HertzHistoryLaw>(std::move(p), d, std::move(bodies), LawTable<HertzHistoryLaw>::uniform(law, 2), settings);
}

// nx x nx x layers grains; a rank runs threads of its own only above 2,048 grains.
inline Engine<HertzHistoryLaw> colliding_grains(int threads, int nx, int layers) {
  std::mt19937_64 rng(30);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Particles p;
  // A simple cubic packing whose neighbours overlap by about 2 um: six contacts a grain, so
  // that the order of each grain's sum shows in its bits; stirred, so that grains cross
  // between ranks and the lists are rebuilt.
  const double spacing = kSpacing;
  for (int k = 0; k < layers; ++k) {
    for (int j = 0; j < nx; ++j) {
      for (int i = 0; i < nx; ++i) {
        GrainInit g;
        // rows on the periodic seams and on the cuts at half the box, to within the 2 um jitter
        g.position = {i * spacing + 2e-6 * u(rng), j * spacing + 2e-6 * u(rng), 1e-3 + k * spacing};
        g.velocity = {0.3 * u(rng), 0.3 * u(rng), 0.3 * u(rng)};
        g.angular_velocity = {50.0 * u(rng), 50.0 * u(rng), 50.0 * u(rng)};
        g.radius = 1e-3 * (1.0 + 0.002 * u(rng));
        g.density = 3000.0;
        p.add(g);
      }
    }
  }
  // A free ball falls onto the packing where the cuts meet, so that its load comes from the
  // grains of several ranks.
  const double top_m = 1e-3 + (layers - 1) * spacing + 1e-3;
  Body ball = Body::solid_sphere({(nx / 2 + 0.5) * spacing, (nx / 2 + 0.5) * spacing, top_m + 0.0032}, 0.003);
  ball.dynamics.mass_kg = 50.0 * 3000.0 * 4.0 / 3.0 * M_PI * 1e-9;
  ball.dynamics.inertia_kg_m2 = 0.4 * ball.dynamics.mass_kg * 0.003 * 0.003;
  ball.dynamics.guided = 0;
  ball.velocity = {0.05, 0.0, -1.0};
  return packing_engine(std::move(p), {Body::plane({0.0, 0.0, 0.0}, {0.0, 0.0, 1.0}), ball}, threads, nx);
}

inline std::map<GrainId, GrainState> own_grains(const Engine<HertzHistoryLaw>& e) {
  std::map<GrainId, GrainState> out;
  const Particles& p = e.particles();
  for (const auto& [begin, end] : e.own_grain_ranges()) {
    for (std::size_t i = begin; i < end; ++i) out[p.id[i]] = {p.x[i], p.y[i], p.z[i], p.motion[i], p.load[i]};
  }
  return out;
}

inline bool same_bits(const GrainState& a, const GrainState& b) {
  const double ua[] = {a.x, a.y, a.z, a.motion.vx, a.motion.vy, a.motion.vz, a.motion.wx, a.motion.wy, a.motion.wz,
                       a.load.fx, a.load.fy, a.load.fz, a.load.tx, a.load.ty, a.load.tz};
  const double ub[] = {b.x, b.y, b.z, b.motion.vx, b.motion.vy, b.motion.vz, b.motion.wx, b.motion.wy, b.motion.wz,
                       b.load.fx, b.load.fy, b.load.fz, b.load.tx, b.load.ty, b.load.tz};
  return std::memcmp(ua, ub, sizeof ua) == 0;
}

// The free ball's state and both bodies' loads, as bits.
inline std::vector<double> bodies_state(const Engine<HertzHistoryLaw>& e) {
  const Body& b = e.bodies()[1];
  std::vector<double> v{b.origin.x, b.origin.y, b.origin.z, b.velocity.x, b.velocity.y, b.velocity.z,
                        b.angular_velocity.x, b.angular_velocity.y, b.angular_velocity.z};
  for (const BodyLoad& l : e.body_loads()) {
    for (double x : {l.force.x, l.force.y, l.force.z, l.torque.x, l.torque.y, l.torque.z, static_cast<double>(l.contacts)}) v.push_back(x);
  }
  return v;
}

}  // namespace intrude::stirred_packing

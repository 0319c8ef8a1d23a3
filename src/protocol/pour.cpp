#include "protocol/pour.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "core/error.hpp"
#include "core/rng.hpp"
#include "engine/engine.hpp"
#include "protocol/laws.hpp"
#include "protocol/scenario_physics.hpp"

namespace intrude {

double mean_grain_volume_m3(const GrainSpec& g) {
  // Uniform radius in [a, b]: <r^3> = (b^4 - a^4) / (4 (b - a)).
  const double r = 0.5 * g.diameter_m, a = r * (1.0 - 0.5 * g.polydispersity), b = r * (1.0 + 0.5 * g.polydispersity);
  const double mean_cubed = b > a ? (std::pow(b, 4) - std::pow(a, 4)) / (4.0 * (b - a)) : r * r * r;
  return 4.0 / 3.0 * M_PI * mean_cubed;
}

std::size_t bed_grain_count(const Scenario& s) {
  const double area = cross_section_m2(s.container);
  return static_cast<std::size_t>(
      std::llround(s.preparation.guess_packing * area * s.preparation.bed_height_m / mean_grain_volume_m3(s.grains)));
}

double draw_grain_radius(const GrainSpec& g, Rng& rng) {
  return 0.5 * g.diameter_m * (1.0 + g.polydispersity * (rng.uniform() - 0.5));
}

Container make_container(const Scenario& s) {
  const ContainerSpec& c = s.container;
  Container out;
  out.walls.push_back(Body::plane({0, 0, 0}, {0, 0, 1}));
  if (c.shape == ContainerShape::box) {
    const double hx = 0.5 * c.length_x_m, hy = 0.5 * c.length_y_m;
    out.domain = {{-hx, -hy, 0.0}, {hx, hy, c.height_m}, {c.periodic, c.periodic, false}};
    if (!c.periodic) {
      out.walls.push_back(Body::plane({-hx, 0, 0}, {1, 0, 0}));
      out.walls.push_back(Body::plane({hx, 0, 0}, {-1, 0, 0}));
      out.walls.push_back(Body::plane({0, -hy, 0}, {0, 1, 0}));
      out.walls.push_back(Body::plane({0, hy, 0}, {0, -1, 0}));
    }
  } else {
    const double r = 0.5 * c.diameter_m;
    out.domain = {{-r, -r, 0.0}, {r, r, c.height_m}, {false, false, false}};
    out.walls.push_back(Body::cylinder_inside({0, 0, 0}, {0, 0, 1}, r));
  }
  return out;
}

Particles loose_fill(const Scenario& s, const Container& container) {
  const GrainSpec& g = s.grains;
  const double r_mean = 0.5 * g.diameter_m;
  const double r_max = r_mean * (1.0 + 0.5 * g.polydispersity);
  const double grain_volume = mean_grain_volume_m3(g);
  const std::size_t n_grains = bed_grain_count(s);
  const double spacing = std::max(std::cbrt(grain_volume / s.preparation.insertion_packing), 2.0 * r_max * 1.02);
  const double jitter = 0.5 * (spacing - 2.0 * r_max);

  // Lattice sites inside the container, bottom layer first.
  const Domain& d = container.domain;
  const bool walls_x = !(s.container.shape == ContainerShape::box && s.container.periodic);
  const double margin = walls_x ? r_max + jitter : 0.0;
  const int nx = static_cast<int>(std::floor((d.hi.x - d.lo.x - 2.0 * margin) / spacing));
  const int ny = static_cast<int>(std::floor((d.hi.y - d.lo.y - 2.0 * margin) / spacing));
  std::vector<Vec3> sites;
  for (int iz = 0; sites.size() < n_grains; ++iz) {
    const double z = r_max + jitter + iz * spacing;
    if (z + r_max > d.hi.z) {
      throw InputError("container.height", fmt::format("{:g}", d.hi.z),
                       fmt::format("too low to hold {} grains at insertion_packing {:g}", n_grains, s.preparation.insertion_packing));
    }
    for (int ix = 0; ix < nx && sites.size() < n_grains; ++ix) {
      for (int iy = 0; iy < ny && sites.size() < n_grains; ++iy) {
        const Vec3 p{d.lo.x + margin + (ix + 0.5) * spacing, d.lo.y + margin + (iy + 0.5) * spacing, z};
        if (s.container.shape == ContainerShape::cylinder &&
            std::hypot(p.x, p.y) > 0.5 * s.container.diameter_m - r_max - jitter) {
          continue;
        }
        sites.push_back(p);
      }
    }
    if (iz > 100000) throw InputError("container", "(too narrow)", "no lattice site fits between the walls");
  }

  Rng rng(s.seed);
  Particles p;
  for (const Vec3& site : sites) {
    const double r = draw_grain_radius(g, rng);
    const Vec3 offset{jitter * (2.0 * rng.uniform() - 1.0), jitter * (2.0 * rng.uniform() - 1.0),
                      jitter * (2.0 * rng.uniform() - 1.0)};
    p.add({site + offset, {}, {}, r, g.density_kg_m3, 0});
  }
  return p;
}

BedProfile measure_bed(const Particles& p, double area, double mean_diameter) {
  const double dz = 0.1 * mean_diameter;
  double top = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) top = std::max(top, p.z[i] + p.radius[i]);
  const std::size_t n_bins = static_cast<std::size_t>(top / dz) + 1;
  std::vector<double> volume(n_bins, 0.0);
  // Volume of a sphere of radius r below height h above its bottom.
  auto cap = [](double r, double h) {
    h = std::clamp(h, 0.0, 2.0 * r);
    return M_PI * h * h * (3.0 * r - h) / 3.0;
  };
  double total = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double r = p.radius[i], bottom = p.z[i] - r;
    total += 4.0 / 3.0 * M_PI * r * r * r;
    const auto b0 = static_cast<std::size_t>(std::max(0.0, std::floor(bottom / dz)));
    const auto b1 = std::min(n_bins - 1, static_cast<std::size_t>(std::max(0.0, std::floor((bottom + 2 * r) / dz))));
    for (std::size_t b = b0; b <= b1; ++b) {
      const double lo = static_cast<double>(b) * dz;
      volume[b] += cap(r, lo + dz - bottom) - cap(r, lo - bottom);
    }
  }
  std::vector<double> phi(n_bins);
  for (std::size_t b = 0; b < n_bins; ++b) phi[b] = volume[b] / (area * dz);
  const double height_guess = total / (area * 0.6);
  double bulk_lo = 3.0 * mean_diameter, bulk_hi = height_guess - 3.0 * mean_diameter;
  if (bulk_hi - bulk_lo < mean_diameter) {  // a bed too shallow for that: its middle half
    bulk_lo = 0.25 * height_guess;
    bulk_hi = 0.75 * height_guess;
  }
  double sum = 0.0;
  int count = 0;
  for (std::size_t b = 0; b < n_bins; ++b) {
    const double zc = (static_cast<double>(b) + 0.5) * dz;
    if (zc >= bulk_lo && zc <= bulk_hi) { sum += phi[b]; ++count; }
  }
  const double phi_bulk = count > 0 ? sum / count : 0.0;
  // Layering near the floor makes neighbouring slices correlated: blocks of one diameter.
  std::vector<double> blocks;
  for (double lo = bulk_lo; lo + mean_diameter <= bulk_hi; lo += mean_diameter) {
    double block_sum = 0.0;
    int block_count = 0;
    for (std::size_t b = 0; b < n_bins; ++b) {
      const double zc = (static_cast<double>(b) + 0.5) * dz;
      if (zc >= lo && zc < lo + mean_diameter) { block_sum += phi[b]; ++block_count; }
    }
    if (block_count > 0) blocks.push_back(block_sum / block_count);
  }
  double block_var = 0.0;
  for (double v : blocks) block_var += (v - phi_bulk) * (v - phi_bulk);
  const double phi_uncertainty =
      blocks.size() > 1 ? std::sqrt(block_var / static_cast<double>(blocks.size() - 1) / static_cast<double>(blocks.size())) : 0.0;
  double surface = 0.0;
  for (std::size_t b = n_bins - 1; b > 0; --b) {
    if (phi[b] >= 0.5 * phi_bulk) {
      const double next = b + 1 < n_bins ? phi[b + 1] : 0.0;
      const double zc = (static_cast<double>(b) + 0.5) * dz;
      surface = phi[b] != next ? zc + (phi[b] - 0.5 * phi_bulk) / (phi[b] - next) * dz : zc;
      break;
    }
  }
  return {phi_bulk, surface, phi_uncertainty};
}

EngineSettings engine_settings(const Scenario& s, const Container& container) {
  EngineSettings settings;
  settings.timestep_s = s.run.timestep_s;
  settings.gravity = {0.0, 0.0, -s.gravity_m_s2};
  settings.skin_m = s.run.skin_m;
  settings.threads = s.threads;
  settings.max_overlap_fraction = s.run.max_overlap;
  auto& c = settings.containment;
  c.lo = container.domain.lo;
  c.hi = container.domain.hi;
  for (int d = 0; d < 3; ++d) c.bounded[d] = !container.domain.periodic[static_cast<std::size_t>(d)];
  if (s.container.shape == ContainerShape::cylinder) c.radius = 0.5 * s.container.diameter_m;
  const bool hertz = s.contact.law == ContactLawKind::hertz_history;
  settings.instability_hint =
      fmt::format("reduce run.timestep (now {:g} s; t_c/10 = {:g} s) or raise {} (now {:g} Pa)", s.run.timestep_s,
                  max_safe_timestep_s(s), hertz ? "contact.kn" : "contact.young_modulus",
                  hertz ? s.contact.kn_pa : s.contact.young_modulus_pa);
  return settings;
}

RestSettings rest_settings(const Scenario& s) {
  return {s.run.rest_speed_m_s, s.run.rest_buffer_m.value_or(3.0 * s.grains.diameter_m)};
}

template <class Law>
void run_steps(Engine<Law>& engine, std::uint64_t n, std::span<const ProbeSchedule> probes, std::uint64_t inject) {
  const std::uint64_t now = engine.step_count();
  // A fault due after the last step of a chunk goes in at the start of the next one, after
  // that boundary's checkpoint: a checkpoint holds only states the run reached unharmed.
  if (inject > 0 && inject >= now && inject < now + n) {
    engine.run(inject - now, probes);
    engine.inject_nan_velocity(0);
    engine.run(now + n - inject, probes);
    return;
  }
  engine.run(n, probes);
}

template <class Law>
Engine<Law> make_pour_engine(const Scenario& s, const Container& container, std::vector<Body> bodies) {
  const std::size_t n_bodies = bodies.size();
  return Engine<Law>(loose_fill(s, container), container.domain, std::move(bodies), grain_laws<Law>(s, n_bodies),
                     engine_settings(s, container));
}

template <class Law>
SettleState initial_settle_state(const Scenario& s, const Engine<Law>& engine) {
  double loose_top = 0.0;
  for (double z : engine.particles().z) loose_top = std::max(loose_top, z);
  SettleState state;
  state.fall_time_s = std::sqrt(2.0 * loose_top / s.gravity_m_s2);
  return state;
}

template <class Law>
std::pair<double, double> kinetic_and_total_energy(const Engine<Law>& engine) {
  const Particles& p = engine.particles();
  const Vec3 g = engine.settings().gravity;
  double kinetic = 0.0, potential = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const GrainMotion& m = p.motion[i];
    kinetic += 0.5 * p.mass[i] * (m.vx * m.vx + m.vy * m.vy + m.vz * m.vz) + 0.5 / p.inv_inertia[i] * (m.wx * m.wx + m.wy * m.wy + m.wz * m.wz);
    potential -= p.mass[i] * dot(g, p.position(i));
  }
  double elastic = 0.0;
  const LawTable<Law>& laws = engine.laws();
  engine.for_each_contact([&](const ContactRecord<Law>& c) {
    const Law& law = c.other.is_grain() ? laws.between(p.material[c.i], p.material[c.other.index()])
                                        : laws.with_body(p.material[c.i], c.other.index());
    elastic += law.stored_energy(c.kinematics, c.history);
  });
  return {kinetic, kinetic + potential + elastic};
}

template <class Law>
void watch_energy(const Engine<Law>& engine, EnergyWatch& w, double energy_unit_J, double kinetic_J, double energy_J) {
  const double n = static_cast<double>(engine.particles().size());
  w.peak_kinetic_J = std::max(w.peak_kinetic_J, kinetic_J);
  const double tolerance = EnergyWatch::kRelative * w.peak_kinetic_J + EnergyWatch::kPerGrain * n * energy_unit_J;
  if (energy_J > w.min_energy_J + tolerance) {
    // The fastest grain (lowest id among equals) is where to look first.
    const Particles& p = engine.particles();
    std::size_t fastest = 0;
    for (std::size_t i = 1; i < p.size(); ++i) {
      const double a = norm2(p.velocity(i)), b = norm2(p.velocity(fastest));
      if (a > b || (a == b && p.id[i] < p.id[fastest])) fastest = i;
    }
    throw RunError(fmt::format("unstable at step {} (t = {:.9g} s): the energy grew by {:.3g} J ({:.3g} m g d per grain) "
                               "above its lowest value with nothing driving the grains (tolerance {:.3g} J); fastest "
                               "grain {} at {:.3g} m/s; hint: {}",
                               engine.step_count(), engine.time(), energy_J - w.min_energy_J,
                               (energy_J - w.min_energy_J) / (n * energy_unit_J), tolerance, p.id[fastest],
                               norm(p.velocity(fastest)), engine.settings().instability_hint));
  }
  w.min_energy_J = std::min(w.min_energy_J, energy_J);
}

double rms_speed_m_s(const Particles& p) {
  double sum = 0.0;
  for (const GrainMotion& m : p.motion) sum += m.vx * m.vx + m.vy * m.vy + m.vz * m.vz;
  return p.size() > 0 ? std::sqrt(sum / static_cast<double>(p.size())) : 0.0;
}

double mean_grain_weight_times_diameter_J(const Scenario& s) {
  return mean_grain_volume_m3(s.grains) * s.grains.density_kg_m3 * s.gravity_m_s2 * s.grains.diameter_m;
}

template <class Law>
SettledBed<Law> settle(Engine<Law> engine, SettleState state, const Scenario& s,
                       const std::function<void(const SettleProgress&)>& progress, const SettleBoundary<Law>& at_boundary) {
  const double energy_unit = mean_grain_weight_times_diameter_J(s);
  const double settled_speed = settled_speed_m_s(s);
  const std::uint64_t check_every =
      std::max<std::uint64_t>(1, static_cast<std::uint64_t>(kPreparationChunk_s / s.run.timestep_s));
  for (;;) {
    run_steps(engine, check_every, {}, s.run.inject_nan_at_step);
    const auto [kinetic, energy] = kinetic_and_total_energy(engine);
    watch_energy(engine, state.energy, energy_unit, kinetic, energy);
    const double rms = rms_speed_m_s(engine.particles());
    if (progress) progress({engine.time(), rms, engine.particles().size(), "settle"});
    const std::size_t n = engine.particles().size();
    state.log.push_back({engine.time(), 0, n, rms, kinetic / energy_unit / static_cast<double>(n), 1.0, s.run.timestep_s});
    if (engine.time() > state.fall_time_s && rms < settled_speed) break;
    if (engine.time() > s.preparation.max_time_s) {
      throw RunError(fmt::format("the bed did not settle within preparation.max_time = {:g} s (rms grain speed {:.3g} m/s, "
                                 "preparation.settled_speed {:g} m/s)", s.preparation.max_time_s, rms, settled_speed));
    }
    if (at_boundary) at_boundary(engine, state);
    engine.renew_lists();
  }
  const BedProfile profile = measure_bed(engine.particles(), cross_section_m2(s.container), s.grains.diameter_m);
  const double rms = rms_speed_m_s(engine.particles());
  const double simulated = engine.time();
  return {std::move(engine), profile, rms, simulated, 0.0, std::move(state.log)};
}

template <class Law>
SettledBed<Law> pour_and_settle(const Scenario& s, const Container& container, std::vector<Body> bodies,
                                const std::function<void(const SettleProgress&)>& progress) {
  Engine<Law> engine = make_pour_engine<Law>(s, container, std::move(bodies));
  const SettleState state = initial_settle_state(s, engine);
  return settle(std::move(engine), state, s, progress, SettleBoundary<Law>{});
}

double cross_section_m2(const ContainerSpec& c) {
  return c.shape == ContainerShape::box ? c.length_x_m * c.length_y_m : M_PI * 0.25 * c.diameter_m * c.diameter_m;
}

#define INTRUDE_POUR(L)                                                                                        \
  template void run_steps(Engine<L>&, std::uint64_t, std::span<const ProbeSchedule>, std::uint64_t);            \
  template Engine<L> make_pour_engine(const Scenario&, const Container&, std::vector<Body>);                     \
  template SettleState initial_settle_state(const Scenario&, const Engine<L>&);                                 \
  template SettledBed<L> settle(Engine<L>, SettleState, const Scenario&, const std::function<void(const SettleProgress&)>&, \
                                const SettleBoundary<L>&);                                                   \
  template std::pair<double, double> kinetic_and_total_energy(const Engine<L>&);                                 \
  template void watch_energy(const Engine<L>&, EnergyWatch&, double, double, double);
INTRUDE_POUR(HertzHistoryLaw)
INTRUDE_POUR(HertzMindlinLaw)
#undef INTRUDE_POUR

template SettledBed<HertzHistoryLaw> pour_and_settle(const Scenario&, const Container&, std::vector<Body>,
                                                     const std::function<void(const SettleProgress&)>&);
template SettledBed<HertzMindlinLaw> pour_and_settle(const Scenario&, const Container&, std::vector<Body>,
                                                     const std::function<void(const SettleProgress&)>&);

}  // namespace intrude

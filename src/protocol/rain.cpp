#include "protocol/rain.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <utility>

#include "core/error.hpp"
#include "core/rng.hpp"
#include "protocol/laws.hpp"

namespace intrude {

namespace {

// The time a grain takes to fall through its own diameter, sqrt(d / g): the deposit stage
// gives the last grains this long to stop after they land, and the undamped relaxation lasts at
// least this long, long enough for a grain without support to be seen moving (it would reach g
// times this, about 0.14 m/s for the paper's grains).
double grain_fall_time_s(const Scenario& s) { return std::sqrt(s.grains.diameter_m / s.gravity_m_s2); }

// When the last batch has landed: its top grains fall rain_fall_height plus the layer.
double deposit_end_s(const Scenario& s, std::uint64_t total_batches) {
  const PreparationSpec& p = s.preparation;
  const RainGeometry rain = rain_geometry(s);
  const double drop = p.rain_fall_height_m + rain.layer_m, v = p.rain_speed_m_s, g = s.gravity_m_s2;
  const double fall = (std::sqrt(v * v + 2.0 * g * drop) - v) / g;
  return static_cast<double>(total_batches - 1) * rain.period_s + fall + grain_fall_time_s(s);
}

// A chunk is this many steps: at each chunk's end the bed is checked, a checkpoint may be
// written, and the lists are renewed (which a resume needs, Engine::restore), so a chunk must
// be long against a list rebuild. While damped a chunk is 1 ms: the quench acts at its end,
// and each millisecond of the stiffness ramp has its own stiffness.
constexpr std::uint64_t kChunkSteps = 500;
std::uint64_t chunk_steps(const Scenario& s, RainStage stage, double timestep_s) {
  const auto steps_of = [&](double duration_s) {
    return std::max<std::uint64_t>(1, static_cast<std::uint64_t>(std::llround(duration_s / timestep_s)));
  };
  switch (stage) {
    case RainStage::deposit: return steps_of(rain_geometry(s).period_s);  // one batch per chunk
    case RainStage::relax: return kChunkSteps;
    default: return steps_of(kPreparationChunk_s);  // damped: the quench acts every millisecond
  }
}

double friction_while_raining(const Scenario& s) { return s.preparation.friction.value_or(s.contact.friction); }

// The insertion's cells: a grid of grains near the layer, for the overlap test.
class LayerGrid {
 public:
  LayerGrid(const Domain& domain, double z_lo, double z_hi, double cell)
      : domain_(domain), image_(domain.minimum_image()), cell_(cell), z_lo_(z_lo) {
    const Vec3 l = domain.length();
    nx_ = std::max(1, static_cast<int>(std::floor(l.x / cell)));
    ny_ = std::max(1, static_cast<int>(std::floor(l.y / cell)));
    nz_ = std::max(1, static_cast<int>(std::ceil((z_hi - z_lo) / cell)));
    cells_.resize(static_cast<std::size_t>(nx_) * static_cast<std::size_t>(ny_) * static_cast<std::size_t>(nz_));
  }
  bool covers(double z) const { return z >= z_lo_ && z < z_lo_ + nz_ * cell_; }
  void add(const Vec3& p, double r) {
    points_.push_back({p, r});
    cells_[index(cell_of(p))].push_back(static_cast<std::uint32_t>(points_.size() - 1));
  }
  bool clear(const Vec3& p, double r) const {
    const std::array<int, 3> c = cell_of(p);
    for (int dx = -1; dx <= 1; ++dx) {
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dz = -1; dz <= 1; ++dz) {
          int x = c[0] + dx, y = c[1] + dy;
          const int z = c[2] + dz;
          if (z < 0 || z >= nz_) continue;
          if (domain_.periodic[0]) x = (x + nx_) % nx_;
          if (domain_.periodic[1]) y = (y + ny_) % ny_;
          if (x < 0 || x >= nx_ || y < 0 || y >= ny_) continue;
          // With fewer than 3 cells across a periodic side, a neighbour cell repeats; testing a
          // grain twice is harmless.
          for (std::uint32_t k : cells_[index({x, y, z})]) {
            const double reach = r + points_[k].second;
            if (norm2(image_(p - points_[k].first)) < reach * reach) return false;
          }
        }
      }
    }
    return true;
  }

 private:
  std::array<int, 3> cell_of(const Vec3& p) const {
    auto clamp = [](int v, int n) { return std::min(std::max(v, 0), n - 1); };
    return {clamp(static_cast<int>(std::floor((p.x - domain_.lo.x) / domain_.length().x * nx_)), nx_),
            clamp(static_cast<int>(std::floor((p.y - domain_.lo.y) / domain_.length().y * ny_)), ny_),
            clamp(static_cast<int>(std::floor((p.z - z_lo_) / cell_)), nz_)};
  }
  std::size_t index(const std::array<int, 3>& c) const {
    return (static_cast<std::size_t>(c[2]) * static_cast<std::size_t>(ny_) + static_cast<std::size_t>(c[1])) *
               static_cast<std::size_t>(nx_) +
           static_cast<std::size_t>(c[0]);
  }

  Domain domain_;
  MinimumImage image_;
  double cell_, z_lo_;
  int nx_ = 1, ny_ = 1, nz_ = 1;
  std::vector<std::vector<std::uint32_t>> cells_;
  std::vector<std::pair<Vec3, double>> points_;
};

double relax_time_s(const Scenario& s) {
  return s.preparation.relax_time_s ? *s.preparation.relax_time_s : grain_fall_time_s(s);
}

// The soft quench ends once the bed is this many times stiller than the settle criterion: the
// stiffening that follows sets grains moving again, which the quench after it stops.
constexpr double kSoftQuenchSpeedFactor = 10.0;

// The quench lasts this many of its e-folding times after the stiffness is restored.
constexpr double kQuenchTimes = 5.0;

// No grain in flight: each touches another grain or a wall.
template <class Law>
bool every_grain_touches(const Engine<Law>& engine) {
  std::vector<std::uint8_t> touches(engine.particles().size(), 0);
  engine.for_each_contact([&](const ContactRecord<Law>& c) {
    touches[c.i] = 1;
    if (c.other.is_grain()) touches[c.other.index()] = 1;
  });
  return std::all_of(touches.begin(), touches.end(), [](std::uint8_t t) { return t != 0; });
}

double inserted_energy_J(std::span<const GrainInit> grains, const Vec3& gravity) {
  double e = 0.0;
  for (const GrainInit& g : grains) {
    const double m = 4.0 / 3.0 * M_PI * g.radius * g.radius * g.radius * g.density;
    e += 0.5 * m * norm2(g.velocity) - m * dot(gravity, g.position);
  }
  return e;
}

}  // namespace

std::size_t rain_count_through(const Scenario& s, std::uint64_t batch) {
  const double per_batch_m3 = s.preparation.rain_flux_m_s * cross_section_m2(s.container) * rain_geometry(s).period_s;
  const double count = per_batch_m3 * static_cast<double>(batch + 1) / mean_grain_volume_m3(s.grains);
  return std::min(bed_grain_count(s), static_cast<std::size_t>(std::llround(count)));
}

std::uint64_t rain_batch_count(const Scenario& s) {
  const std::size_t total = bed_grain_count(s);
  const double per_batch = rain_count_through(s, 0) > 0
                               ? s.preparation.rain_flux_m_s * cross_section_m2(s.container) * rain_geometry(s).period_s /
                                     mean_grain_volume_m3(s.grains)
                               : 1.0;
  auto k = static_cast<std::uint64_t>(std::max(0.0, std::floor(static_cast<double>(total) / per_batch) - 1.0));
  while (rain_count_through(s, k) < total) ++k;
  return k + 1;
}

std::vector<GrainInit> rain_batch(const Scenario& s, const Container& container, std::uint64_t batch,
                                  const Particles& existing) {
  const PreparationSpec& p = s.preparation;
  const GrainSpec& g = s.grains;
  const std::size_t before = batch == 0 ? 0 : rain_count_through(s, batch - 1);
  const std::size_t n = rain_count_through(s, batch) - before;
  const double r_max = 0.5 * g.diameter_m * (1.0 + 0.5 * g.polydispersity);
  const double area = cross_section_m2(s.container);
  const double surface = static_cast<double>(before) * mean_grain_volume_m3(g) / (area * p.guess_packing);
  const double z_lo = surface + p.rain_fall_height_m + r_max;
  const double z_hi = z_lo + rain_geometry(s).layer_m;

  const Domain& d = container.domain;
  LayerGrid grid(d, z_lo - 2.0 * r_max, z_hi + 2.0 * r_max, 2.0 * r_max);
  for (std::size_t i = 0; i < existing.size(); ++i) {
    if (grid.covers(existing.z[i])) grid.add(existing.position(i), existing.radius[i]);
  }
  const bool box = s.container.shape == ContainerShape::box;
  const bool walls = box && !s.container.periodic;
  const double cylinder_r = 0.5 * s.container.diameter_m;
  Rng rng(s.seed + 0x9e3779b97f4a7c15ULL * (batch + 1));
  std::vector<GrainInit> out;
  out.reserve(n);
  constexpr int kTries = 1000;
  for (std::size_t k = 0; k < n; ++k) {
    const double r = draw_grain_radius(g, rng);
    const double inset = walls || !box ? r : 0.0;
    bool placed = false;
    for (int t = 0; t < kTries && !placed; ++t) {
      const Vec3 at{rng.uniform(d.lo.x + inset, d.hi.x - inset), rng.uniform(d.lo.y + inset, d.hi.y - inset),
                    rng.uniform(z_lo, z_hi)};
      if (!box && std::hypot(at.x, at.y) > cylinder_r - r) continue;
      if (!grid.clear(at, r)) continue;
      grid.add(at, r);
      out.push_back({at, {0.0, 0.0, -p.rain_speed_m_s}, {}, r, g.density_kg_m3, 0});
      placed = true;
    }
    if (!placed) {
      throw RunError(fmt::format("the rain's insertion layer is too full: grain {} of batch {} found no free place in "
                                 "{} tries (lower preparation.rain_flux, now {:g} m/s, or raise preparation.rain_speed)",
                                 k, batch, kTries, p.rain_flux_m_s));
    }
  }
  return out;
}

PreparationPhase next_rain_phase(const Scenario& s, const RainState& state, double elapsed_s) {
  const double f = s.preparation.stiffness_factor, dt_rain = preparation_timestep_s(s), dt = relaxation_timestep_s(s);
  switch (state.stage) {
    case RainStage::deposit: return {f, friction_while_raining(s), dt_rain};
    case RainStage::soft_quench: return {f, s.contact.friction, dt_rain};
    case RainStage::stiffen: {
      // Stiffness and time step both geometric in time, from the rain's to the real ones.
      const double u = std::clamp((elapsed_s - state.stage_start_s) / s.preparation.stiffen_time_s, 0.0, 1.0);
      return {std::pow(f, 1.0 - u), s.contact.friction, std::pow(dt_rain, 1.0 - u) * std::pow(dt, u)};
    }
    case RainStage::quench:
    case RainStage::relax:
    case RainStage::settle: break;
  }
  return {1.0, s.contact.friction, dt};
}

template <class Law>
Engine<Law> rain_engine(const Scenario& s, const Container& container, std::vector<Body> bodies, Particles grains,
                        const SavedContacts<typename Law::History>& contacts, std::uint64_t step,
                        const PreparationPhase& phase) {
  EngineSettings settings = engine_settings(s, container);
  settings.timestep_s = phase.timestep_s;
  // Softened, the grains rain and the stiffening sets them moving: they would cross the near
  // list's narrow gap in a step or two. The gap is the skin then: the near list is the Verlet
  // list, renewed with it. The trajectory is the same to the bit (neighbor/near_list.hpp).
  if (phase.stiffness_factor < 1.0) {
    settings.near_gap_per_skin = 1.0;
    if (s.preparation.rain_skin_m) settings.skin_m = *s.preparation.rain_skin_m;
  }
  settings.instability_hint = fmt::format(
      "reduce preparation.timestep (now {:g} s; t_c/10 = {:g} s at the rain's impact) or raise preparation.stiffness_factor "
      "(now {:g})", phase.timestep_s, max_safe_preparation_timestep_s(s), s.preparation.stiffness_factor);
  const std::size_t n_bodies = bodies.size();
  Engine<Law> engine(std::move(grains), container.domain, std::move(bodies),
                     preparation_laws<Law>(s, n_bodies, phase.stiffness_factor, phase.friction), settings);
  engine.restore(contacts, step);
  return engine;
}

template <class Law>
std::pair<Engine<Law>, RainState> start_rain(const Scenario& s, const Container& container, std::vector<Body> bodies) {
  RainState state;
  state.phase = next_rain_phase(s, state, 0.0);
  Particles grains;
  for (const GrainInit& g : rain_batch(s, container, 0, grains)) grains.add(g);
  state.batches = 1;
  Engine<Law> engine = rain_engine<Law>(s, container, std::move(bodies), std::move(grains), {}, 0, state.phase);
  engine.compute_forces();
  return {std::move(engine), state};
}

namespace {

// What the stage machine needs of the scenario, worked out once.
struct RainSchedule {
  double settled, deposit_end, quench_time, stiffen_time, relax_time, max_time;
  std::uint64_t total_batches;
  bool soft, quench;
  explicit RainSchedule(const Scenario& s)
      : settled(settled_speed_m_s(s)), deposit_end(deposit_end_s(s, rain_batch_count(s))),
        quench_time(s.preparation.quench_time_s), stiffen_time(s.preparation.stiffen_time_s), relax_time(relax_time_s(s)),
        max_time(s.preparation.max_time_s), total_batches(rain_batch_count(s)), soft(s.preparation.stiffness_factor < 1.0),
        quench(s.preparation.quench_time_s > 0.0) {}
  bool damped(RainStage stage) const {
    return quench && (stage == RainStage::soft_quench || stage == RainStage::stiffen || stage == RainStage::quench ||
                      stage == RainStage::settle);
  }
};

// The end of a chunk: the next stage, if this one is over (docs: rain.hpp). `landed`: every
// batch is in and every grain touches something. Returns true when the bed is ready.
bool end_of_chunk(RainState& state, const RainSchedule& r, double elapsed, double rms, double chunk_s, bool real_law,
                  const std::function<bool()>& landed) {
  const double half_chunk = 0.5 * chunk_s;
  auto begin_stage = [&](RainStage stage) {
    state.stage = stage;
    state.stage_start_s = elapsed;
  };
  auto lasted = [&](double duration) { return elapsed >= state.stage_start_s + duration - half_chunk; };
  switch (state.stage) {
    case RainStage::deposit:
      if (state.batches == r.total_batches && elapsed >= r.deposit_end - half_chunk && landed()) {
        begin_stage(r.soft ? (r.quench ? RainStage::soft_quench : RainStage::stiffen) : (r.quench ? RainStage::quench : RainStage::relax));
      }
      break;
    case RainStage::soft_quench:
      if (lasted(kQuenchTimes * r.quench_time) && rms < kSoftQuenchSpeedFactor * r.settled) begin_stage(RainStage::stiffen);
      break;
    case RainStage::stiffen:
      if (lasted(r.stiffen_time)) begin_stage(r.quench ? RainStage::quench : RainStage::relax);
      break;
    case RainStage::quench:
      if (lasted(kQuenchTimes * r.quench_time) && rms < r.settled) begin_stage(RainStage::relax);
      break;
    case RainStage::relax:
      if (real_law) state.relax_peak_rms_m_s = std::max(state.relax_peak_rms_m_s, rms);
      if (r.quench && real_law && lasted(r.relax_time)) begin_stage(RainStage::settle);
      break;
    case RainStage::settle: break;
  }
  if (r.quench) return state.stage == RainStage::settle && real_law && rms < r.settled;
  return state.stage == RainStage::relax && real_law && rms < r.settled && lasted(r.relax_time);
}

// A new engine when the chunk's law or time step differs from the current one's.
template <class Law>
void rephase(Engine<Law>& engine, RainState& state, const Scenario& s, const Container& container, double elapsed) {
  const PreparationPhase next = next_rain_phase(s, state, elapsed);
  if (next == state.phase) return;
  const double before = kinetic_and_total_energy(engine).second;
  std::vector<Body> bodies(engine.bodies().begin(), engine.bodies().end());
  const SavedContacts<typename Law::History> contacts = engine.saved_contacts();
  engine = rain_engine<Law>(s, container, std::move(bodies), engine.release_particles(), contacts, 0, next);
  state.phase = next;
  state.engine_start_s = elapsed;
  // Softer or stiffer springs hold another elastic energy at the same overlaps.
  state.energy.min_energy_J += kinetic_and_total_energy(engine).second - before;
}

}  // namespace

template <class Law>
SettledBed<Law> rain_and_settle(Engine<Law> engine, RainState state, const Scenario& s, const Container& container,
                                const std::function<void(const SettleProgress&)>& progress,
                                const RainBoundary<Law>& at_boundary) {
  const double energy_unit = mean_grain_weight_times_diameter_J(s);
  const RainSchedule schedule(s);
  const RestSettings deposit_rest{s.preparation.rest_speed_m_s, rest_settings(s).buffer_m};
  for (;;) {
    rephase(engine, state, s, container, state.engine_start_s + engine.time());
    // The bed below rests while grains still land on top; the settling after the deposit, which
    // ends on every grain's speed, runs in full.
    engine.set_rest(state.stage == RainStage::deposit ? deposit_rest : RestSettings{});
    const std::uint64_t steps = chunk_steps(s, state.stage, state.phase.timestep_s);
    const double chunk_s = static_cast<double>(steps) * state.phase.timestep_s;
    // One batch at the start of each chunk of the deposit (batch 0 came with the engine).
    if (state.stage == RainStage::deposit && state.batches < schedule.total_batches && state.batches <= state.deposit_chunks) {
      const std::vector<GrainInit> batch = rain_batch(s, container, state.batches, engine.particles());
      state.energy.min_energy_J += inserted_energy_J(batch, engine.settings().gravity);
      engine.add_free_grains(batch);
      ++state.batches;
    }
    run_steps(engine, steps, {}, s.run.inject_nan_at_step);
    if (state.stage == RainStage::deposit) ++state.deposit_chunks;
    if (schedule.damped(state.stage)) engine.scale_velocities(std::exp(-chunk_s / schedule.quench_time));
    const double elapsed = state.engine_start_s + engine.time();
    const auto [kinetic, energy] = kinetic_and_total_energy(engine);
    watch_energy(engine, state.energy, energy_unit, kinetic, energy);
    const double rms = rms_speed_m_s(engine.particles());
    if (progress) progress({elapsed, rms, engine.particles().size(), kRainStageNames[static_cast<int>(state.stage)]});
    const std::size_t n = engine.particles().size();
    state.log.push_back({elapsed, static_cast<std::uint8_t>(state.stage), n, rms, kinetic / energy_unit / static_cast<double>(n),
                         state.phase.stiffness_factor, state.phase.timestep_s});
    const bool real_law = state.phase == next_rain_phase(s, state, elapsed);
    if (end_of_chunk(state, schedule, elapsed, rms, chunk_s, real_law, [&] { return every_grain_touches(engine); })) break;
    if (elapsed > schedule.max_time) {
      throw RunError(fmt::format("the bed did not settle within preparation.max_time = {:g} s ({} stage, {} of {} "
                                 "grains inserted, rms grain speed {:.3g} m/s, preparation.settled_speed {:g} m/s)",
                                 schedule.max_time, kRainStageNames[static_cast<int>(state.stage)], engine.particles().size(),
                                 bed_grain_count(s), rms, schedule.settled));
    }
    if (at_boundary) at_boundary(engine, state);
    engine.renew_lists();
  }
  const BedProfile profile = measure_bed(engine.particles(), cross_section_m2(s.container), s.grains.diameter_m);
  const double rms = rms_speed_m_s(engine.particles());
  const double simulated = state.engine_start_s + engine.time();
  return {std::move(engine), profile, rms, simulated, state.relax_peak_rms_m_s, std::move(state.log)};
}

#define INTRUDE_RAIN(L)                                                                                                  \
  template Engine<L> rain_engine(const Scenario&, const Container&, std::vector<Body>, Particles,                        \
                                 const SavedContacts<L::History>&, std::uint64_t, const PreparationPhase&);              \
  template std::pair<Engine<L>, RainState> start_rain(const Scenario&, const Container&, std::vector<Body>);             \
  template SettledBed<L> rain_and_settle(Engine<L>, RainState, const Scenario&, const Container&,                        \
                                         const std::function<void(const SettleProgress&)>&, const RainBoundary<L>&);
INTRUDE_RAIN(HertzHistoryLaw)
INTRUDE_RAIN(HertzMindlinLaw)
#undef INTRUDE_RAIN

}  // namespace intrude

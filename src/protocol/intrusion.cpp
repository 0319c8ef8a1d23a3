#include "protocol/intrusion.hpp"

#include "geometry/angles.hpp"
#include "geometry/body_path.hpp"
#include "protocol/pour.hpp"

#include <algorithm>
#include <cmath>

namespace intrude {

namespace {

// How far the plate's lowest corner lies below its centre.
double plate_reach_below_centre(const Body& b) {
  return b.half_size.x * std::fabs(b.side_axis.z) + b.half_size.y * std::fabs(b.own_y().z) + b.half_size.z * std::fabs(b.axis.z);
}

Body make_plate(const IntruderSpec& spec, const Vec3& tip) {
  // Tilted by beta about its own y (= the world's y): beta > 0 turns its +x end down.
  const CosSin beta = cos_sin_deg(spec.attack_angle_deg);
  Body b = Body::plate({0.0, 0.0, 0.0}, {beta.cos, 0.0, -beta.sin}, {beta.sin, 0.0, beta.cos},
                       {spec.length_m, spec.width_m, spec.thickness_m});
  b.origin = tip + Vec3{0.0, 0.0, plate_reach_below_centre(b)};
  return b;
}

}  // namespace

Body make_intruder(const IntruderSpec& spec, const Vec3& tip) {
  const Vec3 up{0.0, 0.0, 1.0};
  switch (spec.shape) {
    case IntruderShape::rod: {
      if (spec.tilt_deg == 0.0) return Body::rod(tip, up, 0.5 * spec.diameter_m);
      // Tilted: the bottom disk's lowest rim point is r |sin t| below its centre.
      const CosSin t = cos_sin_deg(spec.tilt_deg);
      Body rod = Body::rod(tip + up * (0.5 * spec.diameter_m * std::fabs(t.sin)), {t.sin, 0.0, t.cos}, 0.5 * spec.diameter_m);
      rod.side_axis = {t.cos, 0.0, -t.sin};  // its own x, turned with it (force.csv's orientation)
      return rod;
    }
    case IntruderShape::sphere: return Body::solid_sphere(tip + up * (0.5 * spec.diameter_m), 0.5 * spec.diameter_m);
    case IntruderShape::cone: return Body::cone(tip, up, spec.half_angle_rad);
    case IntruderShape::plate: return make_plate(spec, tip);
    case IntruderShape::mesh: {
      // In its file's orientation, the reference point on the vertical through the tip.
      Body b;
      b.shape = BodyShape::mesh;
      b.mesh = spec.mesh.get();
      double lowest = INFINITY;
      for (const Vec3& v : spec.mesh->vertices()) lowest = std::min(lowest, v.z);
      b.origin = tip - up * lowest;
      return b;
    }
  }
  return Body::rod(tip, up, 0.5 * spec.diameter_m);
}

double intruder_tip_z(const IntruderSpec& spec, const Body& body) {
  switch (spec.shape) {
    case IntruderShape::sphere: return body.origin.z - body.radius;
    case IntruderShape::plate: return body.origin.z - plate_reach_below_centre(body);
    case IntruderShape::mesh: {
      double lowest = INFINITY;
      const Vec3 y = body.own_y();
      for (const Vec3& v : body.mesh->vertices()) lowest = std::min(lowest, v.x * body.side_axis.z + v.y * y.z + v.z * body.axis.z);
      return body.origin.z + lowest;
    }
    case IntruderShape::rod: return body.origin.z - body.radius * std::sqrt(body.axis.x * body.axis.x + body.axis.y * body.axis.y);
    case IntruderShape::cone: break;
  }
  return body.origin.z;
}

bool in_situ_analysis(const IntruderSpec& spec) {
  return spec.mode == IntruderMode::constant_speed && spec.shape != IntruderShape::plate && spec.shape != IntruderShape::mesh &&
         spec.direction_deg == -90.0 && spec.tilt_deg == 0.0;
}

Vec3 motion_direction(const IntruderSpec& spec) {
  const CosSin gamma = cos_sin_deg(spec.direction_deg);
  return {gamma.cos, 0.0, gamma.sin};
}

BodyDynamics intruder_dynamics(const IntruderSpec& spec, double load_N) {
  BodyDynamics d;
  d.mass_kg = spec.mass_kg;
  d.guided = spec.guided ? 1 : 0;
  // A free sphere is a solid one: I = m D^2 / 10 about its centre.
  if (!spec.guided) d.inertia_kg_m2 = 0.1 * spec.mass_kg * spec.diameter_m * spec.diameter_m;
  d.applied_force_N = {0.0, 0.0, -load_N};
  return d;
}

namespace {

// Accumulates the intruder's load every step and emits the mean every `every` steps.
class LoadAverager : public Probe {
 public:
  LoadAverager(std::size_t body, const IntruderSpec& spec, double surface_z, std::uint64_t every)
      : body_(body), spec_(spec), surface_z_(surface_z), every_(every) {}

  ProbeReads reads() const override { return ProbeReads::bodies; }
  void sample(const StateView& s) override {
    const BodyLoad& load = s.body_loads[body_];
    sums_.force += load.force;
    sums_.torque += load.torque;
    sums_.contacts += load.contacts;
    if (++sums_.count < every_) return;
    const double inv = 1.0 / static_cast<double>(sums_.count);
    const double tip = intruder_tip_z(spec_, s.bodies[body_]);
    const Body& b = s.bodies[body_];
    samples.push_back({s.time_s, surface_z_ - tip, tip, sums_.force * inv, sums_.torque * inv,
                       static_cast<double>(sums_.contacts) * inv, 0.0 - b.velocity.z, b.origin, b.velocity, b.angular_velocity, b.side_axis,
                       b.axis});
    sums_ = LoadSums{};
  }

  std::vector<ForceSample> samples;
  LoadSums sums_;

 private:
  std::size_t body_;
  const IntruderSpec& spec_;
  double surface_z_;
  std::uint64_t every_;
};

// Watches a dynamic run's intruder for its first stop (StopState).
class StopWatch : public Probe {
 public:
  StopWatch(std::size_t body, const IntruderSpec& spec, double surface_z, double start_time_s, double impact_speed_m_s)
      : body_(body), spec_(spec), surface_z_(surface_z), start_time_s_(start_time_s), impact_speed_(impact_speed_m_s) {}

  ProbeReads reads() const override { return ProbeReads::bodies; }
  void sample(const StateView& s) override {
    if (state.stopped) return;
    const double speed = -s.bodies[body_].velocity.z;
    state.peak_speed_m_s = std::max(state.peak_speed_m_s, speed);
    const double reference = spec_.mode == IntruderMode::free_flight ? impact_speed_ : state.peak_speed_m_s;
    if (reference > 0.0 && speed < 0.01 * reference) {
      state.stopped = 1;
      state.stop_time_s = s.time_s - start_time_s_;
      state.stop_depth_m = surface_z_ - intruder_tip_z(spec_, s.bodies[body_]);
    }
  }

  StopState state;

 private:
  std::size_t body_;
  const IntruderSpec& spec_;
  double surface_z_, start_time_s_, impact_speed_;
};

}  // namespace

// Hands the grains to the sink when the tip first passes each requested depth.
class DepthSnapshots : public Probe {
 public:
  DepthSnapshots(std::size_t body, const IntruderSpec& spec, double surface_z, const std::vector<double>& depths,
                 const SnapshotSink& sink)
      : body_(body), spec_(spec), surface_z_(surface_z), depths_(depths), sink_(sink) {}

  ProbeReads reads() const override { return ProbeReads::grains; }  // the sink's snapshots
  void sample(const StateView& s) override {
    const double depth = surface_z_ - intruder_tip_z(spec_, s.bodies[body_]);
    while (next_ < depths_.size() && depth >= depths_[next_]) sink_(depths_[next_++], s);
  }

 private:
  std::size_t body_;
  const IntruderSpec& spec_;
  double surface_z_;
  const std::vector<double>& depths_;
  const SnapshotSink& sink_;

 public:
  std::size_t next_ = 0;
};

template <class Law>
IntrusionResult drive_intruder(Engine<Law> engine, std::size_t intruder_index, const Scenario& s, double v0,
                               double surface_z, const std::function<void(const IntrusionProgress&)>& progress,
                               const SnapshotSink& snapshot, std::span<Probe* const> analysis, const IntrusionState* resume,
                               const IntrusionBoundary<Law>& at_boundary) {
  const IntruderSpec& spec = s.intruder;
  const double dt = engine.settings().timestep_s;
  const std::uint64_t first_step = engine.step_count();
  const bool dynamic = spec.dynamic();
  const bool at_rest = spec.mode == IntruderMode::constant_force;
  // A path's rows and end follow time, as a dynamic run's do.
  const bool timed = dynamic || spec.prescribed_path();
  const BodyPath path(spec.path);
  // At constant speed depth grows at the downward part of the speed; the rows and the end follow depth.
  const double downward_speed = -motion_direction(spec).z * v0;
  IntrusionState state;
  if (resume) {
    state = *resume;
  } else {
    // Start just above the highest grain under the intruder's footprint (a plate's: the
    // rectangle its tilted box covers, seen from above).
    Particles gathered;  // over ranks: the whole bed
    const Particles& p = engine.whole_grains(gathered);
    const Body placed = make_intruder(spec, {0.0, 0.0, 0.0});
    const double reach = 0.5 * spec.diameter_m + s.grains.diameter_m;
    const double reach_x = placed.half_size.x * std::fabs(placed.side_axis.x) + placed.half_size.z * std::fabs(placed.axis.x) +
                           s.grains.diameter_m;
    const double reach_y = placed.half_size.y + s.grains.diameter_m;
    double mesh_x = 0.0, mesh_y = 0.0;  // a mesh's footprint: how far its vertices reach along x and y
    if (spec.shape == IntruderShape::mesh) {
      for (const Vec3& v : spec.mesh->vertices()) mesh_x = std::max(mesh_x, std::fabs(v.x)), mesh_y = std::max(mesh_y, std::fabs(v.y));
    }
    auto under = [&](std::size_t i) {
      if (spec.shape == IntruderShape::plate) return std::fabs(p.x[i]) < reach_x && std::fabs(p.y[i]) < reach_y;
      if (spec.shape == IntruderShape::mesh) {
        return std::fabs(p.x[i]) < mesh_x + s.grains.diameter_m && std::fabs(p.y[i]) < mesh_y + s.grains.diameter_m;
      }
      return std::hypot(p.x[i], p.y[i]) < reach;
    };
    double top = surface_z;
    for (std::size_t i = 0; i < p.size(); ++i) {
      if (under(i)) top = std::max(top, p.z[i] + p.radius[i]);
    }
    // Released at rest, the intruder starts on the grains rather than falling onto them.
    state.start_tip_z_m = top + (at_rest ? 0.0 : spec.start_gap_m);
    // A tilted rod leans over grains beside its footprint: raised until it touches none.
    if (spec.tilt_deg != 0.0) {
      for (int pass = 0; pass < 100; ++pass) {
        const Body trial = make_intruder(spec, {0.0, 0.0, state.start_tip_z_m});
        double deepest = 0.0;
        for (std::size_t i = 0; i < p.size(); ++i) deepest = std::max(deepest, p.radius[i] - trial.closest(p.position(i)).distance);
        if (deepest <= 0.0) break;
        state.start_tip_z_m += deepest + spec.start_gap_m;
      }
    }
    Body& intruder = engine.mutable_bodies()[intruder_index];
    intruder = make_intruder(spec, {0.0, 0.0, state.start_tip_z_m});
    intruder.velocity = at_rest ? Vec3{} : motion_direction(spec) * v0;
    if (dynamic) intruder.dynamics = intruder_dynamics(spec, at_rest ? spec.forces_N.front() : 0.0);
    if (dynamic) {
      state.total_steps = static_cast<std::uint64_t>(std::ceil(spec.max_time_s / dt));
    } else if (spec.prescribed_path()) {
      state.total_steps = static_cast<std::uint64_t>(std::ceil(path.duration_s() / dt));
    } else {
      state.total_steps =
          static_cast<std::uint64_t>(std::ceil((state.start_tip_z_m - surface_z + spec.max_depth_m) / (downward_speed * dt)));
    }
    state.start_step = engine.step_count();
  }
  // The path is the engine's to follow; set again on a resume, from the same start. A spin
  // at constant speed is the straight path with that angular velocity.
  const bool spins = spec.mode == IntruderMode::constant_speed && !(spec.spin_rad_s == Vec3{});
  if (spec.prescribed_path() || spins) {
    const double end_s = static_cast<double>(state.total_steps) * dt;
    const Vec3 v = motion_direction(spec) * v0;
    engine.drive_body(intruder_index, spins ? BodyPath({{0.0, v, spec.spin_rad_s}, {end_s, v, spec.spin_rad_s}}) : path,
                      static_cast<double>(state.start_step) * dt, make_intruder(spec, {0.0, 0.0, state.start_tip_z_m}).origin);
  }
  const double row_steps = timed ? spec.sample_interval_s / dt : s.run.sample_depth_m / (downward_speed * dt);
  const auto every = std::max<std::uint64_t>(1, static_cast<std::uint64_t>(std::llround(row_steps)));
  LoadAverager averager(intruder_index, spec, surface_z, every);
  averager.samples = std::move(state.samples);
  averager.sums_ = state.sums;
  const std::vector<double> no_depths;
  DepthSnapshots snapshots(intruder_index, spec, surface_z, snapshot ? s.run.snapshot_depths_m : no_depths, snapshot);
  snapshots.next_ = static_cast<std::size_t>(state.snapshots_next);
  StopWatch stop_watch(intruder_index, spec, surface_z, static_cast<double>(state.start_step) * dt, v0);
  stop_watch.state = state.stop;
  std::vector<ProbeSchedule> schedule{{&averager, 1}, {&snapshots, 1}};
  if (dynamic) schedule.push_back({&stop_watch, 1});
  for (Probe* probe : analysis) schedule.push_back({probe, 1});
  // A dynamic run ends at the first chunk boundary after the stop, or where it reaches max_depth.
  auto finished_early = [&] {
    if (!dynamic) return false;
    const double depth = surface_z - intruder_tip_z(spec, engine.bodies()[intruder_index]);
    return stop_watch.state.stopped != 0 || depth >= spec.max_depth_m;
  };
  // Chunk boundaries are where checkpoints may be taken; they are fixed by the scenario alone.
  const std::uint64_t chunk = std::max<std::uint64_t>(every, 1000);
  const std::uint64_t total_steps = state.total_steps;
  for (std::uint64_t done = state.done; done < total_steps;) {
    const std::uint64_t n = std::min(chunk, total_steps - done);
    run_steps(engine, n, schedule, s.run.inject_nan_at_step);
    done += n;
    if (progress) {
      const double tip = intruder_tip_z(spec, engine.bodies()[intruder_index]);
      progress({engine.time(), surface_z - tip, static_cast<double>(done) / static_cast<double>(total_steps)});
    }
    if (finished_early()) break;
    if (done < total_steps) {
      if (at_boundary) {
        state.done = done;
        state.sums = averager.sums_;
        state.samples = averager.samples;
        state.snapshots_next = snapshots.next_;
        state.stop = stop_watch.state;
        at_boundary(engine, state);
      }
      engine.renew_lists();
    }
  }
  return {std::move(averager.samples), state.start_tip_z_m, engine.step_count() - state.start_step, stop_watch.state,
          static_cast<double>(state.start_step) * dt,
          engine.step_count() > first_step ? static_cast<double>(engine.resting_grain_steps()) /
                                                 (static_cast<double>(engine.particles().size()) * static_cast<double>(engine.step_count() - first_step))
                                           : 0.0};
}

template IntrusionResult drive_intruder(Engine<HertzHistoryLaw>, std::size_t, const Scenario&, double, double,
                                        const std::function<void(const IntrusionProgress&)>&, const SnapshotSink&,
                                        std::span<Probe* const>, const IntrusionState*,
                                        const IntrusionBoundary<HertzHistoryLaw>&);
template IntrusionResult drive_intruder(Engine<HertzMindlinLaw>, std::size_t, const Scenario&, double, double,
                                        const std::function<void(const IntrusionProgress&)>&, const SnapshotSink&,
                                        std::span<Probe* const>, const IntrusionState*,
                                        const IntrusionBoundary<HertzMindlinLaw>&);

}  // namespace intrude

#include "protocol/intrusion.hpp"

#include "protocol/pour.hpp"

#include <algorithm>
#include <cmath>

namespace intrude {

Body make_intruder(const IntruderSpec& spec, const Vec3& tip) {
  const Vec3 up{0.0, 0.0, 1.0};
  switch (spec.shape) {
    case IntruderShape::rod: return Body::rod(tip, up, 0.5 * spec.diameter_m);
    case IntruderShape::sphere: return Body::solid_sphere(tip + up * (0.5 * spec.diameter_m), 0.5 * spec.diameter_m);
    case IntruderShape::cone: return Body::cone(tip, up, spec.half_angle_rad);
  }
  return Body::rod(tip, up, 0.5 * spec.diameter_m);
}

double intruder_tip_z(const IntruderSpec& spec, const Body& body) {
  return spec.shape == IntruderShape::sphere ? body.origin.z - body.radius : body.origin.z;
}

namespace {

// Accumulates the intruder's load every step and emits the mean every `every` steps.
class LoadAverager : public Probe {
 public:
  LoadAverager(std::size_t body, const IntruderSpec& spec, double surface_z, std::uint64_t every)
      : body_(body), spec_(spec), surface_z_(surface_z), every_(every) {}

  void sample(const StateView& s) override {
    const BodyLoad& load = s.body_loads[body_];
    sums_.force += load.force;
    sums_.torque += load.torque;
    sums_.contacts += load.contacts;
    if (++sums_.count < every_) return;
    const double inv = 1.0 / static_cast<double>(sums_.count);
    const double tip = intruder_tip_z(spec_, s.bodies[body_]);
    samples.push_back({s.time_s, surface_z_ - tip, tip, sums_.force * inv, sums_.torque * inv,
                       static_cast<double>(sums_.contacts) * inv});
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

}  // namespace

// Hands the grains to the sink when the tip first passes each requested depth.
class DepthSnapshots : public Probe {
 public:
  DepthSnapshots(std::size_t body, const IntruderSpec& spec, double surface_z, const std::vector<double>& depths,
                 const SnapshotSink& sink)
      : body_(body), spec_(spec), surface_z_(surface_z), depths_(depths), sink_(sink) {}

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
  IntrusionState state;
  if (resume) {
    state = *resume;
  } else {
    // Start just above the highest grain under the intruder's footprint.
    const Particles& p = engine.particles();
    const double reach = 0.5 * spec.diameter_m + s.grains.diameter_m;
    double top = surface_z;
    for (std::size_t i = 0; i < p.size(); ++i) {
      if (std::hypot(p.x[i], p.y[i]) < reach) top = std::max(top, p.z[i] + p.radius[i]);
    }
    state.start_tip_z_m = top + spec.start_gap_m;
    Body& intruder = engine.mutable_bodies()[intruder_index];
    intruder = make_intruder(spec, {0.0, 0.0, state.start_tip_z_m});
    intruder.velocity = {0.0, 0.0, -v0};
    state.total_steps =
        static_cast<std::uint64_t>(std::ceil((state.start_tip_z_m - surface_z + spec.max_depth_m) / (v0 * dt)));
    state.start_step = engine.step_count();
  }
  const auto every = std::max<std::uint64_t>(1, static_cast<std::uint64_t>(std::llround(s.run.sample_depth_m / (v0 * dt))));
  LoadAverager averager(intruder_index, spec, surface_z, every);
  averager.samples = std::move(state.samples);
  averager.sums_ = state.sums;
  const std::vector<double> no_depths;
  DepthSnapshots snapshots(intruder_index, spec, surface_z, snapshot ? s.run.snapshot_depths_m : no_depths, snapshot);
  snapshots.next_ = static_cast<std::size_t>(state.snapshots_next);
  std::vector<ProbeSchedule> schedule{{&averager, 1}, {&snapshots, 1}};
  for (Probe* probe : analysis) schedule.push_back({probe, 1});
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
    if (done < total_steps) {
      if (at_boundary) {
        state.done = done;
        state.sums = averager.sums_;
        state.samples = averager.samples;
        state.snapshots_next = snapshots.next_;
        at_boundary(engine, state);
      }
      engine.renew_lists();
    }
  }
  return {std::move(averager.samples), state.start_tip_z_m, engine.step_count() - state.start_step};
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

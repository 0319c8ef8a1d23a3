#include "protocol/intrusion.hpp"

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
    force_ += load.force;
    torque_ += load.torque;
    contacts_ += load.contacts;
    if (++count_ < every_) return;
    const double inv = 1.0 / static_cast<double>(count_);
    const double tip = intruder_tip_z(spec_, s.bodies[body_]);
    samples.push_back({s.time_s, surface_z_ - tip, tip, force_ * inv, torque_ * inv, static_cast<double>(contacts_) * inv});
    force_ = torque_ = Vec3{};
    contacts_ = 0;
    count_ = 0;
  }

  std::vector<ForceSample> samples;

 private:
  std::size_t body_;
  const IntruderSpec& spec_;
  double surface_z_;
  std::uint64_t every_;
  std::uint64_t count_ = 0, contacts_ = 0;
  Vec3 force_, torque_;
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
    while (next_ < depths_.size() && depth >= depths_[next_]) sink_(depths_[next_++], s.particles);
  }

 private:
  std::size_t body_;
  const IntruderSpec& spec_;
  double surface_z_;
  const std::vector<double>& depths_;
  const SnapshotSink& sink_;
  std::size_t next_ = 0;
};

template <class Law>
IntrusionResult drive_intruder(Engine<Law> engine, std::size_t intruder_index, const Scenario& s, double v0,
                               double surface_z, const std::function<void(const IntrusionProgress&)>& progress,
                               const SnapshotSink& snapshot, std::span<Probe* const> analysis) {
  const IntruderSpec& spec = s.intruder;
  // Start just above the highest grain under the intruder's footprint.
  const Particles& p = engine.particles();
  const double reach = 0.5 * spec.diameter_m + s.grains.diameter_m;
  double top = surface_z;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (std::hypot(p.x[i], p.y[i]) < reach) top = std::max(top, p.z[i] + p.radius[i]);
  }
  const double start_tip = top + spec.start_gap_m;
  Body& intruder = engine.mutable_bodies()[intruder_index];
  intruder = make_intruder(spec, {0.0, 0.0, start_tip});
  intruder.velocity = {0.0, 0.0, -v0};

  const double dt = engine.settings().timestep_s;
  const auto total_steps = static_cast<std::uint64_t>(std::ceil((start_tip - surface_z + spec.max_depth_m) / (v0 * dt)));
  const auto every = std::max<std::uint64_t>(1, static_cast<std::uint64_t>(std::llround(s.run.sample_depth_m / (v0 * dt))));
  LoadAverager averager(intruder_index, spec, surface_z, every);
  const std::vector<double> no_depths;
  DepthSnapshots snapshots(intruder_index, spec, surface_z, snapshot ? s.run.snapshot_depths_m : no_depths, snapshot);
  std::vector<ProbeSchedule> schedule{{&averager, 1}, {&snapshots, 1}};
  for (Probe* probe : analysis) schedule.push_back({probe, 1});
  const std::uint64_t chunk = std::max<std::uint64_t>(every, 1000);
  const std::uint64_t start_step = engine.step_count();
  for (std::uint64_t done = 0; done < total_steps;) {
    const std::uint64_t n = std::min(chunk, total_steps - done);
    engine.run(n, schedule);
    done += n;
    if (progress) {
      const double tip = intruder_tip_z(spec, engine.bodies()[intruder_index]);
      progress({engine.time(), surface_z - tip, static_cast<double>(done) / static_cast<double>(total_steps)});
    }
  }
  return {std::move(averager.samples), start_tip, engine.step_count() - start_step};
}

template IntrusionResult drive_intruder(Engine<HertzHistoryLaw>, std::size_t, const Scenario&, double, double,
                                        const std::function<void(const IntrusionProgress&)>&, const SnapshotSink&,
                                        std::span<Probe* const>);
template IntrusionResult drive_intruder(Engine<HertzMindlinLaw>, std::size_t, const Scenario&, double, double,
                                        const std::function<void(const IntrusionProgress&)>&, const SnapshotSink&,
                                        std::span<Probe* const>);

}  // namespace intrude

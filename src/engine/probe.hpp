#pragma once
// In-situ observers. The engine calls each probe every `every` steps with a read-only view of
// the state, so analysis can sample fields without the run storing frames.
#include <cstdint>
#include <span>

#include "core/particles.hpp"
#include "geometry/body.hpp"

namespace intrude {

struct BodyLoad {
  Vec3 force;         // force the grains exert on the body, N
  Vec3 torque;        // about the body's origin, N m
  std::uint32_t contacts = 0;
};

// What a probe sees after a step. The grains come through an accessor: within Engine::run the
// second half kick of a step is carried over into the next step's first (one pass over the
// grains instead of two), and the accessor applies it first, so a probe that reads the grains
// sees the step completed and one that reads only the loads costs nothing.
class StateView {
 public:
  using GrainAccess = const Particles& (*)(const void* source);
  StateView(GrainAccess grains, const void* source, std::span<const Body> bodies_in,
            std::span<const BodyLoad> body_loads_in, double time, std::uint64_t step_in)
      : bodies(bodies_in), body_loads(body_loads_in), time_s(time), step(step_in), grains_(grains), source_(source) {}
  const Particles& particles() const { return grains_(source_); }

  std::span<const Body> bodies;
  std::span<const BodyLoad> body_loads;
  double time_s;
  std::uint64_t step;

 private:
  GrainAccess grains_;
  const void* source_;
};

class Probe {
 public:
  virtual ~Probe() = default;
  virtual void sample(const StateView& state) = 0;
};

struct ProbeSchedule {
  Probe* probe;
  std::uint64_t every;  // steps
};

}  // namespace intrude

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

struct StateView {
  const Particles& particles;
  std::span<const Body> bodies;
  std::span<const BodyLoad> body_loads;
  double time_s;
  std::uint64_t step;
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
